// The sharded, resumable exhaustive check; see exhaustive.h.
#include "vapr/verify/exhaustive.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>

#include "vapr/core/atomic_file.h"
#include "vapr/core/document.h"
#include "vapr/core/error.h"
#include "vapr/core/number.h"
#include "vapr/verify/chunk_pool.h"
#include "vapr/verify/oracle.h"

namespace vapr::verify {
namespace {

constexpr uint32_t kStride = 1031;  // odd, so k -> k * kStride mod 4096 visits every chunk
constexpr size_t kBlock = 1 << 14;  // inputs per model call
constexpr size_t kMaxExamples = 8;
constexpr double kSaveEverySeconds = 10;

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

class SingleOutputGroup final : public GroupEncoder {
 public:
  explicit SingleOutputGroup(std::unique_ptr<BatchEncoder> encoder) : encoder_(std::move(encoder)) {}
  size_t outputs() const override { return 1; }
  void encode(const uint32_t* in, size_t n, const std::vector<uint8_t>&, uint32_t* out, size_t) override {
    encoder_->encode(in, out, n);
  }

 private:
  std::unique_ptr<BatchEncoder> encoder_;
};

// The oracle's table search, resumed from the last position while magnitudes ascend (they do
// within a chunk, so each chunk walks the table once).
class OracleEncoder final : public BatchEncoder {
 public:
  explicit OracleEncoder(const core::FpFormat& format) : oracle_(format) {}
  void encode(const uint32_t* in, uint32_t* out, size_t n) override {
    for (size_t i = 0; i < n; ++i) {
      const uint32_t magnitude = in[i] & 0x7FFFFFFFu;
      if (magnitude < last_magnitude_) cursor_ = 0;
      last_magnitude_ = magnitude;
      out[i] = oracle_.encode_monotone(in[i], cursor_);
    }
  }

 private:
  FormatOracle oracle_;
  size_t cursor_ = 0;
  uint32_t last_magnitude_ = 0;
};

class ReferenceEncoder final : public BatchEncoder {
 public:
  explicit ReferenceEncoder(const Reference& reference) : reference_(reference) {}
  void encode(const uint32_t* in, uint32_t* out, size_t n) override {
    for (size_t i = 0; i < n; ++i) out[i] = reference_.encode(in[i]);
  }

 private:
  const Reference& reference_;
};

void add_mismatch(ExhaustiveTarget& t, uint32_t in, uint32_t got, uint32_t want) {
  ++t.mismatches;
  if (t.examples.size() < kMaxExamples) t.examples.push_back({in, got, want});
}

void merge(ExhaustiveTarget& into, const ExhaustiveTarget& from) {
  into.inputs += from.inputs;
  into.mismatches += from.mismatches;
  into.seconds += from.seconds;
  for (const Mismatch& m : from.examples)
    if (into.examples.size() < kMaxExamples) into.examples.push_back(m);
}

// Empty tallies of the targets, for one thread's share of a chunk.
std::vector<ExhaustiveTarget> zero_tallies(size_t count) { return std::vector<ExhaustiveTarget>(count); }

// One thread's encoders and references; checks blocks of inputs for a subset of the targets.
class Checker {
 public:
  Checker(const std::vector<GroupFactory>& groups, const std::vector<ExhaustiveTarget>& targets) : targets_(targets) {
    groups_.resize(groups.size());
    outputs_.assign(groups.size(), 0);
    for (const ExhaustiveTarget& t : targets) {
      if (t.group >= groups.size()) throw Error(fmt::format("target '{}': no group {}", t.key, t.group));
      if (!groups_[t.group]) {
        groups_[t.group] = groups[t.group]();
        outputs_[t.group] = groups_[t.group]->outputs();
      }
      if (t.output >= outputs_[t.group])
        throw Error(fmt::format("target '{}': group {} has no output {}", t.key, t.group, t.output));
    }
    buffers_.resize(groups.size());
    for (size_t g = 0; g < groups.size(); ++g) buffers_[g].resize(outputs_[g] * kBlock);
    // Targets with the same expected_key share one reference pass per block.
    reference_of_.resize(targets.size());
    for (size_t t = 0; t < targets.size(); ++t) {
      reference_of_[t] = t;
      if (targets[t].expected_key.empty()) continue;
      for (size_t u = 0; u < t; ++u)
        if (targets[u].expected_key == targets[t].expected_key) {
          reference_of_[t] = reference_of_[u];
          break;
        }
    }
    references_.resize(targets.size());
    for (size_t t = 0; t < targets.size(); ++t)
      if (reference_of_[t] == t) references_[t] = targets[t].expected();
    expected_.resize(targets.size());
    expected_block_.assign(targets.size(), ~size_t{0});
  }

  void check(const uint32_t* in, size_t n, const std::vector<size_t>& which, std::vector<ExhaustiveTarget>& local) {
    // Which targets read each group, and the outputs a pass of it must write: fixed for the call.
    std::vector<std::vector<size_t>> readers(groups_.size());
    std::vector<std::vector<uint8_t>> wanted(groups_.size());
    for (size_t t : which) readers[targets_[t].group].push_back(t);
    for (size_t g = 0; g < groups_.size(); ++g) {
      wanted[g].assign(outputs_[g], 0);
      for (size_t t : readers[g]) wanted[g][targets_[t].output] = 1;
    }
    for (size_t i = 0; i < n; i += kBlock) {
      const size_t m = std::min(kBlock, n - i);
      ++block_serial_;
      // One pass of each group serves all of its targets: share its time among them.
      for (size_t g = 0; g < groups_.size(); ++g) {
        if (readers[g].empty()) continue;
        const double start = now_seconds();
        groups_[g]->encode(in + i, m, wanted[g], buffers_[g].data(), kBlock);
        const double share = (now_seconds() - start) / static_cast<double>(readers[g].size());
        for (size_t t : readers[g]) local[t].seconds += share;
      }
      for (size_t t : which) {
        const ExhaustiveTarget& target = targets_[t];
        const double start = now_seconds();
        const uint32_t* got = buffers_[target.group].data() + target.output * kBlock;
        const size_t r = reference_of_[t];
        std::vector<uint32_t>& want = expected_[r];
        if (expected_block_[r] != block_serial_) {
          want.resize(kBlock);
          references_[r]->encode(in + i, want.data(), m);
          expected_block_[r] = block_serial_;
        }
        ExhaustiveTarget& out = local[t];
        for (size_t k = 0; k < m; ++k)
          if (got[k] != want[k] && !same_result(got[k], want[k], target.format))
            add_mismatch(out, in[i + k], got[k], want[k]);
        out.inputs += m;
        out.seconds += now_seconds() - start;
      }
    }
  }

 private:
  const std::vector<ExhaustiveTarget>& targets_;
  std::vector<std::unique_ptr<GroupEncoder>> groups_;
  std::vector<size_t> outputs_;
  std::vector<std::vector<uint32_t>> buffers_;
  std::vector<size_t> reference_of_;  // first target with the same reference
  std::vector<std::unique_ptr<BatchEncoder>> references_;
  std::vector<std::vector<uint32_t>> expected_;  // per reference: its codes for the block
  std::vector<size_t> expected_block_;           // block serial the codes belong to
  size_t block_serial_ = 0;
};

// Chunk ranges as [[first, last_exclusive], ...] for the state file.
nlohmann::json ranges_of(const std::vector<uint8_t>& done) {
  nlohmann::json out = nlohmann::json::array();
  for (uint32_t c = 0; c < done.size();) {
    if (!done[c]) {
      ++c;
      continue;
    }
    uint32_t e = c;
    while (e < done.size() && done[e]) ++e;
    out.push_back({c, e});
    c = e;
  }
  return out;
}

// `others` holds the entries of the state file that this run does not check (other formats or
// units): they are written back unchanged, so a run on one target never loses another's progress.
nlohmann::json state_json(const std::vector<ExhaustiveTarget>& targets, const nlohmann::json& others,
                          const ExhaustiveSettings& s) {
  nlohmann::json j;
  j["schema"] = s.state_schema;
  j["chunk_bits"] = kExhaustiveChunkBits;
  j["shard"] = s.shard.text();
  j["entries"] = nlohmann::json::array();
  for (const ExhaustiveTarget& t : targets) {
    nlohmann::json e;
    e["key"] = t.key;
    e["rtl_sources"] = t.sources;
    e["done_chunks"] = ranges_of(t.done);
    e["inputs"] = t.inputs;
    e["mismatches"] = t.mismatches;
    e["seconds"] = t.seconds;
    e["examples"] = nlohmann::json::array();
    for (const Mismatch& m : t.examples) e["examples"].push_back({m.input, m.got, m.expected});
    j["entries"].push_back(e);
  }
  for (const nlohmann::json& e : others) j["entries"].push_back(e);
  return j;
}

// Reads the state file into `targets`; returns the entries no target matches. Every field is
// checked (types, ranges, inputs == finished chunks x chunk size), naming the file and entry.
nlohmann::json load_state(std::vector<ExhaustiveTarget>& targets, const ExhaustiveSettings& s) {
  const std::string& path = s.state;
  nlohmann::json others = nlohmann::json::array();
  if (!std::filesystem::exists(path)) return others;  // a fresh run
  if (!std::filesystem::is_regular_file(path)) throw ConfigError(fmt::format("--state {}: not a regular file", path));
  std::string key = "(none)";
  try {
    const nlohmann::json j = vapr::read_json_file(path);
    if (j.value("schema", "") != s.state_schema || j.value("chunk_bits", uint64_t{0}) != kExhaustiveChunkBits)
      throw ConfigError(fmt::format("{}: field 'schema'/'chunk_bits': not a {} file with {}-bit chunks", path,
                                    s.state_schema, kExhaustiveChunkBits));
    if (j.value("shard", "") != s.shard.text())
      throw ConfigError(fmt::format("{}: field 'shard' is '{}' but this run is --shard {}", path, j.value("shard", ""),
                                    s.shard.text()));
    for (const nlohmann::json& e : j.at("entries")) {
      key = e.at("key").get<std::string>();
      ExhaustiveTarget* target = nullptr;
      for (ExhaustiveTarget& t : targets)
        if (t.key == key) target = &t;
      if (target == nullptr) {
        others.push_back(e);
        continue;
      }
      // Progress made on other sources does not hold for this build's: start that entry again.
      if (const std::string made_with = e.value("rtl_sources", std::string("(not recorded)"));
          made_with != target->sources) {
        fmt::print(stderr,
                   "{}: entry '{}' was checked on RTL sources {}, this build's are {}: its progress does not apply, "
                   "starting it again\n",
                   path, key, made_with, target->sources);
        continue;
      }
      ExhaustiveTarget& t = *target;
      uint64_t done_chunks = 0;
      for (const nlohmann::json& r : e.at("done_chunks")) {
        const uint32_t a = r.at(0).get<uint32_t>(), b = r.at(1).get<uint32_t>();
        if (a > b || b > kExhaustiveChunks)
          throw ConfigError(
              fmt::format("{}: entry '{}': chunk range [{}, {}) outside 0..{}", path, key, a, b, kExhaustiveChunks));
        for (uint32_t c = a; c < b; ++c) done_chunks += t.done[c] ? 0 : 1, t.done[c] = 1;
      }
      const double inputs = e.at("inputs").get<double>();
      if (inputs != static_cast<double>(done_chunks * kExhaustiveChunk))
        throw ConfigError(fmt::format("{}: entry '{}': field 'inputs' is {} but its done_chunks hold {} inputs", path,
                                      key, inputs, done_chunks * kExhaustiveChunk));
      t.inputs = done_chunks * kExhaustiveChunk;
      t.mismatches =
          static_cast<uint64_t>(check_whole(fmt::format("{}: entry '{}': field 'mismatches'", path, key),
                                            e.at("mismatches").get<double>(), 0, static_cast<int64_t>(t.inputs)));
      t.seconds = check_finite(fmt::format("{}: entry '{}': field 'seconds'", path, key), e.at("seconds").get<double>(),
                               0, 1e12);
      for (const nlohmann::json& m : e.at("examples"))
        t.examples.push_back({m.at(0).get<uint32_t>(), m.at(1).get<uint32_t>(), m.at(2).get<uint32_t>()});
    }
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(fmt::format("{}: not a valid state file (entry '{}'): {}", path, key, e.what()));
  }
  return others;
}

}  // namespace

GroupFactory single_output_group(EncoderFactory encoder) {
  return [encoder = std::move(encoder)] { return std::make_unique<SingleOutputGroup>(encoder()); };
}

EncoderFactory oracle_encoder(const core::FpFormat& format) {
  return [format] { return std::make_unique<OracleEncoder>(format); };
}

EncoderFactory reference_encoder(const Reference& reference) {
  return [&reference] { return std::make_unique<ReferenceEncoder>(reference); };
}

Shard Shard::parse(const std::string& text, const std::string& option) {
  unsigned i = 0, n = 0;
  char slash = 0;
  std::istringstream in(text);
  if (!(in >> i >> slash >> n) || slash != '/' || n == 0 || i >= n || n > kExhaustiveChunks || !in.eof())
    throw ConfigError(fmt::format("{} '{}': expected i/n with 0 <= i < n <= {}", option, text, kExhaustiveChunks));
  return {i, n};
}

std::string Shard::text() const { return fmt::format("{}/{}", index, count); }
uint32_t Shard::first_chunk() const { return static_cast<uint32_t>(uint64_t{kExhaustiveChunks} * index / count); }
uint32_t Shard::last_chunk() const { return static_cast<uint32_t>(uint64_t{kExhaustiveChunks} * (index + 1) / count); }

RunSummary run_exhaustive(const std::vector<GroupFactory>& groups, std::vector<ExhaustiveTarget>& targets,
                          const ExhaustiveSettings& settings) {
  for (ExhaustiveTarget& t : targets) t.done.assign(kExhaustiveChunks, 0);
  nlohmann::json other_entries = nlohmann::json::array();
  std::unique_ptr<FileLock> state_lock;  // one run per state file, held until the run ends
  if (!settings.state.empty()) {
    state_lock = std::make_unique<FileLock>(settings.state);
    other_entries = load_state(targets, settings);
  }
  const double start = now_seconds();
  const uint32_t first_chunk = settings.shard.first_chunk(), last_chunk = settings.shard.last_chunk();
  // Chunks of this shard in strided order, each with the targets that still need it.
  std::vector<std::pair<uint32_t, std::vector<size_t>>> work;
  for (uint32_t k = 0; k < kExhaustiveChunks; ++k) {
    const uint32_t c = static_cast<uint32_t>((uint64_t{k} * kStride) % kExhaustiveChunks);
    if (c < first_chunk || c >= last_chunk) continue;
    std::vector<size_t> which;
    for (size_t t = 0; t < targets.size(); ++t)
      if (!targets[t].done[c]) which.push_back(t);
    if (!which.empty()) work.emplace_back(c, std::move(which));
  }
  Progress progress;
  for (const auto& w : work) progress.pairs_todo += w.second.size();

  // Workers merge their tallies under `mutex`; the state is written under it too.
  std::mutex mutex;
  std::atomic<uint64_t> pairs_done{0}, conversions{0};
  const auto stopping = [&] {
    return (settings.stop && settings.stop->load()) ||
           (settings.time_limit > 0 && now_seconds() - start >= settings.time_limit);
  };
  const auto save_state = [&] {
    if (settings.state.empty()) return;
    const std::lock_guard<std::mutex> lock(mutex);
    write_file_atomically(settings.state, state_json(targets, other_entries, settings).dump() + "\n");
  };
  const auto show_progress = [&] {
    progress.pairs_done = pairs_done.load();
    progress.elapsed = now_seconds() - start;
    progress.conversions = conversions.load();
    if (settings.progress) settings.progress(progress);
  };
  double last_save = now_seconds();
  const auto progress_and_periodic_save = [&] {
    show_progress();
    if (now_seconds() - last_save > kSaveEverySeconds) {
      save_state();
      last_save = now_seconds();
    }
  };
  const auto make_worker = [&](int) {
    return
        [&, checker = Checker(groups, targets), in = std::vector<uint32_t>(kExhaustiveChunk)](uint64_t item) mutable {
          const auto& [chunk, which] = work[item];
          const uint32_t base = chunk << kExhaustiveChunkBits;
          for (uint32_t i = 0; i < kExhaustiveChunk; ++i) in[i] = base + i;
          std::vector<ExhaustiveTarget> local = zero_tallies(targets.size());
          checker.check(in.data(), kExhaustiveChunk, which, local);
          const std::lock_guard<std::mutex> lock(mutex);
          for (size_t t : which) {
            merge(targets[t], local[t]);
            targets[t].done[chunk] = 1;
            conversions += local[t].inputs;
          }
          pairs_done += which.size();
        };
  };
  // A failed run still saves what its finished chunks proved, then fails.
  std::exception_ptr failure;
  try {
    for_each_chunk(work.size(), settings.threads, make_worker, progress_and_periodic_save, stopping);
  } catch (...) {
    failure = std::current_exception();
  }
  show_progress();
  save_state();
  if (failure) std::rethrow_exception(failure);
  return {now_seconds() - start, conversions.load()};
}

RunSummary run_sampled(const std::vector<GroupFactory>& groups, std::vector<ExhaustiveTarget>& targets,
                       const std::vector<uint32_t>& inputs, int threads) {
  const double start = now_seconds();
  const int workers = std::max(1, threads);
  std::vector<size_t> all(targets.size());
  for (size_t t = 0; t < targets.size(); ++t) all[t] = t;
  std::mutex mutex;
  uint64_t conversions = 0;
  // One chunk per worker: an equal share of the inputs.
  const auto make_worker = [&](int) {
    return [&, checker = Checker(groups, targets)](uint64_t w) mutable {
      std::vector<ExhaustiveTarget> local = zero_tallies(targets.size());
      const size_t a = inputs.size() * w / workers, b = inputs.size() * (w + 1) / workers;
      checker.check(inputs.data() + a, b - a, all, local);
      const std::lock_guard<std::mutex> lock(mutex);
      for (size_t t = 0; t < targets.size(); ++t) {
        merge(targets[t], local[t]);
        conversions += local[t].inputs;
      }
    };
  };
  for_each_chunk(static_cast<uint64_t>(workers), workers, make_worker, {});
  return {now_seconds() - start, conversions};
}

}  // namespace vapr::verify
