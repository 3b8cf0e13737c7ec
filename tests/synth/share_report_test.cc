// Tests of synth's share report (share_report.h): the stated rules on hand-made inputs, and
// the readers' errors on bad input files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "vapr/core/document.h"
#include "vapr/core/error.h"
#include "vapr/synth/share_report.h"

namespace vapr::synth {
namespace {
namespace fs = std::filesystem;

PowerPoint point(const char* unit, double area, double dynamic_w, double leakage_w) {
  PowerPoint p;
  p.library = "asap7";
  p.unit = unit;
  p.format = "E4M3";
  p.stimulus = "tensors";
  p.clock_ghz = p.power.clock_ghz = 1.98;
  p.area_um2 = area;
  p.power.internal_w = dynamic_w;
  p.power.leakage_w = leakage_w;
  p.power.total_w = dynamic_w + leakage_w;
  return p;
}

fs::path fresh_dir(const char* name) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// 100 of 128 SMs at 1 GHz, a 500 mm^2 die, a 300 W budget.
ShareDevice chip() {
  ShareDevice d;
  d.name = "chip";
  d.description = "a chip";
  d.sms = 100;
  d.die_sms = 128;
  d.sm_clock_ghz = 1.0;
  d.die_area_mm2 = 500;
  d.board_power_w = 300;
  return d;
}

TEST(SynthShare, FiguresFollowTheStatedRules) {
  ShareInputs in;
  in.power = {point("encode", 20, 0.198, 1e-6), point("decode", 5, 0.0198, 2e-6)};
  in.units = {{"E4M3", 32, 30, 31}};
  in.configurable_area_um2 = 100;
  // Pipelined netlists at the device's 1000 ps: the unpipelined encoder is too slow, the
  // 1-register one fits and beats the 2-register one; the unpipelined decoder fits.
  in.pipelined = {{"asap7", "e4m3fn", false, 0, 30, 1100},
                  {"asap7", "e4m3fn", false, 1, 40, 900},
                  {"asap7", "e4m3fn", false, 2, 35, 600},
                  {"asap7", "e4m3fn", true, 0, 10, 500},
                  {"nangate45", "e4m3fn", true, 0, 1, 500}};
  const ShareDevice d = chip();
  ShareDevice no_die = d;
  no_die.name = "module";
  no_die.die_area_mm2.reset();
  in.devices = {d, no_die};
  const fs::path dir = fresh_dir("vapr_share_test");
  write_share_report(in, dir, dir / "plots", "true");  // `true` stands in for gnuplot
  const nlohmann::json j = nlohmann::json::parse(read_text_file(dir / "share.json"));
  ASSERT_EQ(j["rows"].size(), 2u);
  const nlohmann::json& r = j["rows"][0];
  EXPECT_DOUBLE_EQ(r["area_per_sm_um2"].get<double>(), 32 * 25.0);
  EXPECT_DOUBLE_EQ(r["area_per_die_mm2"].get<double>(), 32 * 25.0 * 128 * 1e-6);
  EXPECT_DOUBLE_EQ(r["share_of_die"].get<double>(), 32 * 25.0 * 128 * 1e-6 / 500);
  // Store: 30 values a cycle at 1 GHz, 0.1 nJ... = 0.198 W / 1.98e9 = 1e-10 J per value.
  const double leakage = 32 * 3e-6;
  EXPECT_NEAR(r["store_w_per_sm"].get<double>(), 30 * 1e9 * 1e-10 + leakage, 1e-12);
  EXPECT_NEAR(r["load_w_per_sm"].get<double>(), 31 * 1e9 * 1e-11 + leakage, 1e-12);
  EXPECT_NEAR(r["store_w_per_die"].get<double>(), 100 * (3 + leakage), 1e-9);
  EXPECT_NEAR(r["share_of_power_budget"].get<double>(), 100 * (3 + leakage) / 300, 1e-12);
  EXPECT_EQ(r["encoder_registers"], 1);
  EXPECT_EQ(r["decoder_registers"], 0);
  EXPECT_DOUBLE_EQ(r["pipelined_area_per_sm_um2"].get<double>(), 32 * 50.0);
  EXPECT_DOUBLE_EQ(r["pipelined_share_of_die"].get<double>(), 32 * 50.0 * 128 * 1e-6 / 500);
  // Without a published die area there is no area share, but the power share stays.
  EXPECT_TRUE(j["rows"][1]["share_of_die"].is_null());
  EXPECT_FALSE(j["rows"][1]["share_of_power_budget"].is_null());
  EXPECT_DOUBLE_EQ(j["configurable"]["area_per_sm_um2"].get<double>(), 3200);
  const std::string md = read_text_file(dir / "share.md");
  EXPECT_NE(md.find("area not published"), std::string::npos);
  EXPECT_NE(md.find("| asap7 | E4M3 | 8 | 32 | 800 |"), std::string::npos) << md;

  // A format without power points is an error naming the power file, not a row of zeros.
  in.units.push_back({"E5M2", 32, 32, 32});
  in.power_file = "power.json";
  EXPECT_THROW(write_share_report(in, dir, dir / "plots", "true"), ConfigError);
  fs::remove_all(dir);
}

TEST(SynthShare, ReadersNameTheFileAndTheField) {
  const fs::path dir = fresh_dir("vapr_share_read_test");
  auto write = [&](const char* name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return dir / name;
  };
  const std::string good_point =
      R"({"library":"asap7","unit":"encode","format":"E4M3","stimulus":"tensors","clock_ghz":1.98,"area_um2":27,)"
      R"("internal_w":0.05,"switching_w":0.02,"leakage_w":4e-8,"total_w":0.07})";
  std::string provenance;
  const auto points = read_power_points(
      write("ok.json", R"({"schema":"vapr.power/1","provenance":{"command":"c","revision":"r","time":"t"},"points":[)" +
                           good_point + "]}"),
      &provenance);
  ASSERT_EQ(points.size(), 1u);
  EXPECT_DOUBLE_EQ(points[0].power.dynamic_w(), 0.07);
  EXPECT_EQ(provenance, "`c` (revision r, t)");
  try {
    read_power_points(write("bad.json", R"({"schema":"vapr.power/1","points":[{"library":"asap7"}]})"));
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json: /points/0/unit: missing"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_power_points(write("schema.json", R"({"schema":"vapr.area/1","points":[]})")), ConfigError);
  EXPECT_THROW(read_power_points(write("trunc.json", R"({"schema":"vapr.po)")), ConfigError);
  EXPECT_THROW(
      read_power_points(write("neg.json", R"({"schema":"vapr.power/1","points":[)" +
                                              std::string(good_point).replace(good_point.find("27"), 2, "-1") + "]}")),
      ConfigError);
  EXPECT_EQ(read_configurable_area(write("area.json", R"({"configurable_vs_fixed":{"configurable_um2":165.6}})")),
            165.6);
  EXPECT_FALSE(read_configurable_area(write("noarea.json", "{}")).has_value());

  // Depth rows: only pipe rows that met their period become netlists.
  const auto netlists = read_pipelined_netlists(
      write("depth.json", R"({"pipeline_depth":[)"
                          R"({"library":"asap7","unit":"pipe","format":"E4M3 FPn->FP32","measured_registers":1,)"
                          R"("netlist":{"pipe_regs":1,"area_um2":12.5,"sta_min_period_ps":480}},)"
                          R"({"library":"asap7","unit":"pipe","format":"e5m2 FP32->FPn","measured_registers":null,)"
                          R"("netlist":{"pipe_regs":6,"area_um2":99,"sta_min_period_ps":900}},)"
                          R"({"library":"asap7","unit":"multi","format":"all","registers":1}]})"));
  ASSERT_EQ(netlists.size(), 1u);
  EXPECT_EQ(netlists[0].format, "e4m3fn");
  EXPECT_TRUE(netlists[0].decode);
  EXPECT_EQ(netlists[0].registers, 1);
  EXPECT_DOUBLE_EQ(netlists[0].area_um2, 12.5);
  EXPECT_DOUBLE_EQ(netlists[0].min_period_ps, 480);
  try {
    read_pipelined_netlists(write("depth_bad.json",
                                  R"({"pipeline_depth":[{"library":"asap7","unit":"pipe",)"
                                  R"("format":"E4M3 sideways","measured_registers":1,"netlist":{}}]})"));
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("depth_bad.json: /pipeline_depth/0/format: 'E4M3 sideways'"),
              std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

TEST(SynthShare, BlockConvertersCostEnoughPairsPerSmForThirtyTwoValuesACycle) {
  const fs::path dir = fresh_dir("vapr_share_block_test");
  const std::string header =
      "format,direction,values_per_cycle,block_area_um2,block_cells,block_sta_ps,element,element_area_um2,"
      "element_sta_ps,plain_area_um2,block_over_plain,block_pj_per_value,element_pj_per_value\n";
  auto write = [&](const char* name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return dir / name;
  };
  const fs::path good = write("blocks.csv", header +
                                                "mxfp4,quant,32,1000,1,2000,e2m1fn,10,400,320,3.1,2,0.03\n"
                                                "mxfp4,dequant,32,300,1,500,e2m1fn,1,100,32,9.4,0.5,0.001\n"
                                                "nvfp4,quant,16,700,1,3000,e2m1fn,10,400,160,4.4,3,0.03\n"
                                                "nvfp4,dequant,16,200,1,900,e2m1fn,1,100,16,12.5,1,0.001\n");
  ShareInputs in;
  in.power = {point("encode", 20, 0.198, 1e-6), point("decode", 5, 0.0198, 2e-6)};
  in.units = {{"E4M3", 32, 30, 31}};
  in.blocks = read_block_unit_costs(good);
  in.blocks_file = "blocks.csv";
  ASSERT_EQ(in.blocks.size(), 2u);
  in.devices = {chip()};
  write_share_report(in, dir, dir / "plots", "true");
  const nlohmann::json j = nlohmann::json::parse(read_text_file(dir / "share.json"));
  ASSERT_EQ(j["blocks"]["rows"].size(), 2u);
  const nlohmann::json& b = j["blocks"]["rows"][0];
  EXPECT_EQ(b["pairs_per_sm"].get<int>(), 1);
  EXPECT_DOUBLE_EQ(b["bits_per_value"].get<double>(), 4.25);  // 4-bit elements + an 8-bit scale per 32
  EXPECT_DOUBLE_EQ(b["area_per_sm_um2"].get<double>(), 1300);
  EXPECT_DOUBLE_EQ(b["plain_32_per_sm_um2"].get<double>(), 352);
  EXPECT_DOUBLE_EQ(b["share_of_die"].get<double>(), 1300 * 128 * 1e-6 / 500);
  EXPECT_NEAR(b["store_w_per_sm"].get<double>(), 32 * 1e9 * 2e-12, 1e-15);  // 32 values/cycle x 1 GHz x 2 pJ
  EXPECT_NEAR(b["load_w_per_die"].get<double>(), 100 * 32 * 1e9 * 0.5e-12, 1e-12);
  // NVFP4 blocks hold 16 values: two pairs per SM, against 2 x 16 plain converters.
  const nlohmann::json& nv = j["blocks"]["rows"][1];
  EXPECT_EQ(nv["pairs_per_sm"].get<int>(), 2);
  EXPECT_DOUBLE_EQ(nv["bits_per_value"].get<double>(), 4.5);
  EXPECT_DOUBLE_EQ(nv["area_per_sm_um2"].get<double>(), 1800);
  EXPECT_DOUBLE_EQ(nv["plain_32_per_sm_um2"].get<double>(), 352);
  EXPECT_NEAR(nv["store_w_per_sm"].get<double>(), 32 * 1e9 * 3e-12, 1e-15);
  EXPECT_TRUE(fs::exists(dir / "share_blocks.csv"));
  EXPECT_NE(read_text_file(dir / "share.md").find("| mxfp4 | 4.25 | 1 | 1300 | 352 |"), std::string::npos);
  // An empty energy cell is "not measured": no watts, no share of the budget.
  const fs::path unmeasured = write("unmeasured.csv", header +
                                                          "nvfp4,quant,16,700,1,3000,e2m1fn,10,400,160,4.4,,0.03\n"
                                                          "nvfp4,dequant,16,200,1,900,e2m1fn,1,100,16,12.5,1,0.001\n");
  in.blocks = read_block_unit_costs(unmeasured);
  ASSERT_FALSE(in.blocks[0].quant_pj_per_value);
  write_share_report(in, dir, dir / "plots", "true");
  const nlohmann::json u = nlohmann::json::parse(read_text_file(dir / "share.json"))["blocks"]["rows"][0];
  EXPECT_TRUE(u["store_w_per_sm"].is_null());
  EXPECT_TRUE(u["share_of_power_budget"].is_null());
  EXPECT_NEAR(u["load_w_per_die"].get<double>(), 100 * 32 * 1e9 * 1e-12, 1e-9);
  EXPECT_NE(read_text_file(dir / "share.md").find("| nvfp4 | 4.5 | 2 | 1800 | 352 |"), std::string::npos);

  for (const auto& [text, what] : std::vector<std::pair<std::string, std::string>>{
           {header + "mxfp4,quant,32,big,1,2000,e2m1fn,10,400,320,3.1,2,0.03\n",
            "line 2: column 'block_area_um2': 'big'"},
           {header + "mxfp4,sideways,32,1,1,1,e2m1fn,1,1,1,1,1,1\n", "column 'direction': 'sideways'"},
           {header + "mxfp4,quant,32,1,1,1,e2m1fn,1,1,1,1,1,1\n", "mxfp4 lacks its dequant row"},
           {header + "mxfp4,quant,12,1,1,1,e2m1fn,1,1,1,1,1,1\n", "column 'values_per_cycle': 12 does not divide 32"},
           {header + "mxfp4,quant,32,1,1,1,e2m1fn,1,1,1,1,1,1\nmxfp4,dequant,16,1,1,1,e2m1fn,1,1,1,1,1,1\n",
            "line 3: mxfp4 converts 32 values a cycle one way and 16 the other"},
           {header + "mxfp4,quant,1,1\n", "line 2: 4 cells where the header has 13"},
           {"format,direction\n", "line 1: no column 'block_area_um2'"}}) {
    try {
      read_block_unit_costs(write("bad.csv", text));
      ADD_FAILURE() << what;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vapr::synth
