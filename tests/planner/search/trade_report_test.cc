// `vapr trade`'s engine on a hand-written search result: rows for the answer and the rest of
// the front, the confirmation joined by configuration, a prediction per device from the FP32
// trace (narrower formats never predict slower on a trace whose tensors stream), and clear
// errors for folders without results.
#include "vapr/planner/search/trade_report.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "vapr/core/data_dir.h"
#include "vapr/core/error.h"
#include "vapr/gpu_model/device_profile.h"

namespace vapr::planner::search {
namespace {

namespace fs = std::filesystem;

fs::path temp(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("vapr_trade_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

nlohmann::json evaluation(const std::string& config, int bits, int successes, int problems) {
  return {{"config", config},
          {"bits", bits},
          {"successes", successes},
          {"problems", problems},
          {"traffic_reduction", 1.0 - bits / 160.0},
          {"work_ratio", 1.01}};
}

fs::path repo() { return vapr::data_dir().parent_path(); }

TEST(TradeReport, RowsJoinTheFrontTheConfirmationAndThePredictions) {
  const fs::path dir = temp("ok");
  nlohmann::json j = {
      {"schema", "vapr.search/1"},
      {"env", "box_panda"},
      {"settings", {{"seeds", "default"}}},
      {"baseline", {{"successes", 20}, {"problems", 20}}},
      {"best", evaluation("E5M10,E5M10,E5M10,E5M10,E5M10", 80, 20, 20)},
      {"pareto",
       {evaluation("E2M1,E2M1,E2M1,E2M1,E2M1", 20, 3, 20), evaluation("E5M10,E5M10,E5M10,E5M10,E5M10", 80, 20, 20)}},
      {"confirmation",
       {{"problems", 100},
        {"baseline", {{"successes", 98}, {"work_us", 1.0}}},
        {"front", {evaluation("E5M10,E5M10,E5M10,E5M10,E5M10", 80, 97, 100)}}}}};
  std::ofstream(dir / "box_panda.json") << j.dump();
  std::ofstream(dir / "search_state.json") << R"({"schema": "vapr.search-state/1"})";  // not a result: skipped
  const std::vector<gpu_model::DeviceProfile> devices = {gpu_model::find_device_profile("h100_sxm5_80gb"),
                                                         gpu_model::find_device_profile("jetson_agx_orin_maxn")};
  const TradeReport r = build_trade_report(dir, repo() / "traces" / "h100", devices,
                                           repo() / "reports" / "sim" / "converter_timing_catalog_h100_sxm5_80gb.json");
  ASSERT_EQ(r.rows.size(), 2u);  // the answer once, the other front entry
  EXPECT_EQ(r.rows[0].role, "answer");
  EXPECT_EQ(r.rows[0].bits, 80);
  ASSERT_TRUE(r.rows[0].confirmed_successes);
  EXPECT_EQ(*r.rows[0].confirmed_successes, 97);
  EXPECT_EQ(*r.rows[0].confirmed_baseline, 98);
  EXPECT_FALSE(r.rows[1].confirmed_successes);
  EXPECT_DOUBLE_EQ(*r.rows[1].work_ratio, 1.01);
  for (const TradeRow& row : r.rows) {
    ASSERT_EQ(row.predicted.size(), 2u);
    for (const auto& [device, speedup] : row.predicted) EXPECT_GT(speedup, 0.9) << device;
  }
  // 4-bit storage moves fewer bytes than 16-bit: never predicted slower (same converter cost model).
  EXPECT_GE(r.rows[1].predicted.at("jetson_agx_orin_maxn"), r.rows[0].predicted.at("jetson_agx_orin_maxn") - 0.01);

  const fs::path out = dir / "out";
  write_trade_report(r, out, "test");
  for (const char* f : {"trade.md", "trade.csv", "trade.json", "trade_pareto.dat", "trade_pareto.gp"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  // The configuration key holds commas; the CSV quotes it, so every row has the header's columns.
  std::ifstream csv(out / "trade.csv");
  std::string header, line;
  std::getline(csv, header);
  std::getline(csv, line);
  EXPECT_NE(line.find(",\"E5M10,E5M10,E5M10,E5M10,E5M10\","), std::string::npos) << line;
  const auto tj = nlohmann::json::parse(std::ifstream(out / "trade.json"));
  EXPECT_EQ(tj["schema"], "vapr.trade/1");
  EXPECT_EQ(tj["rows"].size(), 2u);
  EXPECT_EQ(tj["rows"][0]["confirmed"]["successes"], 97);
  fs::remove_all(dir);
}

TEST(TradeReport, FoldersWithoutResultsAndMissingTracesAreNamed) {
  const fs::path empty = temp("empty");
  const std::vector<gpu_model::DeviceProfile> devices = {gpu_model::find_device_profile("h100_sxm5_80gb")};
  const fs::path timing = repo() / "reports" / "sim" / "converter_timing_catalog_h100_sxm5_80gb.json";
  try {
    build_trade_report(empty, repo() / "traces" / "h100", devices, timing);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("no vapr.search/1 results"), std::string::npos) << e.what();
  }
  std::ofstream(empty / "bad.json") << "{not json";
  EXPECT_THROW(build_trade_report(empty, repo() / "traces" / "h100", devices, timing), ConfigError);
  fs::remove(empty / "bad.json");
  // An environment without a trace is kept, unpredicted, with a note.
  nlohmann::json j = {{"schema", "vapr.search/1"},
                      {"env", "no_such_env"},
                      {"baseline", {{"successes", 1}}},
                      {"best", evaluation("E8M23,E8M23,E8M23,E8M23,E8M23", 160, 1, 1)}};
  std::ofstream(empty / "no_such_env.json") << j.dump();
  const TradeReport r = build_trade_report(empty, repo() / "traces" / "h100", devices, timing);
  ASSERT_EQ(r.rows.size(), 1u);
  EXPECT_TRUE(r.rows[0].predicted.empty());
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_NE(r.notes[0].find("no FP32 trace no_such_env_default_fp32"), std::string::npos) << r.notes[0];
  fs::remove_all(empty);
}

}  // namespace
}  // namespace vapr::planner::search
