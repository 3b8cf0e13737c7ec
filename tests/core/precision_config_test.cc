// Precision configurations: valid YAML/JSON, and a table of malformed inputs with messages.
#include "vapr/core/precision_config.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "vapr/core/error.h"
#include "vapr/core/format_name.h"

namespace vapr::core {
namespace {

TEST(PrecisionConfig, YamlAndJsonGiveTheSameConfig) {
  const char* yaml =
      "schema: vapr.precision/1\nname: test\ntensors:\n  out_spheres: fp16:sat\n"
      "  grad_out_spheres: e4m3fn\n  closest_pt: E3M2\n";
  const char* json =
      R"({"schema": "vapr.precision/1", "name": "test", "tensors": {"out_spheres": "fp16:sat",
          "grad_out_spheres": "e4m3fn", "closest_pt": "E3M2"}})";
  const PrecisionConfig a = parse_precision_config(yaml, ConfigSyntax::kYaml, "a.yaml");
  const PrecisionConfig b = parse_precision_config(json, ConfigSyntax::kJson, "b.json");
  EXPECT_EQ(a.name, "test");
  EXPECT_EQ(a.formats, b.formats);
  EXPECT_EQ(a.format(Tensor::kOutSpheres), parse_format("E5M10"));
  EXPECT_EQ(a.format(Tensor::kOutVec), kFp32);  // left out: FP32
  // Written JSON reads back to the same config.
  const PrecisionConfig c = parse_precision_config(precision_config_to_json(a), ConfigSyntax::kJson, "c");
  EXPECT_EQ(c.formats, a.formats);
}

TEST(PrecisionConfig, BlockFormatsCarryTheirScalesInTheBytes) {
  const PrecisionConfig c = parse_precision_config(
      "schema: vapr.precision/1\nname: mx\ntensors:\n  out_spheres: MXFP8E4M3\n  closest_pt: nvfp4\n"
      "  out_vec: e4m3fn\n",
      ConfigSyntax::kYaml, "mx.yaml");
  ASSERT_TRUE(c.block(Tensor::kOutSpheres).has_value());
  EXPECT_EQ(*c.block(Tensor::kOutSpheres), kMxfp8E4M3);
  EXPECT_EQ(c.format(Tensor::kOutSpheres), kE4M3Fn);  // the block's element format
  EXPECT_FALSE(c.block(Tensor::kOutVec).has_value());
  EXPECT_TRUE(c.has_blocks());
  // 1000 values: 1000 E4M3 bytes + 32 scale bytes (ceil(1000 / 32)); NVFP4 500 element bytes,
  // 63 E4M3 scales and the 4-byte tensor scale; plain E4M3 packs 4 a word: 1000 bytes.
  EXPECT_EQ(c.storage_bytes(Tensor::kOutSpheres, 1000), 1032u);
  EXPECT_EQ(c.storage_bytes(Tensor::kClosestPt, 1000), 567u);
  EXPECT_EQ(c.storage_bytes(Tensor::kOutVec, 1000), 1000u);
  EXPECT_EQ(c.storage_bytes(Tensor::kGradOutSpheres, 1000), 4000u);
  EXPECT_DOUBLE_EQ(c.bits_per_value(Tensor::kOutSpheres), 8.25);
  EXPECT_DOUBLE_EQ(c.bits_per_value(Tensor::kClosestPt), 4.5);
  EXPECT_DOUBLE_EQ(c.bits_per_value(Tensor::kOutVec), 8.0);
  // Written and read back, the block formats keep their names.
  const std::string json = precision_config_to_json(c);
  EXPECT_NE(json.find("\"out_spheres\": \"mxfp8e4m3\""), std::string::npos) << json;
  const PrecisionConfig back = parse_precision_config(json, ConfigSyntax::kJson, "back.json");
  EXPECT_EQ(back.blocks, c.blocks);
  EXPECT_EQ(back.formats, c.formats);
}

TEST(PrecisionConfig, LoadsFilesByExtension) {
  const auto dir = std::filesystem::temp_directory_path() / "vapr_precision_test";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "c.yml") << "schema: vapr.precision/1\ntensors: {out_vec: E2M1}\n";
  EXPECT_EQ(load_precision_config(dir / "c.yml").format(Tensor::kOutVec), kE2M1Fn);
  std::ofstream(dir / "c.txt") << "x";
  EXPECT_THROW(load_precision_config(dir / "c.txt"), ConfigError);
  EXPECT_THROW(load_precision_config(dir / "missing.json"), ConfigError);
}

struct BadConfig {
  ConfigSyntax syntax;
  const char* text;
  const char* message_part;
};

void PrintTo(const BadConfig& b, std::ostream* os) { *os << b.message_part; }
class BadPrecisionConfig : public ::testing::TestWithParam<BadConfig> {};

TEST_P(BadPrecisionConfig, IsRejectedNamingTheField) {
  const BadConfig& bad = GetParam();
  try {
    parse_precision_config(bad.text, bad.syntax, "cfg");
    FAIL() << "accepted: " << bad.text;
  } catch (const ConfigError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind("cfg: ", 0), 0u) << message;
    EXPECT_NE(message.find(bad.message_part), std::string::npos) << message;
  }
}

constexpr ConfigSyntax Y = ConfigSyntax::kYaml;
constexpr ConfigSyntax J = ConfigSyntax::kJson;

INSTANTIATE_TEST_SUITE_P(
    Table, BadPrecisionConfig,
    ::testing::Values(
        BadConfig{Y, "schema: vapr.precision/1\ntensors:\n  out_sphere: fp16\n",
                  "line 3, key 'tensors.out_sphere': unknown tensor 'out_sphere'"},
        BadConfig{Y, "schema: vapr.precision/1\ntensors:\n  out_vec: fp7\n",
                  "tensor 'out_vec': format 'fp7': unknown format name"},
        BadConfig{Y, "schema: vapr.precision/1\ntensors:\n  out_vec: E9M1\n", "E = 9 is outside 1..8"},
        BadConfig{Y, "schema: vapr.precision/1\ntensors:\n  out_vec: mxfp5\n",
                  "tensor 'out_vec': block format 'mxfp5': unknown name"},
        BadConfig{Y, "schema: vapr.precision/1\ntensors:\n  out_vec: mxfp4:rtz\n", "block formats take no options"},
        BadConfig{Y, "schema: vapr.precision/1\ntensors:\n  out_vec: [E2M1]\n", "expected a string"},
        BadConfig{Y, "tensors:\n  out_vec: E2M1\n", "missing key 'schema'"},
        BadConfig{Y, "schema: vapr.precision/1\n", "missing key 'tensors'"},
        BadConfig{Y, "schema: vapr.precision/2\ntensors: {}\n", "schema 'vapr.precision/2' is not supported"},
        BadConfig{Y, "schema: vapr.precision/1\ntensors: {}\nextra: 1\n", "line 3, key 'extra': unknown key"},
        BadConfig{Y, "schema: vapr.precision/1\ntensors: {out_vec: E2M1\n", "malformed YAML"},
        BadConfig{Y, "- a\n- b\n", "expected a mapping"}, BadConfig{Y, "", "expected a mapping"},
        BadConfig{Y, "schema: vapr.precision/1\ntensors: E2M1\n", "expected a mapping tensor: format"},
        BadConfig{J, R"({"schema": "vapr.precision/1", "tensors": {"out_vec": "E2M1")", "malformed JSON"},
        BadConfig{J, R"({"schema": "vapr.precision/1", "tensors": {"outvec": "E2M1"}})",
                  "key 'tensors.outvec': unknown tensor 'outvec'"},
        BadConfig{J, R"({"schema": "vapr.precision/1", "tensors": {"out_vec": 4}})",
                  "key 'tensors.out_vec': expected a string"},
        BadConfig{J, R"({"schema": "vapr.precision/1", "tensors": {"out_vec": "e2m1fn:nosat"}})",
                  "a finite format has no Inf or NaN"},
        BadConfig{J, R"([1, 2])", "expected an object"}, BadConfig{J, "", "malformed JSON"},
        // Found by fuzz_precision_config: a number beyond double's range threw out_of_range.
        BadConfig{J, "66e66666", "malformed JSON"}));

}  // namespace
}  // namespace vapr::core
