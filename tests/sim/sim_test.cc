// The SystemC model: measured latency equals the RTL's pipeline depth and follows
// NumPipeRegs; data through pack -> memory -> unpack equals the library's round trip bit for
// bit; the memory path moves the bytes the format implies and responds to its parameters.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "vapr/core/catalog.h"
#include "vapr/core/convert.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/core/pack.h"
#include "vapr/sim/sim_config.h"

namespace vapr::sim {
namespace {

std::vector<uint32_t> some_floats(size_t n) {
  std::vector<uint32_t> v;
  uint32_t x = 12345;
  for (size_t i = 0; i < n; ++i) {
    x = x * 1664525u + 1013904223u;
    v.push_back(i % 7 == 0 ? 0x7F800000u | (x & 0x807FFFFFu) : x);  // Inf/NaN now and then
  }
  return v;
}

TEST(CastPipe, LatencyIsNumPipeRegsAndResultsMatchTheLibrary) {
  const auto inputs = some_floats(40);
  std::vector<int> seen;
  for (int regs : available_cast_pipe_regs()) {
    const CastPipeRun run = run_cast_pipe(regs, inputs);
    ASSERT_EQ(run.results.size(), inputs.size());
    for (int lat : run.latencies) EXPECT_EQ(lat, regs);
    // Back to back: one result per cycle after the fill.
    EXPECT_EQ(run.cycles, inputs.size() + static_cast<uint64_t>(regs));
    for (size_t i = 0; i < inputs.size(); ++i) {
      float v;
      std::memcpy(&v, &inputs[i], 4);
      EXPECT_EQ(run.results[i], core::encode(v, core::kE4M3Fn)) << i;
    }
    seen.push_back(run.latencies.front());
  }
  ASSERT_GE(seen.size(), 2u);
  EXPECT_NE(seen.front(), seen.back());  // the latency moves with NumPipeRegs
}

TEST(CastPipe, BackPressureLosesNothing) {
  const auto inputs = some_floats(33);
  const CastPipeRun run = run_cast_pipe(3, inputs, /*output_stalls=*/true);
  ASSERT_EQ(run.results.size(), inputs.size());
  for (size_t i = 0; i < inputs.size(); ++i) {
    float v;
    std::memcpy(&v, &inputs[i], 4);
    EXPECT_EQ(run.results[i], core::encode(v, core::kE4M3Fn)) << i;
    EXPECT_GE(run.latencies[i], 3);
  }
  EXPECT_GT(run.cycles, inputs.size() + 3);  // the stalls cost cycles
}

TEST(ConverterUnit, LatencyFollowsPipeRegsAndThroughputFollowsLanes) {
  for (int regs : available_pipe_regs()) {
    const UnitTiming t = measure_unit({"e4m3fn", 32, regs, 1}, /*unpack=*/true, 128);
    EXPECT_EQ(t.latency_cycles, regs);
    EXPECT_EQ(t.slices, 8);  // 32 lanes / 4 codes per word
    EXPECT_DOUBLE_EQ(t.values_per_cycle, 32.0);
  }
  const UnitTiming narrow = measure_unit({"E3M6", 8, 2, 1}, /*unpack=*/false, 64);
  EXPECT_EQ(narrow.values_per_word, 3);
  EXPECT_EQ(narrow.slices, 2);
  EXPECT_DOUBLE_EQ(narrow.values_per_cycle, 6.0);
  EXPECT_EQ(narrow.latency_cycles, 2);
}

SimConfig small(const std::string& format, Placement placement, Direction dir, uint64_t n) {
  SimConfig c;
  c.device = "h100_sxm5_80gb";
  c.path = from_device(gpu_model::find_device_profile(c.device));
  c.placement = placement;
  c.converter.format = format;
  c.stream.elements = n;
  c.stream.direction = dir;
  c.stream.warps = 8;
  return c;
}

TEST(MemoryPath, PackMemoryUnpackIsTheLibraryRoundTrip) {
  // Widths 4, 5, 6, 8, 10, 16, 32 (k = 8, 6, 5, 4, 3, 2, 1); 1001 elements leave a partial word.
  for (const char* format : {"E2M1", "E2M2", "e3m2fn", "e4m3fn", "e5m2", "E3M6", "fp16", "bf16:rtz", "fp32"}) {
    const SimResult r = simulate(small(format, Placement::kLsu, Direction::kStoreLoad, 1001));
    EXPECT_GT(r.values_checked, 1001u) << format;
    EXPECT_EQ(r.mismatches, 0u) << format;
    ASSERT_EQ(r.phases.size(), 2u);
  }
}

SimConfig bandwidth_bound(const std::string& format, Placement placement, uint64_t n) {
  SimConfig c = small(format, placement, Direction::kLoad, n);
  c.stream.warps = 0;  // the device's maximum: enough loads in flight to fill DRAM
  return c;
}

TEST(MemoryPath, BytesFollowTheFormat) {
  const uint64_t n = 32768;
  const SimResult fp32 = simulate(bandwidth_bound("fp32", Placement::kNone, n));
  EXPECT_EQ(fp32.phases[0].dram_bytes, 4 * n);
  for (const char* format : {"e4m3fn", "E3M6", "E2M1"}) {
    const SimResult r = simulate(bandwidth_bound(format, Placement::kLsu, n));
    const uint64_t packed = core::packed_bytes(n, core::parse_format(format));
    EXPECT_EQ(r.phases[0].dram_bytes, (packed + 31) / 32 * 32) << format;
    EXPECT_LT(r.phases[0].cycles, fp32.phases[0].cycles) << format;
    EXPECT_EQ(r.phases[0].converter_latency_min, 1);
  }
}

TEST(MemoryPath, TimingMovesWithBandwidthAndPipeline) {
  SimConfig c = small("fp16", Placement::kLsu, Direction::kLoad, 8192);
  const SimResult base = simulate(c);
  SimConfig slow = c;
  slow.path.dram_bytes_per_cycle /= 2;
  EXPECT_GT(simulate(slow).phases[0].cycles, base.phases[0].cycles);
  SimConfig deep = c;
  deep.converter.pipe_regs = 4;
  const SimResult d = simulate(deep);
  EXPECT_EQ(d.phases[0].converter_latency_min, 4);
  EXPECT_GT(d.phases[0].mean_load_latency_cycles, base.phases[0].mean_load_latency_cycles);
  // SM placement spends issue slots on conversion.
  const SimResult sm = simulate(small("E3M4", Placement::kSm, Direction::kLoad, 8192));
  EXPECT_GT(sm.phases[0].cvt_instructions, 0u);
  EXPECT_EQ(base.phases[0].cvt_instructions, 0u);
}

// The FST header block (type 0) opens the file: 8-byte big-endian block length, then start
// and end time, an endianness double, memory used, and the scope and variable counts; the
// timescale exponent follows the value-change section count.
struct FstHeader {
  uint64_t start = 0, end = 0, scopes = 0, vars = 0;
  int timescale = 0;
};

FstHeader read_fst_header(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::vector<unsigned char> b{std::istreambuf_iterator<char>(in), {}};
  EXPECT_GE(b.size(), 330u);
  if (b.size() < 330 || b[0] != 0) return {};
  auto u64 = [&](size_t at) {
    uint64_t v = 0;
    for (size_t i = 0; i < 8; ++i) v = v << 8 | b[at + i];
    return v;
  };
  return FstHeader{u64(9), u64(17), u64(41), u64(49), static_cast<signed char>(b[73])};
}

TEST(MemoryPath, WaveRecordsEverySliceForTheRequestedCyclesAndChangesNothing) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "vapr_sim_wave_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  SimConfig c = small("e4m3fn", Placement::kLsu, Direction::kStoreLoad, 4096);
  const SimResult plain = simulate(c);
  const uint64_t cycles = 200;
  const SimResult traced = simulate(c, {(dir / "four.fst").string(), cycles});
  ASSERT_EQ(traced.phases.size(), plain.phases.size());
  for (size_t i = 0; i < plain.phases.size(); ++i) EXPECT_EQ(traced.phases[i].cycles, plain.phases[i].cycles);
  EXPECT_EQ(traced.mismatches, 0u);
  EXPECT_FALSE(std::filesystem::exists(dir / "four.fst.tmp"));

  const FstHeader four = read_fst_header(dir / "four.fst");
  const double period = 1e-6 / c.path.sm_clock_mhz;  // seconds
  const double end_s = double(four.end) * std::pow(10.0, four.timescale);
  EXPECT_EQ(four.start, 0u);
  EXPECT_LE(end_s, cycles * period * 1.0001);
  EXPECT_GE(end_s, (cycles - 1) * period);
  // 32 lanes of an 8-bit format are four word slices, 8 lanes one: the same signals, 4 times.
  c.converter.lanes_per_cycle = 8;
  simulate(c, {(dir / "one.fst").string(), cycles});
  const FstHeader one = read_fst_header(dir / "one.fst");
  EXPECT_GT(one.vars, 100u);
  EXPECT_EQ(four.vars, 4 * one.vars);
  EXPECT_EQ(four.scopes, 4 * one.scopes);

  // Nothing to trace, or nowhere to write: an error and no file.
  EXPECT_THROW(simulate(small("fp32", Placement::kNone, Direction::kLoad, 64), {(dir / "none.fst").string(), 10}),
               ConfigError);
  EXPECT_THROW(simulate(c, {(dir / "missing" / "x.fst").string(), 10}), Error);
  EXPECT_THROW(simulate(c, {(dir / "zero.fst").string(), 0}), ConfigError);
  EXPECT_FALSE(std::filesystem::exists(dir / "none.fst"));
  EXPECT_FALSE(std::filesystem::exists(dir / "zero.fst"));
  std::filesystem::remove_all(dir);
}

TEST(SimConfig, RejectsWhatTheModelCannotRun) {
  SimConfig c = small("e4m3fn", Placement::kLsu, Direction::kLoad, 64);
  c.converter.pipe_regs = 3;
  try {
    simulate(c);
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("pipe-regs 3: the slice is built with NumPipeRegs in {0, 1, 2, 4}"),
              std::string::npos)
        << e.what();
  }
  c.converter.pipe_regs = 1;
  c.converter.format = "E3M3";
  EXPECT_THROW(simulate(c), ConfigError);
  c.converter.format = "e4m3fn";
  c.converter.lanes_per_cycle = 0;
  EXPECT_THROW(simulate(c), ConfigError);
}

}  // namespace
}  // namespace vapr::sim
