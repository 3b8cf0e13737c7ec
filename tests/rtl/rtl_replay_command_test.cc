// `vapr rtl-replay`: a tensor dump whose outputs are the format library's fake quantisation
// replays with zero mismatches through both RTL units; one flipped output bit is found,
// named in the report, and exits non-zero; a truncated file or a bad manifest is a clear error.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "vapr/core/catalog.h"
#include "vapr/core/convert.h"
#include "vapr/core/format_name.h"

#include "tests/support/run_command.h"

namespace {

namespace fs = std::filesystem;

using Result = vapr::test::CommandResult;

Result run_vapr(const std::string& args) {
  return vapr::test::run_command(std::string(VAPR_CLI_PATH) + " " + args + " 2>&1");
}

void write_words(const fs::path& path, const std::vector<uint32_t>& words) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(words.data()), static_cast<std::streamsize>(words.size() * 4));
}

// A dump of planner-like values (sphere coordinates, radii, small gradients, zeros).
fs::path make_dump(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("vapr_rtl_replay_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::vector<uint32_t> inputs;
  for (int i = 0; i < 300; ++i) {
    const float v = (i % 7 == 0) ? 0.f : (i % 2 ? 1.f : -1.f) * (0.001f + 0.37f * static_cast<float>(i % 41) / 17.f);
    inputs.push_back(vapr::core::detail::bits_from_float(v));
  }
  write_words(dir / "inputs.f32", inputs);
  nlohmann::json m = {
      {"schema", "vapr.tensor-dump/1"}, {"device", "test"}, {"inputs", "inputs.f32"}, {"values", inputs.size()}};
  m["segments"].push_back(
      {{"phase", "ik"}, {"tensor", "out_spheres"}, {"kernel", "fk"}, {"offset", 0}, {"count", 300}});
  for (const auto& entry : vapr::core::kCatalog) {
    std::vector<uint32_t> out;
    for (uint32_t x : inputs)
      out.push_back(vapr::core::detail::bits_from_float(
          vapr::core::round_trip(vapr::core::detail::float_from_bits(x), entry.format, 0u)));
    const std::string file = std::string(entry.name) + ".f32";
    write_words(dir / file, out);
    m["formats"].push_back({{"name", entry.name}, {"file", file}, {"format", vapr::core::format_name(entry.format)}});
  }
  std::ofstream(dir / "manifest.json") << m.dump(1);
  return dir;
}

TEST(RtlReplayCommand, LibraryOutputsReplayCleanAndAFlippedBitIsFound) {
  const fs::path dir = make_dump("clean");
  Result r = run_vapr("rtl-replay " + dir.string() + " --report " + (dir / "report").string());
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("0 mismatches"), std::string::npos) << r.out;
  const nlohmann::json report = nlohmann::json::parse(std::ifstream(dir / "report.json"));
  EXPECT_EQ(report["mismatches"], 0);
  EXPECT_EQ(report["comparisons"].get<uint64_t>(), 300u * 2 * vapr::core::kCatalog.size());

  // Corrupt one output of E4M3: both units see it.
  std::vector<uint32_t> words(300);
  std::ifstream(dir / "E4M3.f32", std::ios::binary).read(reinterpret_cast<char*>(words.data()), 1200);
  words[5] ^= 1u << 20;
  write_words(dir / "E4M3.f32", words);
  r = run_vapr("rtl-replay " + dir.string() + " --report " + (dir / "report").string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("2 of"), std::string::npos) << r.out;
  const nlohmann::json bad = nlohmann::json::parse(std::ifstream(dir / "report.json"));
  EXPECT_EQ(bad["mismatches"], 2);
  fs::remove_all(dir.parent_path());
}

TEST(RtlReplayCommand, TruncatedFilesAndBadManifestsAreClearErrors) {
  const fs::path dir = make_dump("bad");
  fs::resize_file(dir / "E2M1.f32", 100);
  Result r = run_vapr("rtl-replay " + dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("E2M1.f32: expected 1200 bytes"), std::string::npos) << r.out;
  std::ofstream(dir / "manifest.json") << R"({"schema": "vapr.tensor-dump/9"})";
  r = run_vapr("rtl-replay " + dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("is not vapr.tensor-dump/1"), std::string::npos) << r.out;
  r = run_vapr("rtl-replay " + (dir / "nowhere").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("not a dump folder"), std::string::npos) << r.out;
  // Wrong types, a file outside the folder and a size no file has: each names its field.
  const std::vector<std::pair<std::string, std::string>> manifests = {
      {R"({"schema": "vapr.tensor-dump/1", "values": 1, "inputs": 5, "segments": [], "formats": []})",
       "/inputs: expected a string"},
      {R"({"schema": "vapr.tensor-dump/1", "values": 1, "inputs": "i.f32", "segments": [{"phase": 1}], "formats": []})",
       "/segments/0/phase: expected a string"},
      {R"({"schema": "vapr.tensor-dump/1", "values": -3, "inputs": "i.f32", "segments": [], "formats": []})",
       "/values: expected a non-negative integer"},
      {R"({"schema": "vapr.tensor-dump/1", "values": 1, "inputs": "../../etc/passwd", "segments": [], "formats": []})",
       "/inputs: \"../../etc/passwd\" is not a file name inside the dump's folder"},
      {R"({"schema": "vapr.tensor-dump/1", "values": 1, "inputs": "i.f32", "segments": [], "formats": []})",
       "/formats: expected a non-empty array"},
      {R"({"schema": "vapr.tensor-dump/1", "values": 4000000000, "inputs": "inputs.f32", "segments": [],
          "formats": [{"name": "E2M1", "format": "e2m1", "file": "E2M1.f32"}]})",
       "inputs.f32: expected 16000000000 bytes"}};
  for (const auto& [text, error] : manifests) {
    std::ofstream(dir / "manifest.json") << text;
    r = run_vapr("rtl-replay " + dir.string());
    EXPECT_EQ(r.exit_code, 2) << text;
    EXPECT_NE(r.out.find(error), std::string::npos) << text << "\n" << r.out;
  }
  fs::remove_all(dir.parent_path());
}

}  // namespace
