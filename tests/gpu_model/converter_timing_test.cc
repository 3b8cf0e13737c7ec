// sim/'s converter timing table -> ConverterCost: the committed H100 table reads, each format
// finds its entry, a mixed configuration gets the worst case, and bad tables name the field.
#include "vapr/gpu_model/converter_timing.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "vapr/core/error.h"
#include "vapr/core/block_format.h"
#include "vapr/core/format_name.h"

namespace vapr::gpu_model {
namespace {

const std::string kCommitted =
    std::string(VAPR_SOURCE_DIR) + "/reports/sim/converter_timing_catalog_h100_sxm5_80gb.json";

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// A one-record table with the fields the reader needs; `unit` and `sm` are spliced in.
std::string table(const std::string& format, const std::string& unit,
                  const std::string& sm = R"({"load": {"sm_ops_per_value": 1}, "store": {"sm_ops_per_value": 2}})") {
  return R"({"schema": "vapr.converter-timing/1", "device": "h100_sxm5_80gb", "records": [{"format": ")" + format +
         R"(", "width_bits": 8, "units_per_sm": 2, "unit": )" + unit + R"(, "sm": )" + sm + "}]}";
}

std::string message_of(const std::string& path) {
  try {
    load_converter_timing(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ConverterTiming, ReadsTheCommittedCatalogTable) {
  const ConverterTiming t = load_converter_timing(kCommitted);
  EXPECT_EQ(t.device, "h100_sxm5_80gb");
  EXPECT_EQ(t.entries.size(), 21u);
  const ConverterTimingEntry& e4m3 = t.entry_for(core::parse_format("e4m3fn"));
  EXPECT_EQ(e4m3.format_name, "e4m3fn");
  EXPECT_DOUBLE_EQ(e4m3.unpack_values_per_cycle, 32.0);
  EXPECT_DOUBLE_EQ(e4m3.sm_ops_per_value, 1.0);  // native on Hopper
  // 32 lanes requested: 4 slices of 8-bit words hold 32 lanes, 6 slices of 5-bit words 30.
  EXPECT_EQ(e4m3.unpack_lanes, 32);
  EXPECT_EQ(e4m3.pack_lanes, 32);
  EXPECT_EQ(t.entry_for(core::parse_format("E2M2")).unpack_lanes, 30);
  // fp16 (Inf on overflow) is timed by the saturating E5M10 entry: same datapath.
  EXPECT_EQ(t.entry_for(core::parse_format("fp16")).format_name, "E5M10");
  // E5M3 (9 bits) has no entry; it is stored three to a word, as the 10-bit formats.
  EXPECT_EQ(t.entry_for(core::parse_format("E5M3")).width_bits, 10);
}

TEST(ConverterTiming, MixedConfigurationGetsTheWorstCase) {
  const ConverterTiming t = load_converter_timing(kCommitted);
  core::PrecisionConfig c;
  c.format(core::Tensor::kOutSpheres) = core::parse_format("e4m3fn");  // 32 values/cycle, 1 op
  const ConverterCost fast = t.cost_for(c);
  EXPECT_DOUBLE_EQ(fast.values_per_cycle_per_sm, 32.0);
  EXPECT_DOUBLE_EQ(fast.sm_issue_slots_per_value, 1.0);
  c.format(core::Tensor::kOutVec) = core::parse_format("E2M2");  // 5-bit: 30 of 32 lanes, 8 ops
  const ConverterCost mixed = t.cost_for(c);
  const ConverterTimingEntry& e2m2 = t.entry_for(core::parse_format("E2M2"));
  EXPECT_LT(e2m2.unpack_values_per_cycle, 32.0);
  EXPECT_DOUBLE_EQ(mixed.values_per_cycle_per_sm,
                   std::min(e2m2.pack_values_per_cycle, e2m2.unpack_values_per_cycle) * e2m2.units_per_sm);
  EXPECT_DOUBLE_EQ(mixed.sm_issue_slots_per_value, 8.0);
  // All FP32: no converter runs; the model's defaults stand.
  const ConverterCost none = t.cost_for(core::PrecisionConfig{});
  EXPECT_DOUBLE_EQ(none.values_per_cycle_per_sm, ConverterCost{}.values_per_cycle_per_sm);
}

TEST(ConverterTiming, BlockTensorsTakeTheBlockConvertersTimingBesideTheTable) {
  const ConverterTiming t = load_converter_timing(kCommitted);  // reads reports/sim/block_timing.json too
  ASSERT_EQ(t.blocks.size(), 6u);
  EXPECT_NE(t.blocks_file.find("block_timing.json"), std::string::npos);
  const BlockTimingEntry* mxfp4 = t.block_entry_for(core::kMxfp4);
  ASSERT_NE(mxfp4, nullptr);
  EXPECT_EQ(mxfp4->pairs_per_sm, 1);
  core::PrecisionConfig c;
  c.format(core::Tensor::kGradOutSpheres) = core::kMxfp4.element;
  c.blocks[static_cast<int>(core::Tensor::kGradOutSpheres)] = core::kMxfp4;
  const ConverterCost block = t.cost_for(c);
  EXPECT_DOUBLE_EQ(block.latency_cycles, std::max(mxfp4->quant_latency_cycles, mxfp4->dequant_latency_cycles));
  EXPECT_DOUBLE_EQ(block.values_per_cycle_per_sm,
                   std::min(mxfp4->quant_values_per_cycle, mxfp4->dequant_values_per_cycle));
  // NVFP4's blocks hold 16 values: two pairs per SM carry the 32 values a cycle.
  const BlockTimingEntry* nvfp4 = t.block_entry_for(core::kNvfp4);
  ASSERT_NE(nvfp4, nullptr);
  EXPECT_EQ(nvfp4->pairs_per_sm, 2);
  c.blocks[static_cast<int>(core::Tensor::kGradOutSpheres)] = core::kNvfp4;
  EXPECT_DOUBLE_EQ(t.cost_for(c).latency_cycles, std::max(nvfp4->quant_latency_cycles, nvfp4->dequant_latency_cycles));
  EXPECT_DOUBLE_EQ(t.cost_for(c).values_per_cycle_per_sm,
                   2 * std::min(nvfp4->quant_values_per_cycle, nvfp4->dequant_values_per_cycle));

  // A block unit that disagreed with vapr::core gives no timing; a block size that is not the
  // format's is named.
  for (const auto& [text, what] : std::vector<std::pair<std::string, std::string>>{
           {R"({"schema": "vapr.block-timing/2", "runs": [{"format": "mxfp4", "block_size": 32, "mismatches": 3,
          "quant": {"latency_max": 2, "values_per_cycle": 32}, "dequant": {"latency_max": 1, "values_per_cycle": 32}}]})",
            "/runs/0/mismatches: 3 values differ from vapr::core"},
           {R"({"schema": "vapr.block-timing/2", "runs": [{"format": "nvfp4", "block_size": 32, "mismatches": 0,
          "quant": {"latency_max": 2, "values_per_cycle": 16}, "dequant": {"latency_max": 1, "values_per_cycle": 16}}]})",
            "/runs/0/block_size: 32, but nvfp4 blocks hold 16"},
           {R"({"schema": "vapr.block-timing/1", "runs": []})", "expected 'vapr.block-timing/2'"}}) {
    ConverterTiming bad;
    const std::string path = write_temp("block_timing_bad.json", text);
    try {
      load_block_timing(path, bad);
      ADD_FAILURE() << "no error: " << what;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  }
}

TEST(ConverterTiming, UnitsPerSmMultiplyThroughputAndLoadStoreTakeTheMax) {
  const std::string path =
      write_temp("timing_ok.json", table("e4m3fn", R"({"pack": {"latency_cycles": 3, "values_per_cycle": 16},
                                            "unpack": {"latency_cycles": 1, "values_per_cycle": 32}})"));
  core::PrecisionConfig c;
  c.format(core::Tensor::kClosestPt) = core::parse_format("e4m3fn");
  const ConverterCost cost = load_converter_timing(path).cost_for(c);
  EXPECT_DOUBLE_EQ(cost.latency_cycles, 3.0);
  EXPECT_DOUBLE_EQ(cost.values_per_cycle_per_sm, 2 * 16.0);
  EXPECT_DOUBLE_EQ(cost.sm_issue_slots_per_value, 2.0);
  // A format the table cannot time (FP4 is eight to a word; the table has only FP8).
  c.format(core::Tensor::kOutVec) = core::parse_format("e2m1fn");
  try {
    load_converter_timing(path).cost_for(c);
    FAIL() << "expected an error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("no converter timing for format e2m1fn"), std::string::npos) << e.what();
  }
}

TEST(ConverterTiming, BadTablesNameTheFileAndField) {
  const std::string unit =
      R"({"pack": {"latency_cycles": 1, "values_per_cycle": 32}, "unpack": {"latency_cycles": 1, "values_per_cycle": 32}})";
  EXPECT_NE(message_of("/nonexistent/timing.json").find("/nonexistent/timing.json: cannot read converter timing"),
            std::string::npos);
  EXPECT_NE(message_of(write_temp("t1.json", "{\"schema\": ")).find("malformed JSON"), std::string::npos);
  std::string wrong_schema = table("e4m3fn", unit);
  wrong_schema.replace(wrong_schema.find("converter-timing/1"), 18, "converter-timing/9");
  EXPECT_NE(message_of(write_temp("t2.json", wrong_schema)).find("/schema: 'vapr.converter-timing/9'"),
            std::string::npos);
  EXPECT_NE(
      message_of(write_temp("t3.json", table("e4m3fn", R"({"pack": {"latency_cycles": 1, "values_per_cycle": 32}})")))
          .find("t3.json: /records/0/unit/unpack: missing"),
      std::string::npos);
  EXPECT_NE(
      message_of(
          write_temp(
              "t4.json",
              table(
                  "e4m3fn",
                  R"({"pack": {"latency_cycles": -1, "values_per_cycle": 32}, "unpack": {"latency_cycles": 1, "values_per_cycle": 32}})")))
          .find("/records/0/unit/pack/latency_cycles: -1 is not a finite number >= 0"),
      std::string::npos);
  EXPECT_NE(message_of(write_temp("t5.json", table("fp7", unit))).find("/records/0/format"), std::string::npos);
  EXPECT_NE(message_of(write_temp("t6.json", table("e4m3fn", unit, R"({"load": {}})")))
                .find("/records/0/sm/load/sm_ops_per_value: missing"),
            std::string::npos);
}

}  // namespace
}  // namespace vapr::gpu_model
