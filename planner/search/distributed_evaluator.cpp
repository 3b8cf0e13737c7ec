// The format search's evaluations over MPI ranks (distributed_evaluator.h).
#include "vapr/planner/search/distributed_evaluator.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cstdint>
#include <deque>
#include <exception>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "vapr/parallel/communicator.h"
#include "vapr/core/error.h"

namespace vapr::planner::search {
namespace {

using nlohmann::json;
constexpr int kWorkTag = 1, kOutcomeTag = 2, kStopTag = 3;
constexpr int kChunksAhead = 2;  // per rank: one being planned, one waiting in its mailbox

// Doubles travel as their bit patterns: exact, and infinities and NaNs survive.
uint64_t bits_of(double x) { return std::bit_cast<uint64_t>(x); }
double from_bits(const json& j) { return std::bit_cast<double>(j.get<uint64_t>()); }

std::string work_message(const std::string& env, const std::vector<PlanItem>& items, size_t first, size_t count) {
  json j{{"env", env}, {"items", json::array()}};
  for (size_t i = first; i < first + count; ++i) j["items"].push_back({genome_key(items[i].genome), items[i].problem});
  return j.dump();
}

}  // namespace

DistributedEvaluator::DistributedEvaluator(PlannerEvaluator& local, parallel::Communicator& comm, std::string env)
    : local_(local), comm_(comm), env_(std::move(env)) {}

void DistributedEvaluator::evaluate(const std::vector<Genome>& batch, const EvaluationDone& done,
                                    const StopRequested& stop) {
  const size_t per_config = static_cast<size_t>(problems());
  std::vector<PlanItem> items;  // configuration-major, as PlannerEvaluator::evaluate
  for (const Genome& g : batch)
    for (size_t p = 0; p < per_config; ++p) items.push_back(PlanItem{g, static_cast<int>(p)});
  // Every rank runs the same command, so the same --workers: a chunk keeps one rank's busy.
  const size_t chunk = static_cast<size_t>(std::max(1, local_.workers()));
  const size_t chunks = (items.size() + chunk - 1) / chunk;
  auto chunk_size = [&](size_t c) { return std::min(chunk, items.size() - c * chunk); };

  std::mutex mutex;  // guards what follows, and serialises `done`
  size_t next_chunk = 0;
  std::atomic<bool> failed{false};
  std::exception_ptr first_error;
  std::vector<std::vector<PlanOutcome>> outcomes(batch.size(), std::vector<PlanOutcome>(per_config));
  std::vector<size_t> remaining(batch.size(), per_config);

  auto fail = [&](std::exception_ptr e) {
    std::lock_guard<std::mutex> lock(mutex);
    if (!first_error) first_error = e;
    failed = true;
  };
  // The next chunk to hand out; none once stopped, failed or done.
  auto take = [&]() -> std::optional<size_t> {
    std::lock_guard<std::mutex> lock(mutex);
    if (failed || (stop && stop()) || next_chunk >= chunks) return std::nullopt;
    return next_chunk++;
  };
  auto record = [&](size_t item, const PlanOutcome& outcome) {
    std::lock_guard<std::mutex> lock(mutex);
    const size_t c = item / per_config;
    outcomes[c][item % per_config] = outcome;
    if (--remaining[c] == 0) done(c, combine_outcomes(outcomes[c]));
  };

  // Rank 0's own share, on a helper thread that never calls MPI.
  auto plan_locally = [&] {
    try {
      while (const std::optional<size_t> c = take()) {
        const std::vector<PlanItem> part(items.begin() + static_cast<std::ptrdiff_t>(*c * chunk),
                                         items.begin() + static_cast<std::ptrdiff_t>(*c * chunk + chunk_size(*c)));
        local_.plan(
            part, [&](size_t i, const PlanOutcome& o) { record(*c * chunk + i, o); },
            [&] { return failed || (stop && stop()); });
      }
    } catch (...) {
      fail(std::current_exception());
    }
  };

  std::vector<std::deque<size_t>> in_flight(static_cast<size_t>(comm_.size()));
  size_t outstanding = 0;
  auto send_chunk = [&](int rank, size_t c) {
    comm_.send(rank, kWorkTag, work_message(env_, items, c * chunk, chunk_size(c)));
    in_flight[static_cast<size_t>(rank)].push_back(c);
    ++outstanding;
  };
  for (int ahead = 0; ahead < kChunksAhead; ++ahead)
    for (int rank = 1; rank < comm_.size(); ++rank)
      if (const std::optional<size_t> c = take()) send_chunk(rank, *c);
  std::thread helper(plan_locally);
  // Each rank answers its chunks in the order they were sent (MPI keeps a pair's order).
  while (outstanding > 0) {
    const parallel::Communicator::Message m = comm_.receive(parallel::Communicator::kAny, kOutcomeTag);
    std::deque<size_t>& queue = in_flight[static_cast<size_t>(m.source)];
    --outstanding;
    try {
      if (queue.empty()) throw vapr::Error(fmt::format("internal: rank {} answered work it was not sent", m.source));
      const size_t c = queue.front();
      queue.pop_front();
      const json reply = json::parse(m.data);
      if (reply.contains("error"))
        throw vapr::Error(fmt::format("rank {}: {}", m.source, reply.at("error").get<std::string>()));
      const json& list = reply.at("outcomes");
      if (list.size() != chunk_size(c))
        throw vapr::Error(
            fmt::format("internal: rank {} answered {} of {} plans", m.source, list.size(), chunk_size(c)));
      for (size_t i = 0; i < list.size(); ++i)
        record(c * chunk + i,
               PlanOutcome{list[i].at(0).get<bool>(), from_bits(list[i].at(1)), from_bits(list[i].at(2))});
      if (const std::optional<size_t> next = take()) send_chunk(m.source, *next);
    } catch (...) {
      fail(std::current_exception());  // the chunks still in flight are collected before it is rethrown
    }
  }
  helper.join();
  if (first_error) std::rethrow_exception(first_error);
}

int serve_evaluations(parallel::Communicator& comm,
                      const std::function<PlannerEvaluator&(const std::string& env)>& evaluator_for,
                      std::string* reason) {
  for (;;) {
    const parallel::Communicator::Message m = comm.receive(0, parallel::Communicator::kAny);
    if (m.tag == kStopTag) {
      const json stop = json::parse(m.data);
      if (reason) *reason = stop.at("reason").get<std::string>();
      return stop.at("code").get<int>();
    }
    if (m.tag != kWorkTag) continue;  // nothing else is sent to a serving rank
    json reply;
    try {
      const json work = json::parse(m.data);
      const std::string env = work.at("env").get<std::string>();
      std::vector<PlanItem> items;
      for (const json& item : work.at("items"))
        items.push_back(
            PlanItem{parse_genome_key(item.at(0).get<std::string>(), "rank 0's work"), item.at(1).get<int>()});
      PlannerEvaluator& evaluator = evaluator_for(env);
      std::vector<std::optional<PlanOutcome>> outcomes(items.size());
      evaluator.plan(items, [&](size_t i, const PlanOutcome& o) { outcomes[i] = o; }, {});
      reply["outcomes"] = json::array();
      for (const std::optional<PlanOutcome>& o : outcomes) {
        if (!o) throw vapr::Error("internal: a plan of the chunk was not reported");
        reply["outcomes"].push_back({o->success, bits_of(o->seconds), bits_of(o->work_us)});
      }
    } catch (const std::exception& e) {
      reply = {{"error", e.what()}};
    }
    comm.send(0, kOutcomeTag, reply.dump());
  }
}

void stop_evaluation_ranks(parallel::Communicator& comm, int code, const std::string& reason) {
  const std::string message = json{{"code", code}, {"reason", reason}}.dump();
  for (int rank = 1; rank < comm.size(); ++rank) comm.send(rank, kStopTag, message);
}

}  // namespace vapr::planner::search
