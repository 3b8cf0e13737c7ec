// Tests of vapr::synth: the Yosys/ABC/OpenSTA output parsers on canned text, then real runs
// on the OSU 0.18 um library (always installed with the hardware tools): a test adder and a
// few vapr units, checking that areas and delays parse, move the right way and are cached.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>

#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/synth/equivalence.h"
#include "vapr/synth/flow.h"
#include "vapr/synth/power.h"
#include "vapr/synth/report.h"
#include "vapr/synth/sweep.h"
#include "vapr/synth/unit.h"

namespace vapr::synth {
namespace {
namespace fs = std::filesystem;

TEST(SynthParse, YosysStat) {
  const char* text =
      "=== top ===\n   Number of cells:                 96\n     AND2x2    3\n\n"
      "   Chip area for module '\\top': 12.013920\n";
  const auto [area, cells] = parse_yosys_stat(text, "stat.txt");
  EXPECT_DOUBLE_EQ(area, 12.01392);
  EXPECT_EQ(cells, 96);
  try {
    parse_yosys_stat("Number of cells: 3\n", "x/stat.txt");
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "x/stat.txt: no \"Chip area for module\" line (stat -liberty)");
  }
}

TEST(SynthParse, AbcDelayTakesTheLast) {
  const char* log =
      "ABC: WireLoad = \"none\"  Gates =  79 ( 39.2 %)   Cap =  1.1 ff ( 13.3 %)   Area = 7.06 ( 60.8 %)   "
      "Delay =   477.20 ps  ( 21.5 %)\nABC: ... Delay =   12.50 ps  ( 1 %)\n";
  EXPECT_DOUBLE_EQ(parse_abc_delay(log, "yosys.log"), 12.5);
  EXPECT_THROW(parse_abc_delay("no delay here", "yosys.log"), Error);
}

TEST(SynthParse, StaPath) {
  const char* report =
      "Startpoint: a_i[0] (input port clocked by clk)\nEndpoint: _146_ (rising edge-triggered flip-flop)\n"
      "   0.00    0.00 ^ input external delay\n  29.57  476.04 ^ _124_/Y (MAJx2_ASAP7_75t_R)\n"
      "         476.04   data arrival time\n\n 500.00  500.00   clock clk (rise edge)\n"
      " -18.80  481.20   library setup time\n         481.20   data required time\n"
      "---------------------------------------------------------\n         481.20   data required time\n"
      "        -476.04   data arrival time\n-----\n           5.16   slack (MET)\n";
  const auto p = parse_sta_path(report, "sta.log");
  ASSERT_TRUE(p);
  EXPECT_EQ(p->startpoint, "a_i[0]");
  EXPECT_EQ(p->endpoint, "_146_");
  EXPECT_DOUBLE_EQ(p->arrival, 476.04);
  EXPECT_DOUBLE_EQ(p->required, 481.20);
  EXPECT_DOUBLE_EQ(p->slack, 5.16);
  EXPECT_FALSE(parse_sta_path("No paths found.\n", "sta.log"));
  EXPECT_THROW(parse_sta_path("Startpoint: a\n", "sta.log"), Error);
}

TEST(SynthParse, SplitConcatAssigns) {
  const char* netlist = "module m(a, b, c);\n  assign { a, b, c } = { x_1_, 2'b01 };\n  assign d = e;\nendmodule\n";
  EXPECT_EQ(split_concat_assigns(netlist, "n.v"),
            "module m(a, b, c);\n  assign a = x_1_;\n  assign b = 1'b0;\n  assign c = 1'b1;\n"
            "  assign d = e;\nendmodule\n");
  try {
    split_concat_assigns("  assign { a, b } = { c };\n", "n.v");
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "n.v:1: assign of 2 bits from 1 bits");
  }
}

TEST(SynthParse, FnvKnownValues) {
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cull);
}

TEST(SynthUnit, NamesAndParameters) {
  EXPECT_EQ(parse_unit("pack"), UnitKind::kPack);
  try {
    parse_unit("adder");
    FAIL() << "no throw";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "unit 'adder' is not known; expected encode, decode, pack, unpack, pipe, multi, block-quant, "
                 "block-dequant, nvfp4-quant or nvfp4-dequant");
  }
  const CellLibrary lib = find_library(default_library_settings(), "osu018");
  UnitSpec spec;
  spec.format = core::parse_format("bf16");
  const SynthJob job = make_unit_job(spec, lib, 2000, default_rtl_dir());
  EXPECT_EQ(job.top, "vapr_encode");
  EXPECT_EQ(job.label, "osu018-encode-bf16-2000ps");
  const std::vector<std::pair<std::string, std::string>> want = {{"ExpBits", "8"},  {"ManBits", "7"},
                                                                 {"Specials", "0"}, {"Saturate", "0"},
                                                                 {"Rounding", "0"}, {"FlushSubnormals", "0"}};
  EXPECT_EQ(job.parameters, want);
  // M = 0: its own encoder (and decoder), without a ManBits parameter; no packers.
  spec.format = core::parse_format("E4M0");
  const SynthJob m0 = make_unit_job(spec, lib, 2000, default_rtl_dir());
  EXPECT_EQ(m0.top, "vapr_encode_m0");
  EXPECT_EQ(m0.sources.back().filename(), "vapr_encode_m0.sv");
  const std::vector<std::pair<std::string, std::string>> want_m0 = {
      {"ExpBits", "4"}, {"Specials", "2"}, {"Saturate", "1"}, {"Rounding", "0"}, {"FlushSubnormals", "0"}};
  EXPECT_EQ(m0.parameters, want_m0);
  spec.kind = UnitKind::kDecode;
  EXPECT_EQ(make_unit_job(spec, lib, 2000, default_rtl_dir()).top, "vapr_decode_m0");
  spec.kind = UnitKind::kPack;
  try {
    make_unit_job(spec, lib, 2000, default_rtl_dir());
    FAIL() << "no throw";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "format E4M0: an M = 0 format has an encode and a decode unit only");
  }
  EXPECT_THROW(find_library(default_library_settings(), "tsmc3"), ConfigError);
  LibrarySettings nowhere{"/nonexistent/osu.lib", "/nonexistent"};
  EXPECT_THROW(find_library(nowhere, "osu018"), ConfigError);
}

TEST(SynthUnit, Nvfp4UnitsTakeNoFormatAndABlockOf16) {
  EXPECT_EQ(parse_unit("nvfp4-quant"), UnitKind::kNvfp4Quant);
  EXPECT_EQ(parse_unit("nvfp4-dequant"), UnitKind::kNvfp4Dequant);
  EXPECT_EQ(values_per_cycle(UnitKind::kNvfp4Quant), 16);
  EXPECT_EQ(values_per_cycle(UnitKind::kBlockQuant), 32);
  EXPECT_EQ(values_per_cycle(UnitKind::kEncode), 1);
  const CellLibrary lib = find_library(default_library_settings(), "osu018");
  UnitSpec spec;
  spec.kind = UnitKind::kNvfp4Quant;
  spec.num_pipe_regs = 1;
  const SynthJob quant = make_unit_job(spec, lib, 2000, default_rtl_dir());
  EXPECT_EQ(quant.top, "vapr_nvfp4_quant");
  EXPECT_EQ(quant.label, "osu018-nvfp4-quant-nvfp4-p1-2000ps");
  EXPECT_EQ(quant.clock_port, "clk_i");
  const std::vector<std::pair<std::string, std::string>> want = {{"BlockSize", "16"}, {"NumPipeRegs", "1"}};
  EXPECT_EQ(quant.parameters, want);
  EXPECT_EQ(quant.sources.back().filename(), "vapr_nvfp4_quant.sv");
  // Every module it instantiates is read (Yosys would stop on a missing one).
  for (const char* file : {"vapr_fp32_div.sv", "vapr_fp32_mul.sv", "vapr_encode.sv", "vapr_decode.sv"})
    EXPECT_NE(std::find_if(quant.sources.begin(), quant.sources.end(),
                           [&](const std::filesystem::path& p) { return p.filename() == file; }),
              quant.sources.end())
        << file;
  spec.kind = UnitKind::kNvfp4Dequant;
  spec.num_pipe_regs = 0;
  const SynthJob dequant = make_unit_job(spec, lib, 2000, default_rtl_dir());
  EXPECT_EQ(dequant.top, "vapr_nvfp4_dequant");
  EXPECT_TRUE(dequant.clock_port.empty());
}

TEST(SynthUnit, BlockUnitsTakeTheElementFormatAndABlockOf32) {
  EXPECT_EQ(parse_unit("block-quant"), UnitKind::kBlockQuant);
  EXPECT_EQ(parse_unit("block-dequant"), UnitKind::kBlockDequant);
  const CellLibrary lib = find_library(default_library_settings(), "osu018");
  UnitSpec spec;
  spec.kind = UnitKind::kBlockQuant;
  spec.format = core::kMxfp4.element;
  const SynthJob comb = make_unit_job(spec, lib, 2000, default_rtl_dir());
  EXPECT_EQ(comb.top, "vapr_block_quant");
  EXPECT_EQ(comb.label, "osu018-block-quant-e2m1fn-p0-2000ps");
  EXPECT_TRUE(comb.clock_port.empty());  // no registers: timed as a combinational unit
  const std::vector<std::pair<std::string, std::string>> want = {
      {"ExpBits", "2"}, {"ManBits", "1"}, {"Specials", "2"}, {"BlockSize", "32"}, {"NumPipeRegs", "0"}};
  EXPECT_EQ(comb.parameters, want);
  EXPECT_EQ(comb.sources.back().filename(), "vapr_block_quant.sv");
  spec.kind = UnitKind::kBlockDequant;
  spec.format = core::kMxfp8E4M3.element;
  spec.num_pipe_regs = 1;
  const SynthJob reg = make_unit_job(spec, lib, 2000, default_rtl_dir());
  EXPECT_EQ(reg.top, "vapr_block_dequant");
  EXPECT_EQ(reg.label, "osu018-block-dequant-e4m3fn-p1-2000ps");
  EXPECT_EQ(reg.clock_port, "clk_i");
  spec.format = core::parse_format("bf16");
  try {
    make_unit_job(spec, lib, 2000, default_rtl_dir());
    FAIL() << "no throw";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "format bf16: the block units take elements of at most 7 exponent bits");
  }
  spec.format = core::parse_format("fp16");
  try {
    make_unit_job(spec, lib, 2000, default_rtl_dir());
    FAIL() << "no throw";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "format fp16: its smallest value times 2^-127 is below FP32; the block dequantiser does not round");
  }
}

TEST(SynthUnit, SweepFormatsMergeSameHardware) {
  // 21 catalog formats + fp16 and bf16 (which differ from E5M10/E8M7 in overflow); the other
  // presets are catalog formats under another name.
  EXPECT_EQ(sweep_formats(UnitKind::kEncode).size(), 23u);
  // Decode ignores overflow, so fp16 and bf16 merge with E5M10 and E8M7.
  EXPECT_EQ(sweep_formats(UnitKind::kDecode).size(), 21u);
}

// The report derives per-SM, per-chip and die-share figures from measured areas; check that
// arithmetic and the configurable-vs-fixed ratio on a hand-made sweep.
TEST(SynthReport, GpuScaleArithmetic) {
  SweepResult s;
  s.yosys_version = "Yosys test";
  s.sta_version = "OpenSTA test";
  auto add = [&](UnitKind unit, const char* format, double area) {
    Measurement m;
    m.library = "asap7";
    m.unit = unit;
    m.format = core::format_name(core::parse_format(format));
    m.result.area_um2 = area;
    s.measurements.push_back(m);
  };
  for (const char* f : kRepresentative) {
    add(UnitKind::kEncode, f, 10.0);
    add(UnitKind::kDecode, f, 2.5);
  }
  add(UnitKind::kMulti, "E4M3", 70.0);
  ReportOptions o;
  o.report_dir = fs::path(VAPR_SYNTH_TEST_WORK) / "report";
  o.plot_dir = o.report_dir / "synth";
  o.converters_per_sm = 32;
  o.gnuplot = "true";  // plots are not under test here
  const std::string md = write_reports(s, o);
  // Pair 12.5 um^2 x 32 = 400 um^2 per SM; TU102: x 72 SMs = 0.0288 mm^2 = 0.0038% of 754 mm^2.
  EXPECT_NE(md.find("| E5M10 (reference: FP32<->FP16) | 12.500 | 400.0 | 0.0288 /"), std::string::npos) << md;
  EXPECT_NE(md.find("0.0038% /"), std::string::npos);
  // Configurable 70 um^2 against 7 x 12.5 = 87.5 um^2.
  EXPECT_NE(md.find("Configurable / representative fixed sum = 0.80"), std::string::npos);
  EXPECT_TRUE(fs::exists(o.report_dir / "area_latency.csv"));
  EXPECT_TRUE(fs::exists(o.report_dir / "area_latency.json"));
}

TEST(SynthPower, ActivityIsCountedOnTheStimulus) {
  // Bit 0 toggles every value, bit 1 every other, bit 2 never (always 1), bit 3 never (0).
  const std::vector<uint32_t> words = {0b0100, 0b0111, 0b0110, 0b0101, 0b0100};
  const std::vector<BitActivity> a = bit_activity(words, 4);
  ASSERT_EQ(a.size(), 4u);
  EXPECT_DOUBLE_EQ(a[0].activity, 1.0);
  EXPECT_DOUBLE_EQ(a[0].duty, 2.0 / 5);
  EXPECT_DOUBLE_EQ(a[1].activity, 0.5);
  EXPECT_DOUBLE_EQ(a[2].activity, 0.0);
  EXPECT_DOUBLE_EQ(a[2].duty, 1.0);
  EXPECT_DOUBLE_EQ(a[3].duty, 0.0);
  EXPECT_THROW(bit_activity({1}, 4), ConfigError);
  EXPECT_THROW(bit_activity(words, 33), ConfigError);
  // Uniform random words toggle each bit about half the time.
  for (const BitActivity& b : bit_activity(random_stimulus(65536), 32)) EXPECT_NEAR(b.activity, 0.5, 0.02);
  // A decoder reads codes: 1.0 in E4M3 is 0x38.
  EXPECT_EQ(codes_of({0x3F800000u}, core::parse_format("e4m3fn")), std::vector<uint32_t>{0x38});
}

TEST(SynthPower, BlockUnitsTakeABlockOfValuesACycle) {
  // Two lanes of 4 bits: lane 0 sees 1, 1, 0 (one toggle in two steps), lane 1 sees 2, 2, 2.
  const std::vector<uint32_t> words = {1, 2, 1, 2, 0, 2, 7};  // the last word fills no cycle
  const std::vector<BitActivity> a = lane_activity(words, 2, 4);
  ASSERT_EQ(a.size(), 8u);
  EXPECT_DOUBLE_EQ(a[0].activity, 0.5);  // lane 0, bit 0
  EXPECT_DOUBLE_EQ(a[0].duty, 2.0 / 3);
  EXPECT_DOUBLE_EQ(a[5].activity, 0.0);  // lane 1, bit 1: always 1
  EXPECT_DOUBLE_EQ(a[5].duty, 1.0);
  EXPECT_THROW(lane_activity({1, 2, 3}, 2, 4), ConfigError);  // one cycle only

  const std::vector<uint32_t> values = random_stimulus(4 * kSynthBlockSize);
  const UnitInput quant = unit_input(UnitKind::kBlockQuant, core::kE2M1Fn, values);
  EXPECT_EQ(quant.values_per_cycle, kSynthBlockSize);
  const auto port = [](const UnitInput& in, const std::string& name) {
    for (const PortActivity& p : in.ports)
      if (p.port == name) return p;
    ADD_FAILURE() << "no port " << name;
    return PortActivity{};
  };
  EXPECT_EQ(port(quant, "values_i").activity.size(), 32u * kSynthBlockSize);
  EXPECT_FALSE(port(quant, "in_valid_i").bus);
  EXPECT_DOUBLE_EQ(port(quant, "in_valid_i").activity[0].duty, 1.0);
  EXPECT_DOUBLE_EQ(port(quant, "flush_i").activity[0].duty, 0.0);
  const UnitInput dequant = unit_input(UnitKind::kBlockDequant, core::kE2M1Fn, values);
  EXPECT_EQ(port(dequant, "codes_i").activity.size(), 4u * kSynthBlockSize);
  EXPECT_EQ(port(dequant, "scale_i").activity.size(), 8u);
  // A block unit's energy per value divides by the values it converts a cycle.
  PowerResult p;
  p.total_w = 0.032;
  p.clock_ghz = 1.0;
  p.values_per_cycle = 32;
  EXPECT_DOUBLE_EQ(p.pj_per_value(), 1.0);
  EXPECT_THROW(unit_input(UnitKind::kPipe, core::kE2M1Fn, values), ConfigError);
}

TEST(SynthPower, ReportAndStimulusParsing) {
  const std::string report =
      "Group                  Internal  Switching    Leakage      Total\n"
      "                          Power      Power      Power      Power\n"
      "----------------------------------------------------------------\n"
      "Combinational          3.91e-03   1.72e-03   1.61e-08   5.63e-03 100.0%\n"
      "----------------------------------------------------------------\n"
      "Total                  3.91e-03   1.72e-03   1.61e-08   5.63e-03 100.0%\n";
  PowerResult p = parse_power_report(report, "test");
  EXPECT_DOUBLE_EQ(p.internal_w, 3.91e-3);
  EXPECT_DOUBLE_EQ(p.switching_w, 1.72e-3);
  EXPECT_DOUBLE_EQ(p.leakage_w, 1.61e-8);
  EXPECT_DOUBLE_EQ(p.total_w, 5.63e-3);
  p.clock_ghz = 2;
  EXPECT_NEAR(p.pj_per_value(), 5.63e-3 / 2e9 * 1e12, 1e-12);
  EXPECT_THROW(parse_power_report("no table", "test"), Error);
  const fs::path bad = fs::temp_directory_path() / "vapr_bad_stimulus.f32";
  { std::ofstream(bad, std::ios::binary) << "abc"; }
  try {
    read_stimulus(bad);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("3 bytes is not a whole number"), std::string::npos) << e.what();
  }
  fs::remove(bad);
  EXPECT_THROW(read_stimulus("/nonexistent.f32"), ConfigError);
}

class SynthOsu : public ::testing::Test {
 protected:
  void SetUp() override {
    flow_ = default_flow_settings();
    flow_.work_dir = VAPR_SYNTH_TEST_WORK;
    lib_ = unpack_library(find_library(default_library_settings(), "osu018"), flow_.work_dir);
  }
  SynthResult adder(int width) {
    SynthJob job;
    job.label = "osu018-fixture-w" + std::to_string(width);
    job.top = "synth_fixture";
    job.sources = {fs::path(VAPR_SYNTH_TEST_DATA) / "synth_fixture.sv"};
    job.parameters = {{"Width", std::to_string(width)}, {"NumRegs", "0"}};
    job.library = lib_;
    job.target_ps = 3000;
    return run_synthesis(job, flow_);
  }
  SynthResult unit(UnitKind kind, const char* format) {
    UnitSpec spec;
    spec.kind = kind;
    spec.format = core::parse_format(format);
    return run_synthesis(make_unit_job(spec, lib_, 3000, default_rtl_dir()), flow_);
  }
  FlowSettings flow_;
  CellLibrary lib_;
};

TEST_F(SynthOsu, AdderAreaAndDelayGrowWithWidthAndAreCached) {
  // Start from an empty cache for this test's own runs only (ctest may run the others at once).
  if (fs::exists(flow_.work_dir / "runs"))
    for (const auto& entry : fs::directory_iterator(flow_.work_dir / "runs"))
      if (entry.path().filename().string().rfind("osu018-fixture-w", 0) == 0) fs::remove_all(entry.path());
  const SynthResult small = adder(4), big = adder(16);
  EXPECT_FALSE(small.from_cache);
  EXPECT_GT(small.area_um2, 0);
  EXPECT_GT(big.area_um2, 2.5 * small.area_um2);
  EXPECT_GT(big.abc_delay_ps, small.abc_delay_ps);
  EXPECT_GT(big.sta_arrival_ps, small.sta_arrival_ps);
  EXPECT_EQ(big.flops, 0);
  EXPECT_FALSE(big.sta_reg2reg_ps);
  // ABC and OpenSTA time the same netlist: they must roughly agree.
  EXPECT_NEAR(big.sta_arrival_ps, big.abc_delay_ps, 0.25 * big.abc_delay_ps);
  const SynthResult again = adder(16);
  EXPECT_TRUE(again.from_cache);
  EXPECT_EQ(again.hash, big.hash);
  EXPECT_DOUBLE_EQ(again.area_um2, big.area_um2);
  EXPECT_DOUBLE_EQ(again.sta_arrival_ps, big.sta_arrival_ps);
}

TEST_F(SynthOsu, FlopOverheadIsMeasured) {
  const Calibration cal = calibrate(lib_, flow_);
  // OSU 0.18 um flops take a few hundred ps; the figure must be positive and sane.
  EXPECT_GT(cal.clk_to_q_ps, 50);
  EXPECT_GT(cal.setup_ps, 0);
  EXPECT_LT(cal.overhead_ps(), 3000);
}

TEST_F(SynthOsu, RetimedPipeMovesItsRegistersAndStaysTheRtl) {
  UnitSpec spec;
  spec.kind = UnitKind::kPipe;
  spec.format = core::parse_format("e4m3fn");
  spec.num_pipe_regs = 2;
  spec.retimed = true;
  const SynthJob job = make_unit_job(spec, lib_, 3000, default_rtl_dir());
  EXPECT_EQ(job.label, "osu018-pipe-e4m3fn-enc-rt-p2-3000ps");
  EXPECT_EQ(job.retime_enable, std::optional<std::string>("in_ready_o"));
  EXPECT_NE(
      std::find(job.parameters.begin(), job.parameters.end(), std::pair<std::string, std::string>("PipeConfig", "3")),
      job.parameters.end());
  const SynthResult r = run_synthesis(job, flow_);
  EXPECT_TRUE(r.retime_mode == 5 || r.retime_mode == 4) << r.retime_mode;
  // As written, two registers of operand, random word and tag (65 bits each) plus two valid
  // bits: 132 flops. Retimed into the datapath, where it narrows to an 8-bit code, fewer.
  EXPECT_GT(r.flops, 2);
  EXPECT_LT(r.flops, 132);
  EXPECT_TRUE(r.sta_reg2reg_ps);

  const EquivalenceResult same = check_retimed_equivalence(job, r, flow_, 4);
  EXPECT_TRUE(same.equivalent) << same.log;
  EXPECT_EQ(same.compared_from, 4);
  EXPECT_EQ(same.cycles, 8);
  // The check can fail: the same netlist against the RTL rounding toward zero instead.
  std::vector<std::pair<std::string, std::string>> rtz = job.parameters;
  for (auto& [k, v] : rtz)
    if (k == "Rounding") v = "1";
  const EquivalenceResult other = check_retimed_equivalence(job, r, flow_, 4, rtz);
  EXPECT_FALSE(other.equivalent);

  spec.retimed = false;
  EXPECT_THROW(check_retimed_equivalence(make_unit_job(spec, lib_, 3000, default_rtl_dir()), r, flow_), ConfigError);
}

TEST_F(SynthOsu, EncodeAreaGrowsWithMantissa) {
  // At a fixed exponent width the rounder and the packer widen with M.
  const SynthResult e5m2 = unit(UnitKind::kEncode, "E5M2");
  const SynthResult e5m4 = unit(UnitKind::kEncode, "E5M4");
  const SynthResult e5m10 = unit(UnitKind::kEncode, "E5M10");
  EXPECT_LT(e5m2.area_um2, e5m4.area_um2);
  EXPECT_LT(e5m4.area_um2, e5m10.area_um2);
  for (const SynthResult* r : {&e5m2, &e5m4, &e5m10}) {
    EXPECT_EQ(r->flops, 0);
    EXPECT_GT(r->abc_delay_ps, 200);  // more than a couple of 0.18 um gates
    EXPECT_LT(r->abc_delay_ps, 20000);
    EXPECT_NEAR(r->sta_arrival_ps, r->abc_delay_ps, 0.25 * r->abc_delay_ps);
  }
  // Decode is exact (no rounding), so it is smaller than the encoder of the same format.
  const SynthResult dec = unit(UnitKind::kDecode, "E5M10");
  EXPECT_GT(dec.area_um2, 0);
  EXPECT_LT(dec.area_um2, e5m10.area_um2);
}

// report_power on a real netlist: no input activity burns leakage only; dynamic power grows
// with the activity (random words toggle more than the planner's tensors) and with the clock,
// while the dynamic energy per value stays put.
TEST_F(SynthOsu, PowerFollowsTheMeasuredActivity) {
  UnitSpec spec;
  spec.kind = UnitKind::kEncode;
  spec.format = core::parse_format("E5M2");
  const SynthJob job = make_unit_job(spec, lib_, 3000, default_rtl_dir());
  const SynthResult run = run_synthesis(job, flow_);
  const std::vector<BitActivity> idle(32);
  const PowerResult none = measure_power(run, job, "fp32_i", idle, 0.3, flow_);
  EXPECT_DOUBLE_EQ(none.dynamic_w(), 0.0);
  EXPECT_GT(none.leakage_w, 0.0);
  const std::vector<uint32_t> tensors =
      read_stimulus(fs::path(VAPR_SOURCE_DIR) / "synth" / "stimulus" / "box_panda_default_fp32.f32");
  ASSERT_EQ(tensors.size(), 8192u);
  const PowerResult real = measure_power(run, job, "fp32_i", bit_activity(tensors, 32), 0.3, flow_);
  const PowerResult random = measure_power(run, job, "fp32_i", bit_activity(random_stimulus(4096), 32), 0.3, flow_);
  const PowerResult fast = measure_power(run, job, "fp32_i", bit_activity(random_stimulus(4096), 32), 0.6, flow_);
  EXPECT_GT(real.dynamic_w(), 0.0);
  EXPECT_GT(random.dynamic_w(), real.dynamic_w());
  EXPECT_NEAR(fast.dynamic_w(), 2 * random.dynamic_w(), 0.02 * random.dynamic_w());
  EXPECT_NEAR(fast.dynamic_w() / 0.6, random.dynamic_w() / 0.3, 0.02 * random.dynamic_w() / 0.3);
  // An input bus the netlist does not have is an error, not silently idle inputs.
  EXPECT_THROW(measure_power(run, job, "no_such_port", bit_activity(tensors, 32), 0.3, flow_), Error);
}

}  // namespace
}  // namespace vapr::synth
