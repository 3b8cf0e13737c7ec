// vapr_cast_pipe's handshake: with random valid/ready stall patterns every accepted operation
// leaves exactly once, in order, no sooner than NumPipeRegs cycles after it was accepted and
// with vapr::core's result; when never stalled the latency is exactly NumPipeRegs and one
// operation completes per cycle; flush empties the pipeline. Units with 0, 1, 2 and 3
// registers, in each register placement (vapr_verif_pipe_top). Set VAPR_TRACE=file.fst to get
// a waveform of a run.
#include <gtest/gtest.h>

#include <cstdio>
#include <deque>
#include <filesystem>
#include <random>

#include <unistd.h>

#include "vapr/core/convert.h"
#include "vapr/rtl/models.h"

namespace vapr::rtl {
namespace {

struct Issued {
  uint32_t operand;
  uint32_t random;
  uint16_t tag;
  uint64_t accepted_cycle;
};

uint32_t expected_result(const PipeModel::UnitConfig& u, const Issued& op) {
  if (u.decode) return core::fpn_to_fp32(op.operand & u.format.code_mask(), u.format);
  return core::fp32_to_fpn(op.operand, u.format, op.random);
}

struct RunStats {
  uint64_t accepted = 0;
  uint64_t delivered = 0;
  uint64_t errors = 0;
  uint64_t min_latency = ~uint64_t{0};
  uint64_t max_latency = 0;
  uint64_t first_delivery_cycle = 0;
  uint64_t last_delivery_cycle = 0;
};

// Drives unit `unit` for `cycles` cycles; p_valid / p_ready: probability that the source
// offers an operation / the sink takes one in a cycle.
RunStats drive(PipeModel& model, int unit, uint64_t cycles, double p_valid, double p_ready, uint32_t seed) {
  const PipeModel::UnitConfig& cfg = PipeModel::units()[unit];
  std::mt19937 rng(seed);
  std::bernoulli_distribution valid_dist(p_valid), ready_dist(p_ready);
  std::deque<Issued> in_flight;
  RunStats st;
  uint16_t next_tag = 0;
  PipeModel::Inputs in;
  bool have_pending = false;
  for (uint64_t cycle = 0; cycle < cycles; ++cycle) {
    if (!have_pending) {  // the source holds its operation until it is accepted
      in.operand = rng();
      if (cfg.decode) in.operand &= cfg.format.code_mask();
      in.random = rng();
      in.tag = next_tag;
      have_pending = true;
    }
    in.in_valid = valid_dist(rng);
    in.out_ready = ready_dist(rng);
    model.set_inputs(unit, in);
    const PipeModel::Outputs out = model.outputs(unit);
    if (in.in_valid && out.in_ready) {
      in_flight.push_back({in.operand, in.random, in.tag, cycle});
      ++next_tag;
      ++st.accepted;
      have_pending = false;
    }
    if (out.out_valid && in.out_ready) {
      if (in_flight.empty()) {
        ++st.errors;  // an output nobody put in
      } else {
        const Issued op = in_flight.front();
        in_flight.pop_front();
        const uint64_t latency = cycle - op.accepted_cycle;
        st.min_latency = std::min(st.min_latency, latency);
        st.max_latency = std::max(st.max_latency, latency);
        if (out.tag != op.tag || out.result != expected_result(cfg, op)) ++st.errors;
        if (st.delivered == 0) st.first_delivery_cycle = cycle;
        st.last_delivery_cycle = cycle;
        ++st.delivered;
      }
    }
    model.tick();
  }
  // Drain: keep the sink ready until everything left.
  in.in_valid = false;
  in.out_ready = true;
  model.set_inputs(unit, in);
  for (uint64_t cycle = cycles; cycle < cycles + 16 && !in_flight.empty(); ++cycle) {
    const PipeModel::Outputs out = model.outputs(unit);
    if (out.out_valid) {
      const Issued op = in_flight.front();
      in_flight.pop_front();
      if (out.tag != op.tag || out.result != expected_result(cfg, op)) ++st.errors;
      ++st.delivered;
    }
    model.tick();
  }
  const PipeModel::Outputs out = model.outputs(unit);
  if (out.out_valid || out.busy) ++st.errors;  // nothing may remain or appear from nowhere
  return st;
}

class CastPipe : public ::testing::TestWithParam<int> {};

TEST_P(CastPipe, NeverStalledIsOnePerCycleAtTheDocumentedLatency) {
  const int unit = GetParam();
  const int regs = PipeModel::units()[unit].num_pipe_regs;
  PipeModel model;
  model.reset();
  constexpr uint64_t kCycles = 2000;
  const RunStats st = drive(model, unit, kCycles, 1.0, 1.0, 1);
  EXPECT_EQ(st.errors, 0u);
  EXPECT_EQ(st.accepted, kCycles);
  EXPECT_EQ(st.delivered, kCycles);
  EXPECT_EQ(st.min_latency, static_cast<uint64_t>(regs));
  EXPECT_EQ(st.max_latency, static_cast<uint64_t>(regs));
  // kCycles - regs results within the driven window: one per cycle after the fill.
  EXPECT_EQ(st.first_delivery_cycle, static_cast<uint64_t>(regs));
}

TEST_P(CastPipe, RandomStallsLoseNothingAndKeepOrder) {
  const int unit = GetParam();
  const int regs = PipeModel::units()[unit].num_pipe_regs;
  PipeModel model;
  model.reset();
  const double patterns[][2] = {{0.5, 0.5}, {0.9, 0.3}, {0.3, 0.9}, {1.0, 0.7}, {0.7, 1.0}};
  uint32_t seed = 100;
  for (const auto& p : patterns) {
    const RunStats st = drive(model, unit, 5000, p[0], p[1], seed++);
    EXPECT_EQ(st.errors, 0u) << "p_valid " << p[0] << " p_ready " << p[1];
    EXPECT_EQ(st.delivered, st.accepted);
    EXPECT_GT(st.accepted, 1000u);
    EXPECT_GE(st.min_latency, static_cast<uint64_t>(regs));
  }
}

TEST_P(CastPipe, FlushEmptiesThePipeline) {
  const int unit = GetParam();
  const int regs = PipeModel::units()[unit].num_pipe_regs;
  PipeModel model;
  model.reset();
  PipeModel::Inputs in;
  in.operand = 0x3F800000u;
  in.in_valid = true;
  in.out_ready = false;  // fill the registers
  model.set_inputs(unit, in);
  for (int c = 0; c < regs + 2; ++c) model.tick();
  EXPECT_EQ(model.outputs(unit).busy, regs > 0);
  in.in_valid = false;
  model.set_inputs(unit, in);
  model.set_flush(true);
  model.tick();
  model.set_flush(false);
  const PipeModel::Outputs out = model.outputs(unit);
  EXPECT_FALSE(out.busy);
  EXPECT_FALSE(out.out_valid);
}

INSTANTIATE_TEST_SUITE_P(Units, CastPipe, ::testing::Range(0, PipeModel::kUnits),
                         [](const ::testing::TestParamInfo<int>& param_info) {
                           const PipeModel::UnitConfig& u = PipeModel::units()[param_info.param];
                           return "regs" + std::to_string(u.num_pipe_regs) + (u.pipe_config == 3 ? "_retimed" : "");
                         });

TEST(CastPipeTrace, WritesAnFstWaveformOnRequest) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("vapr_pipe_trace_" + std::to_string(::getpid()) + ".fst");
  {
    PipeModel model(path.string());
    EXPECT_EQ(model.trace_path(), path.string());
    model.reset();
    drive(model, 3, 200, 0.7, 0.7, 5);
  }
  ASSERT_TRUE(std::filesystem::exists(path));
  EXPECT_GT(std::filesystem::file_size(path), 200u);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace vapr::rtl
