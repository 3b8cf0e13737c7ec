// Traces: round trip, folding, Perfetto export, and a table of malformed traces that must be
// rejected with the offending position.
#include "vapr/core/trace.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <tuple>

#include "vapr/core/error.h"

namespace vapr::core {
namespace {

const char* kGood = R"({"schema": "vapr.trace/1", "source": {"gpu": "test GPU", "storage": "fp32"},
 "invocations": [
  {"kernel": "forward_kinematics", "phase": "ik", "attempt": 0, "iteration": 0, "time_us": 10.0,
   "grid": [4, 1, 1], "block": [128, 1, 1], "other_read_bytes": 2800,
   "tensors": [{"name": "out_spheres", "access": "write", "elements": 23600, "bytes": 94400, "nonzero": 1.0}]},
  {"kernel": "forward_kinematics", "phase": "ik", "attempt": 0, "iteration": 1, "time_us": 12.0,
   "grid": [4, 1, 1], "block": [128, 1, 1], "other_read_bytes": 2800,
   "tensors": [{"name": "out_spheres", "access": "write", "elements": 23600, "bytes": 94400, "nonzero": 1.0}]},
  {"kernel": "self_collision", "phase": "ik", "attempt": 0, "iteration": 1, "time_us": 7.5,
   "tensors": [{"name": "out_spheres", "access": "read", "elements": 23600, "bytes": 47200},
               {"name": "out_vec", "access": "write", "elements": 23600, "bytes": 23600, "nonzero": 0.01}]}
 ]})";

TEST(Trace, ParsesAndRoundTrips) {
  const Trace t = parse_trace(kGood, "good");
  ASSERT_EQ(t.invocations.size(), 3u);
  EXPECT_EQ(t.source_field("gpu"), "test GPU");
  EXPECT_EQ(t.invocations[2].tensor_bytes(), 47200u + 23600u);
  EXPECT_EQ(t.invocations[2].tensors[0].nonzero, 1.0);  // default
  const Trace back = parse_trace(trace_to_json(t), "back");
  ASSERT_EQ(back.invocations.size(), 3u);
  EXPECT_EQ(back.invocations[1].time_us, 12.0);
  EXPECT_EQ(back.invocations[0].grid, (std::array<uint32_t, 3>{4, 1, 1}));
}

TEST(Trace, FoldingKeepsTotalsAndShapes) {
  const Trace folded = fold_repeats(parse_trace(kGood, "good"));
  ASSERT_EQ(folded.invocations.size(), 2u);
  const KernelInvocation& fk = folded.invocations[0];
  EXPECT_EQ(fk.repeat, 2u);
  EXPECT_DOUBLE_EQ(fk.time_us, 11.0);
  EXPECT_EQ(*fk.time_us_min, 10.0);
  EXPECT_EQ(*fk.time_us_max, 12.0);
  EXPECT_EQ(fk.tensor_bytes(), 94400u);
  EXPECT_EQ(parse_trace(trace_to_json(folded), "f").invocations[0].repeat, 2u);
}

TEST(Trace, FoldingAveragesTheNonzeroFraction) {
  Trace t;
  for (double nonzero : {0.2, 0.4, 0.9}) {
    KernelInvocation k;
    k.kernel = "fk";
    k.time_us = 1;
    k.tensors.push_back({Tensor::kOutSpheres, Access::kWrite, 400, 1600, nonzero});
    t.invocations.push_back(k);
  }
  const Trace folded = fold_repeats(t);
  ASSERT_EQ(folded.invocations.size(), 1u);
  EXPECT_EQ(folded.invocations[0].repeat, 3u);
  EXPECT_NEAR(folded.invocations[0].tensors[0].nonzero, 0.5, 1e-12);
}

// Two records of 2^32 - 1 calls each cannot fold into one 32-bit repeat: they stay apart
// (they once folded to 4294967294).
TEST(Trace, FoldingNeverOverflowsTheRepeatCount) {
  Trace t;
  for (int i = 0; i < 2; ++i) {
    KernelInvocation k;
    k.kernel = "fk";
    k.time_us = 1;
    k.repeat = 0xFFFFFFFFu;
    t.invocations.push_back(k);
  }
  const Trace folded = fold_repeats(t);
  ASSERT_EQ(folded.invocations.size(), 2u);
  EXPECT_EQ(folded.invocations[0].repeat, 0xFFFFFFFFu);
  EXPECT_EQ(folded.invocations[1].repeat, 0xFFFFFFFFu);
}

// Three identical planner iterations of two kernels, then a different one.
Trace iterations_trace() {
  Trace t;
  for (uint32_t it = 0; it < 4; ++it) {
    for (const char* kernel : {"fk", "coll"}) {
      KernelInvocation k;
      k.kernel = kernel;
      k.phase = Phase::kIk;
      k.iteration = it;
      k.time_us = 10.0 + it;
      const uint64_t elements = it < 3 ? 400 : 800;
      k.tensors.push_back({Tensor::kOutSpheres, Access::kWrite, elements, elements * 4, 1.0});
      t.invocations.push_back(k);
    }
  }
  return t;
}

TEST(Trace, IterationFoldingMakesLoops) {
  const Trace folded = fold_iterations(iterations_trace());
  ASSERT_EQ(folded.invocations.size(), 4u);
  EXPECT_EQ(folded.invocations[0].loop_count, 3u);
  EXPECT_EQ(folded.invocations[1].loop_id, folded.invocations[0].loop_id);
  EXPECT_DOUBLE_EQ(folded.invocations[0].time_us, 11.0);  // mean of 10, 11, 12
  EXPECT_EQ(*folded.invocations[0].time_us_max, 12.0);
  EXPECT_EQ(folded.invocations[2].loop_id, 0u);
  EXPECT_EQ(folded.invocations[0].count(), 3u);
  // Lossless for the model: total invocations, time and bytes are unchanged.
  auto totals = [](const Trace& t) {
    double time = 0;
    uint64_t calls = 0, bytes = 0;
    for (const KernelInvocation& k : t.invocations) {
      time += k.time_us * static_cast<double>(k.count());
      calls += k.count();
      bytes += k.tensor_bytes() * k.count();
    }
    return std::tuple(time, calls, bytes);
  };
  EXPECT_EQ(totals(folded), totals(iterations_trace()));
  const Trace back = parse_trace(trace_to_json(folded), "loops");
  EXPECT_EQ(back.invocations[1].loop_count, 3u);
  // The Perfetto export expands the loop again: 8 events.
  const auto j = nlohmann::json::parse(trace_to_perfetto(folded));
  int complete = 0;
  for (const auto& e : j["traceEvents"]) complete += e["ph"] == "X";
  EXPECT_EQ(complete, 8);
}

// The L-BFGS pairs held differ from iteration to iteration with the same work: folding keeps
// their mean, as for the time, and still makes loops (recording them as bytes broke that).
TEST(Trace, FoldingAveragesTheLbfgsPairs) {
  Trace t = iterations_trace();
  for (size_t i = 0; i < t.invocations.size(); ++i) t.invocations[i].lbfgs_pairs = static_cast<double>(i / 2);
  const Trace folded = fold_iterations(t);
  ASSERT_EQ(folded.invocations.size(), 4u);
  EXPECT_EQ(folded.invocations[0].loop_count, 3u);
  EXPECT_DOUBLE_EQ(*folded.invocations[0].lbfgs_pairs, 1.0);  // mean of 0, 1, 2
  EXPECT_DOUBLE_EQ(*folded.invocations[2].lbfgs_pairs, 3.0);
  const Trace back = parse_trace(trace_to_json(folded), "pairs");
  EXPECT_DOUBLE_EQ(*back.invocations[0].lbfgs_pairs, 1.0);
  // A record without pairs is other work: it does not fold with one that has them.
  Trace mixed;
  mixed.invocations = {t.invocations[0], t.invocations[0]};
  mixed.invocations[1].lbfgs_pairs.reset();
  EXPECT_EQ(fold_repeats(mixed).invocations.size(), 2u);
}

// The work sequence ignores how a trace is folded and what each call cost: the same plan traced
// by the CPU backend (unfolded, no launch shapes) and a GPU (folded, timed) compares equal.
TEST(Trace, WorkSequenceIgnoresFoldingTimesAndShapes) {
  const Trace flat = iterations_trace();
  Trace gpu = fold_iterations(flat);
  for (KernelInvocation& k : gpu.invocations) {
    k.time_us *= 3;
    k.grid = {7, 1, 1};
    for (TensorAccess& t : k.tensors) t.bytes /= 4;  // stored narrow
  }
  EXPECT_EQ(first_work_difference(flat, gpu), std::nullopt);
  const std::vector<WorkStep> steps = work_sequence(gpu);
  ASSERT_EQ(steps.size(), 8u);  // fk, coll alternate: nothing merges across kernels
  EXPECT_EQ(steps[0].kernel, "fk");
  EXPECT_EQ(steps[6].tensors[0].elements, 800u);
  // One more call, or another size, is a difference that names the step.
  Trace longer = flat;
  longer.invocations.push_back(flat.invocations.back());
  EXPECT_EQ(first_work_difference(flat, longer),
            "step 7: ik coll attempt 0 x1 (800 tensor values, 0 other bytes) | "
            "ik coll attempt 0 x2 (800 tensor values, 0 other bytes)");
  Trace bigger = flat;
  bigger.invocations[2].tensors[0].elements = 404;
  EXPECT_EQ(first_work_difference(flat, bigger).value().rfind("step 2: ik fk attempt 0 x1 (400", 0), 0u);
}

TEST(Trace, PerfettoExportHasOneEventPerRecord) {
  const auto j = nlohmann::json::parse(trace_to_perfetto(parse_trace(kGood, "good")));
  int complete = 0;
  double last_end = 0;
  for (const auto& e : j["traceEvents"]) {
    if (e["ph"] != "X") continue;
    ++complete;
    EXPECT_GE(e["ts"].get<double>(), last_end);  // laid end to end
    last_end = e["ts"].get<double>() + e["dur"].get<double>();
  }
  EXPECT_EQ(complete, 3);
  EXPECT_DOUBLE_EQ(last_end, 29.5);
}

struct BadTrace {
  const char* text;
  const char* message_part;
};
void PrintTo(const BadTrace& b, std::ostream* os) { *os << b.message_part; }
class MalformedTrace : public ::testing::TestWithParam<BadTrace> {};

TEST_P(MalformedTrace, IsRejectedWithThePosition) {
  try {
    parse_trace(GetParam().text, "t.json");
    FAIL() << "accepted";
  } catch (const TraceError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("t.json: ", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find(GetParam().message_part), std::string::npos) << e.what();
  }
}

#define INV(body) R"({"schema": "vapr.trace/1", "invocations": [)" body "]}"
INSTANTIATE_TEST_SUITE_P(
    Table, MalformedTrace,
    ::testing::Values(
        BadTrace{R"({"schema": "vapr.trace/1", "invocations": [{"kernel": "fk", "phase": "ik")",
                 "malformed JSON at byte"},
        BadTrace{"", "malformed JSON at byte"},
        BadTrace{R"({"schema": "vapr.trace/1", "schema": "vapr.trace/1", "invocations": []})",
                 "key 'schema' appears twice"},
        BadTrace{INV(R"({"kernel": "fk", "phase": "ik", "attempt": 0, "iteration": 0, "time_us": 1e99999})"),
                 "malformed JSON"},
        BadTrace{
            INV(R"({"kernel": "fk", "phase": "ik", "attempt": 0, "iteration": 0, "time_us": 1, "tensors": [{"name": "out_vec", "access": "read", "elements": 4611686018427387904, "bytes": 16}]})"),
            "/invocations/0/tensors/0/elements: 4611686018427387904 is more than 2^40 values"},
        BadTrace{R"({"schema": "vapr.trace/2", "invocations": []})", "/schema: \"vapr.trace/2\" is not supported"},
        BadTrace{R"({"invocations": []})", "missing required key 'schema'"},
        BadTrace{R"({"schema": "vapr.trace/1"})", "missing required key 'invocations'"},
        BadTrace{R"({"schema": "vapr.trace/1", "invocations": [], "extra": 1})", "/extra: unknown key"},
        BadTrace{INV(R"({"phase": "ik", "attempt": 0, "iteration": 0, "time_us": 1})"),
                 "/invocations/0: missing required key 'kernel'"},
        BadTrace{INV(R"({"kernel": "fk", "phase": "warmup", "attempt": 0, "iteration": 0, "time_us": 1})"),
                 "/invocations/0/phase: unknown phase 'warmup'"},
        BadTrace{INV(R"({"kernel": "fk", "phase": "ik", "attempt": -1, "iteration": 0, "time_us": 1})"),
                 "/invocations/0/attempt: expected an integer >= 0"},
        BadTrace{INV(R"({"kernel": "fk", "phase": "ik", "attempt": 0, "iteration": 0.5, "time_us": 1})"),
                 "/invocations/0/iteration: expected an integer"},
        BadTrace{INV(R"({"kernel": "fk", "phase": "ik", "attempt": 0, "iteration": 0, "time_us": -1})"),
                 "/invocations/0/time_us: -1 is outside"},
        BadTrace{INV(R"({"kernel": "fk", "phase": "ik", "attempt": 0, "iteration": 0, "time_us": "fast"})"),
                 "/invocations/0/time_us: expected a number"},
        BadTrace{INV(R"({"kernel": "fk", "phase": "ik", "attempt": 0, "iteration": 0, "time_us": 1, "repeat": 0})"),
                 "/invocations/0/repeat: must be at least 1"},
        BadTrace{
            INV(R"({"kernel": "fk", "phase": "ik", "attempt": 0, "iteration": 0, "time_us": 1, "time_us_min": 2})"),
            "/invocations/0/time_us_min: 2 is outside"},
        BadTrace{INV(R"({"kernel": "fk", "phase": "ik", "attempt": 0, "iteration": 0, "time_us": 1, "grid": [1, 2]})"),
                 "/invocations/0/grid: expected [x, y, z]"},
        BadTrace{
            INV(R"({"kernel": "fk", "phase": "ik", "attempt": 0, "iteration": 0, "time_us": 1, "l2_hit_rate": 1.5})"),
            "/invocations/0/l2_hit_rate: 1.5 is outside"},
        BadTrace{
            INV(R"({"kernel": "fk", "phase": "ik", "attempt": 0, "iteration": 0, "time_us": 1, "lbfgs_pairs": -2})"),
            "/invocations/0/lbfgs_pairs: -2 is outside"},
        BadTrace{
            INV(R"({"kernel": "fk", "phase": "ik", "attempt": 0, "iteration": 0, "time_us": 1, "tensors": [{"name": "spheres", "access": "read", "elements": 4, "bytes": 16}]})"),
            "/invocations/0/tensors/0/name: unknown tensor 'spheres'"},
        BadTrace{
            INV(R"({"kernel": "fk", "phase": "ik", "attempt": 0, "iteration": 0, "time_us": 1, "tensors": [{"name": "out_vec", "access": "modify", "elements": 4, "bytes": 16}]})"),
            "/invocations/0/tensors/0/access: 'modify' is not read or write"},
        BadTrace{
            INV(R"({"kernel": "fk", "phase": "ik", "attempt": 0, "iteration": 0, "time_us": 1, "tensors": [{"name": "out_vec", "access": "read", "elements": 400, "bytes": 100}]})"),
            "/invocations/0/tensors/0/bytes: 100 bytes cannot hold 400 values"},
        BadTrace{
            INV(R"({"kernel": "fk", "phase": "ik", "attempt": 0, "iteration": 0, "time_us": 1, "tensors": [{"name": "out_vec", "access": "read", "elements": 4, "bytes": 16}, {"name": "out_vec", "access": "read", "elements": 4, "bytes": 16}]})"),
            "/invocations/0/tensors/1: tensor 'out_vec' is listed twice"},
        BadTrace{INV(R"({"kernel": "fk", "phase": "ik", "attempt": 0, "iteration": 0, "time_us": 1, "speed": 3})"),
                 "/invocations/0/speed: unknown key"},
        BadTrace{INV(R"({"kernel": "fk", "phase": "ik", "attempt": 0, "iteration": 0, "time_us": 1}, 7)"),
                 "/invocations/1: expected an object"},
        BadTrace{INV(R"({"kernel": "fk", "phase": "ik", "attempt": 0, "iteration": 0, "time_us": 1, "loop": [1, 0]})"),
                 "/invocations/0/loop: id and count must be at least 1"},
        BadTrace{INV(R"({"kernel": "a", "phase": "ik", "attempt": 0, "iteration": 0, "time_us": 1, "loop": [1, 3]},
                     {"kernel": "b", "phase": "ik", "attempt": 0, "iteration": 0, "time_us": 1, "loop": [1, 4]})"),
                 "/invocations/1/loop: loop 1 has count 4 here and 3 before"},
        BadTrace{INV(R"({"kernel": "a", "phase": "ik", "attempt": 0, "iteration": 0, "time_us": 1, "loop": [1, 3]},
                     {"kernel": "b", "phase": "ik", "attempt": 0, "iteration": 3, "time_us": 1},
                     {"kernel": "a", "phase": "ik", "attempt": 0, "iteration": 4, "time_us": 1, "loop": [1, 3]})"),
                 "/invocations/2/loop: loop 1 resumes after other records"}));
#undef INV

}  // namespace
}  // namespace vapr::core
