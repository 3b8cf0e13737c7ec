// `vapr rtl-verify`: the Verilated RTL converter units against vapr::core, bit for bit.
//
// Sampled (default): the 2^22-input boundary set of the CI suite. --exhaustive: all 2^32
// FP32 inputs, in 4096 chunks of 2^20 (one sign, ascending magnitude per chunk), visited in a
// strided order (chunk k*1031 mod 4096) so that a partial run already covers every exponent
// range. Work is spread over --threads workers, each with its own Verilated models; the
// fixed-format model converts every chunk into all fixed units in one pass, the configurable
// unit (vapr_cast_multi) is re-selected per format. --shard i/n restricts the run to the
// i-th of n contiguous chunk ranges; --state FILE records the finished chunks of every
// (unit, format) and is rewritten atomically every few seconds, so an interrupted run
// resumes where it stopped. The report carries inputs, mismatches and seconds per (unit,
// format), the command, git revision, CPU, and the measured conversions per second.
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <filesystem>
#include <memory>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli/commands.h"
#include "cli/options.h"
#include "vapr/core/atomic_file.h"
#include "vapr/core/convert.h"
#include "vapr/core/document.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/core/number.h"
#include "vapr/core/progress.h"
#include "vapr/core/provenance.h"
#include "vapr/generated/rtl_verify_m0_units_hash.h"
#include "vapr/generated/rtl_verify_units_hash.h"
#include "vapr/rtl/models.h"
#include "vapr/verify/checks.h"

namespace vapr::cli {
namespace {

constexpr uint64_t kChunkBits = 20;
constexpr uint64_t kChunk = uint64_t{1} << kChunkBits;
constexpr uint32_t kChunks = static_cast<uint32_t>((uint64_t{1} << 32) / kChunk);  // 4096
constexpr uint32_t kStride = 1031;  // odd, so k -> k*kStride mod 4096 visits every chunk
constexpr size_t kBlock = 1 << 14;  // inputs per model call
constexpr size_t kMaxExamples = 8;

struct Options {
  bool exhaustive = false;
  std::string unit = "both";
  std::vector<std::string> formats;
  int threads = 1;
  std::string shard = "0/1";
  std::string state;
  std::string report;
  double time_limit = 0;  // seconds; 0 = none
  std::string wave;       // FST file of the replayed conversions; "" = none
  int wave_values = 64;   // first inputs replayed per format
};

// Set by SIGINT/SIGTERM: workers finish their current chunk, then the state and report are
// written as usual.
std::atomic<bool> g_stop{false};
extern "C" void request_stop(int) { g_stop = true; }

// One (unit, format) under test and its running tally.
struct Target {
  std::string unit;   // "fixed" or "multi"
  std::string label;  // every name the format is known by
  core::FpFormat format;
  bool no_mantissa = false;        // fixed with M = 0: a slot of the no-mantissa model
  int slot = -1;                   // fixed: slot in the fixed (or no-mantissa) model
  rtl::MultiModel::Select select;  // multi: how to select it
  std::vector<uint8_t> done;       // exhaustive: per chunk
  uint64_t inputs = 0;
  uint64_t mismatches = 0;
  double seconds = 0;  // worker time spent on this target
  std::vector<verify::Mismatch> examples;
};

std::string key_of(const Target& t) { return t.unit + "|" + core::format_name(t.format); }

// The hash of the RTL sources a target's results depend on: the M = 0 units have their own.
const char* rtl_sources_of(const Target& t) {
  return t.no_mantissa ? generated::kRtlVerifyM0UnitsHash : generated::kRtlVerifyUnitsHash;
}

void add_mismatch(Target& t, uint32_t in, uint32_t got, uint32_t want) {
  ++t.mismatches;
  if (t.examples.size() < kMaxExamples) t.examples.push_back({in, got, want});
}

std::pair<uint32_t, uint32_t> parse_shard(const std::string& text) {
  unsigned i = 0, n = 0;
  char slash = 0;
  std::istringstream in(text);
  if (!(in >> i >> slash >> n) || slash != '/' || n == 0 || i >= n || n > kChunks || !in.eof())
    throw ConfigError(fmt::format("--shard '{}': expected i/n with 0 <= i < n <= {}", text, kChunks));
  return {i, n};
}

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
// units): they are written back unchanged, so a run on one format never loses another's progress.
nlohmann::json state_json(const std::vector<Target>& targets, const nlohmann::json& others, const std::string& shard) {
  nlohmann::json j;
  j["schema"] = "vapr.rtl-verify-state/1";
  j["chunk_bits"] = kChunkBits;
  j["shard"] = shard;
  j["entries"] = nlohmann::json::array();
  for (const Target& t : targets) {
    nlohmann::json e;
    e["key"] = key_of(t);
    e["rtl_sources"] = rtl_sources_of(t);
    e["done_chunks"] = ranges_of(t.done);
    e["inputs"] = t.inputs;
    e["mismatches"] = t.mismatches;
    e["seconds"] = t.seconds;
    e["examples"] = nlohmann::json::array();
    for (const verify::Mismatch& m : t.examples) e["examples"].push_back({m.input, m.got, m.expected});
    j["entries"].push_back(e);
  }
  for (const nlohmann::json& e : others) j["entries"].push_back(e);
  return j;
}

// Reads the state file into `targets`; returns the entries no target matches. Every field is
// checked (types, ranges, inputs == finished chunks x chunk size), naming the file and entry.
nlohmann::json load_state(const std::string& path, std::vector<Target>& targets, const std::string& shard) {
  nlohmann::json others = nlohmann::json::array();
  if (!std::filesystem::exists(path)) return others;  // a fresh run
  if (!std::filesystem::is_regular_file(path)) throw ConfigError(fmt::format("--state {}: not a regular file", path));
  std::string key = "(none)";
  try {
    const nlohmann::json j = vapr::read_json_file(path);
    if (j.value("schema", "") != "vapr.rtl-verify-state/1" || j.value("chunk_bits", 0u) != kChunkBits)
      throw ConfigError(
          fmt::format("{}: field 'schema'/'chunk_bits': not a vapr.rtl-verify-state/1 file "
                      "with {}-bit chunks",
                      path, kChunkBits));
    if (j.value("shard", "") != shard)
      throw ConfigError(
          fmt::format("{}: field 'shard' is '{}' but this run is --shard {}", path, j.value("shard", ""), shard));
    for (const nlohmann::json& e : j.at("entries")) {
      key = e.at("key").get<std::string>();
      Target* target = nullptr;
      for (Target& t : targets)
        if (key_of(t) == key) target = &t;
      if (target == nullptr) {
        others.push_back(e);
        continue;
      }
      // Progress made on other RTL does not hold for this build's: start that entry again.
      if (const std::string made_with = e.value("rtl_sources", std::string("(not recorded)"));
          made_with != rtl_sources_of(*target)) {
        fmt::print(stderr,
                   "rtl-verify: {}: entry '{}' was checked on RTL sources {}, this build's are {}: its "
                   "progress does not apply, starting it again\n",
                   path, key, made_with, rtl_sources_of(*target));
        continue;
      }
      Target& t = *target;
      uint64_t done_chunks = 0;
      for (const nlohmann::json& r : e.at("done_chunks")) {
        const uint32_t a = r.at(0).get<uint32_t>(), b = r.at(1).get<uint32_t>();
        if (a > b || b > kChunks)
          throw ConfigError(
              fmt::format("{}: entry '{}': chunk range [{}, {}) outside 0..{}", path, key, a, b, kChunks));
        for (uint32_t c = a; c < b; ++c) done_chunks += t.done[c] ? 0 : 1, t.done[c] = 1;
      }
      const double inputs = e.at("inputs").get<double>();
      if (inputs != static_cast<double>(done_chunks * kChunk))
        throw ConfigError(fmt::format("{}: entry '{}': field 'inputs' is {} but its done_chunks hold {} inputs", path,
                                      key, inputs, done_chunks * kChunk));
      t.inputs = done_chunks * kChunk;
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

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Checks inputs in[0..n) of every target in `which` (indices into targets); results are
// accumulated into `local` (one Target copy per target, merged by the caller).
class Checker {
 public:
  explicit Checker(const std::vector<Target>& targets) : targets_(targets) {
    for (const Target& t : targets) {
      if (t.unit != "fixed") {
        if (!multi_) multi_.emplace();
      } else if (t.no_mantissa) {
        if (!m0_) m0_.emplace();
      } else if (!fixed_) {
        fixed_.emplace();
      }
    }
    if (fixed_) buffer_.resize(fixed_->slots().size() * kBlock);
    if (m0_) m0_buffer_.resize(m0_->slots().size() * kBlock);
    multi_out_.resize(kBlock);
    // Targets of the same format (fixed and multi) share vapr::core's expected codes.
    group_.resize(targets.size());
    for (size_t t = 0; t < targets.size(); ++t) {
      group_[t] = t;
      for (size_t u = 0; u < t; ++u)
        if (targets[u].format == targets[t].format) {
          group_[t] = group_[u];
          break;
        }
    }
    expected_.resize(targets.size());
    expected_block_.assign(targets.size(), ~size_t{0});
  }

  void check(const uint32_t* in, size_t n, const std::vector<size_t>& which, std::vector<Target>& local) {
    for (size_t i = 0; i < n; i += kBlock) {
      const size_t m = std::min(kBlock, n - i);
      ++block_serial_;
      // One pass of each fixed-format model serves all of its targets: share its time among them.
      if (fixed_) pass(which, false, local, [&] { fixed_->encode(in + i, nullptr, m, buffer_.data(), kBlock); });
      if (m0_) pass(which, true, local, [&] { m0_->encode(in + i, nullptr, m, m0_buffer_.data(), kBlock); });
      for (size_t t : which) {
        const Target& target = targets_[t];
        const double start = now_seconds();
        const uint32_t* got;
        if (target.unit == "fixed") {
          got = (target.no_mantissa ? m0_buffer_ : buffer_).data() + static_cast<size_t>(target.slot) * kBlock;
        } else {
          multi_->encode(target.select, in + i, nullptr, multi_out_.data(), m);
          got = multi_out_.data();
        }
        Target& out = local[t];
        std::vector<uint32_t>& want = expected_[group_[t]];
        if (expected_block_[group_[t]] != block_serial_) {
          want.resize(kBlock);
          for (size_t k = 0; k < m; ++k) want[k] = core::fp32_to_fpn(in[i + k], target.format);
          expected_block_[group_[t]] = block_serial_;
        }
        for (size_t k = 0; k < m; ++k) {
          if (got[k] != want[k] && !verify::same_result(got[k], want[k], target.format))
            add_mismatch(out, in[i + k], got[k], want[k]);
        }
        out.inputs += m;
        out.seconds += now_seconds() - start;
      }
    }
  }

 private:
  // Runs `encode` when a target in `which` reads that model and charges its time to them.
  template <class Encode>
  void pass(const std::vector<size_t>& which, bool no_mantissa, std::vector<Target>& local, Encode encode) {
    std::vector<size_t> readers;
    for (size_t t : which)
      if (targets_[t].unit == "fixed" && targets_[t].no_mantissa == no_mantissa) readers.push_back(t);
    if (readers.empty()) return;
    const double start = now_seconds();
    encode();
    const double share = (now_seconds() - start) / static_cast<double>(readers.size());
    for (size_t t : readers) local[t].seconds += share;
  }
  const std::vector<Target>& targets_;
  std::optional<rtl::FixedModel> fixed_;
  std::optional<rtl::NoMantissaModel> m0_;
  std::optional<rtl::MultiModel> multi_;
  std::vector<uint32_t> buffer_, m0_buffer_, multi_out_;
  std::vector<size_t> group_;                    // first target with the same format
  std::vector<std::vector<uint32_t>> expected_;  // per group: core's codes for the block
  std::vector<size_t> expected_block_;           // block serial the codes belong to
  size_t block_serial_ = 0;
};

void merge(Target& into, const Target& from) {
  into.inputs += from.inputs;
  into.mismatches += from.mismatches;
  into.seconds += from.seconds;
  for (const verify::Mismatch& m : from.examples)
    if (into.examples.size() < kMaxExamples) into.examples.push_back(m);
}

std::vector<Target> zero_copies(const std::vector<Target>& targets) {
  std::vector<Target> out(targets.size());
  for (size_t t = 0; t < targets.size(); ++t) {
    out[t].unit = targets[t].unit;
    out[t].format = targets[t].format;
  }
  return out;
}

std::string markdown(const Options& o, const std::vector<Target>& targets, double seconds, uint64_t run_conversions,
                     double run_seconds, uint32_t shard_chunks, const std::string& shard) {
  std::string md = fmt::format(
      "# RTL verification against vapr::core ({})\n\n"
      "- command: `{}`\n- git revision: {}\n- CPU: {}\n- threads: {}\n- shard: {} ({} of {} chunks of 2^{} inputs)\n"
      "- date: {}\n- this invocation: {:.1f} s wall, {} conversions checked, {:.3g} conversions/s\n\n"
      "Each row is one RTL unit: `fixed` = the vapr_encode instance of that format in "
      "vapr_verif_fixed_top (vapr_encode_m0 in vapr_verif_m0_top for M = 0), `multi` = vapr_cast_multi selected for "
      "it. Every RTL code is "
      "compared with vapr::core::fp32_to_fpn (NaN codes count as equal when both are NaN; the "
      "test suite checks them bit-exactly). `inputs` counts the inputs checked so far "
      "(accumulated over resumed runs); an exhaustive row is complete at 4294967296. `seconds` "
      "is worker time (model + comparison) spent on the row; the fixed model's pass is shared "
      "among the fixed rows.\n\n"
      "| unit | format | canonical | inputs | complete | mismatches | seconds |\n|---|---|---|---:|---:|---:|---:|\n",
      o.exhaustive ? "exhaustive" : "sampled", command_line(), git_revision(), cpu_description(), o.threads, shard,
      shard_chunks, kChunks, kChunkBits, utc_timestamp(), seconds, run_conversions,
      run_seconds > 0 ? static_cast<double>(run_conversions) / run_seconds : 0.0);
  for (const Target& t : targets) {
    std::string complete;
    if (o.exhaustive) {
      const auto done = static_cast<uint32_t>(std::count(t.done.begin(), t.done.end(), uint8_t{1}));
      complete = fmt::format("{:.1f}%", 100.0 * done / shard_chunks);
    } else {
      complete = "sample";
    }
    md += fmt::format("| {} | {} | {} | {} | {} | {} | {:.1f} |\n", t.unit, t.label, core::format_name(t.format),
                      t.inputs, complete, t.mismatches, t.seconds);
  }
  bool any = false;
  for (const Target& t : targets)
    for (const verify::Mismatch& m : t.examples) {
      if (!any) md += "\n## Mismatch examples\n\n| unit | format | input | got | expected |\n|---|---|---|---|---|\n";
      any = true;
      md += fmt::format("| {} | {} | 0x{:08x} | 0x{:x} | 0x{:x} |\n", t.unit, core::format_name(t.format), m.input,
                        m.got, m.expected);
    }
  return md;
}

nlohmann::ordered_json report_json(const Options& o, const std::vector<Target>& targets, double seconds,
                                   uint64_t run_conversions, double run_seconds, uint32_t shard_chunks,
                                   const std::string& shard) {
  nlohmann::ordered_json j;
  j["schema"] = "vapr.rtl-verify/1";
  j["mode"] = o.exhaustive ? "exhaustive" : "sampled";
  j["command"] = command_line();
  j["git_revision"] = git_revision();
  j["cpu"] = cpu_description();
  j["threads"] = o.threads;
  j["shard"] = shard;
  j["shard_chunks"] = shard_chunks;
  j["chunk_bits"] = kChunkBits;
  j["date"] = utc_timestamp();
  j["wall_seconds"] = seconds;
  j["run_conversions"] = run_conversions;
  j["conversions_per_second"] = run_seconds > 0 ? static_cast<double>(run_conversions) / run_seconds : 0.0;
  j["results"] = nlohmann::ordered_json::array();
  for (const Target& t : targets) {
    nlohmann::ordered_json r;
    r["unit"] = t.unit;
    r["format"] = t.label;
    r["canonical"] = core::format_name(t.format);
    r["inputs"] = t.inputs;
    if (o.exhaustive) r["chunks_done"] = std::count(t.done.begin(), t.done.end(), uint8_t{1});
    r["mismatches"] = t.mismatches;
    r["seconds"] = t.seconds;
    r["examples"] = nlohmann::ordered_json::array();
    for (const verify::Mismatch& m : t.examples)
      r["examples"].push_back({{"input", fmt::format("0x{:08x}", m.input)},
                               {"got", fmt::format("0x{:x}", m.got)},
                               {"expected", fmt::format("0x{:x}", m.expected)}});
    j["results"].push_back(r);
  }
  return j;
}

// --wave: replays, per format the configurable unit can express, first the inputs that
// mismatched (any unit) and then the first `wave_values` inputs of the run through one traced
// vapr_cast_multi lane, encoding each input and decoding the code back, into one FST file. The
// waveform shows the configurable unit: a fixed unit's mismatch appears as the same inputs on
// the configurable unit, whose result the summary line compares with vapr::core.
void write_wave(const Options& o, const std::vector<Target>& targets, const std::vector<uint32_t>& first_inputs) {
  const std::filesystem::path tmp = o.wave + ".tmp";
  uint64_t replayed = 0, differing = 0;
  std::string formats;
  {
    rtl::WaveModel wave(tmp.string());
    std::vector<std::string> seen;
    for (const Target& t : targets) {
      const std::string name = core::format_name(t.format);
      if (std::find(seen.begin(), seen.end(), name) != seen.end()) continue;
      seen.push_back(name);
      const auto select = wave.select_for(t.format);
      if (!select) {
        fmt::print(stderr, "rtl-verify: --wave: '{}' is not in vapr_cast_multi's table; not in the waveform\n",
                   t.label);
        continue;
      }
      std::vector<uint32_t> inputs;
      for (const Target& u : targets)
        if (core::format_name(u.format) == name)
          for (const verify::Mismatch& m : u.examples) inputs.push_back(m.input);
      inputs.insert(inputs.end(), first_inputs.begin(),
                    first_inputs.begin() + std::min<size_t>(first_inputs.size(), static_cast<size_t>(o.wave_values)));
      for (const uint32_t in : inputs) {
        const uint32_t code = wave.convert(*select, false, in);
        wave.convert(*select, true, code);
        ++replayed;
        if (code != core::encode(std::bit_cast<float>(in), t.format)) ++differing;
      }
      formats += (formats.empty() ? "" : ", ") +
                 fmt::format("{} (fmt_sel {}, {} inputs)", name, select->fmt_sel, inputs.size());
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, o.wave, ec);
  if (ec) throw Error(fmt::format("--wave {}: cannot rename {} into place: {}", o.wave, tmp.string(), ec.message()));
  fmt::print(stderr,
             "rtl-verify: wrote {}: {} conversions, each an encode then a decode at 1 ns a step: {}; {} encodes differ "
             "from vapr::core. View: gtkwave {}\n",
             o.wave, replayed, formats.empty() ? "no format" : formats, differing, o.wave);
}

void run(const Options& o) {
  if (o.threads < 1) throw ConfigError("--threads must be at least 1");
  if (o.unit != "fixed" && o.unit != "multi" && o.unit != "both")
    throw ConfigError(fmt::format("--unit '{}': expected fixed, multi or both", o.unit));
  const auto [shard_index, shard_count] = parse_shard(o.shard);
  const uint32_t first_chunk = static_cast<uint32_t>(uint64_t{kChunks} * shard_index / shard_count);
  const uint32_t last_chunk = static_cast<uint32_t>(uint64_t{kChunks} * (shard_index + 1) / shard_count);

  std::vector<verify::VerifiedFormat> formats;
  if (o.formats.empty()) {
    formats = verify::formats_to_verify();
  } else {
    for (const std::string& name : o.formats) formats.push_back({name, core::parse_format(name)});
  }
  const rtl::FixedModel probe_fixed;
  const rtl::NoMantissaModel probe_m0;
  const rtl::MultiModel probe_multi;
  std::vector<Target> targets;
  for (const char* unit : {"fixed", "multi"}) {
    if (o.unit != "both" && o.unit != unit) continue;
    for (const verify::VerifiedFormat& v : formats) {
      if (v.format.rounding == core::Rounding::kStochastic)
        throw ConfigError(
            fmt::format("format '{}': stochastic rounding needs random words; the test "
                        "suite checks it (rtl_test), this command does not",
                        v.label));
      Target t;
      t.unit = unit;
      t.label = v.label;
      t.format = v.format;
      t.done.assign(kChunks, 0);
      if (t.unit == "fixed") {
        t.no_mantissa = v.format.man_bits == 0;
        t.slot = t.no_mantissa ? probe_m0.slot_of(v.format) : probe_fixed.slot_of(v.format);
        if (t.slot < 0)
          throw ConfigError(fmt::format("format '{}': {} has no unit for it", v.label,
                                        t.no_mantissa ? "vapr_verif_m0_top" : "vapr_verif_fixed_top"));
      } else {
        const auto select = probe_multi.select_for(v.format);
        if (!select)
          throw ConfigError(fmt::format("format '{}': vapr_cast_multi's table cannot express it{}", v.label,
                                        v.format.man_bits == 0 ? " (it has no M = 0 format: use --unit fixed)" : ""));
        t.select = *select;
      }
      targets.push_back(std::move(t));
    }
  }
  nlohmann::json other_entries = nlohmann::json::array();
  std::unique_ptr<FileLock> state_lock;  // one run per state file, held until the run ends
  if (!o.state.empty() && o.exhaustive) {
    state_lock = std::make_unique<FileLock>(o.state);
    other_entries = load_state(o.state, targets, o.shard);
  }

  const double start = now_seconds();
  std::mutex mutex;
  uint64_t run_conversions = 0;
  double run_worker_seconds = 0;

  if (!o.exhaustive) {
    const std::vector<uint32_t> inputs = verify::boundary_inputs();
    std::vector<size_t> all(targets.size());
    for (size_t t = 0; t < targets.size(); ++t) all[t] = t;
    // Split the sample across threads.
    std::vector<std::thread> pool;
    for (int w = 0; w < o.threads; ++w) {
      pool.emplace_back([&, w] {
        Checker checker(targets);
        std::vector<Target> local = zero_copies(targets);
        const size_t a = inputs.size() * w / o.threads, b = inputs.size() * (w + 1) / o.threads;
        checker.check(inputs.data() + a, b - a, all, local);
        std::lock_guard<std::mutex> lock(mutex);
        for (size_t t = 0; t < targets.size(); ++t) {
          merge(targets[t], local[t]);
          run_conversions += local[t].inputs;
          run_worker_seconds += local[t].seconds;
        }
      });
    }
    for (std::thread& t : pool) t.join();
  } else {
    // Chunks of this shard in strided order, each with the targets that still need it.
    std::vector<std::pair<uint32_t, std::vector<size_t>>> work;
    for (uint32_t k = 0; k < kChunks; ++k) {
      const uint32_t c = static_cast<uint32_t>((uint64_t{k} * kStride) % kChunks);
      if (c < first_chunk || c >= last_chunk) continue;
      std::vector<size_t> which;
      for (size_t t = 0; t < targets.size(); ++t)
        if (!targets[t].done[c]) which.push_back(t);
      if (!which.empty()) work.emplace_back(c, std::move(which));
    }
    uint64_t todo = 0;
    for (const auto& w : work) todo += w.second.size();
    fmt::print(stderr, "rtl-verify: {} targets, {} (chunk, target) pairs of 2^{} inputs to do in shard {}\n",
               targets.size(), todo, kChunkBits, o.shard);
    std::signal(SIGINT, request_stop);
    std::signal(SIGTERM, request_stop);
    std::atomic<size_t> next{0};
    std::atomic<uint64_t> pairs_done{0};
    std::atomic<int> running{o.threads};
    std::condition_variable wake;
    std::vector<std::thread> pool;
    for (int w = 0; w < o.threads; ++w) {
      pool.emplace_back([&] {
        Checker checker(targets);
        std::vector<uint32_t> in(kChunk);
        for (size_t item; !g_stop && (o.time_limit <= 0 || now_seconds() - start < o.time_limit) &&
                          (item = next.fetch_add(1)) < work.size();) {
          const auto& [chunk, which] = work[item];
          const uint32_t base = chunk << kChunkBits;
          for (uint32_t i = 0; i < kChunk; ++i) in[i] = base + i;
          std::vector<Target> local = zero_copies(targets);
          checker.check(in.data(), kChunk, which, local);
          std::lock_guard<std::mutex> lock(mutex);
          for (size_t t : which) {
            merge(targets[t], local[t]);
            targets[t].done[chunk] = 1;
            run_conversions += local[t].inputs;
            run_worker_seconds += local[t].seconds;
          }
          pairs_done += which.size();
        }
        if (--running == 0) wake.notify_all();
      });
    }
    // Progress and periodic state saves from this thread.
    double last_save = now_seconds();
    for (;;) {
      std::unique_lock<std::mutex> lock(mutex);
      const bool finished = wake.wait_for(lock, std::chrono::seconds(2), [&] { return running.load() == 0; });
      const double elapsed = now_seconds() - start;
      fmt::print(stderr, "\rrtl-verify: {:6.2f}% of shard work ({}), {:.3g} conversions/s   ",
                 todo ? 100.0 * static_cast<double>(pairs_done.load()) / static_cast<double>(todo) : 100.0,
                 core::progress_text(pairs_done.load(), todo, elapsed, "chunks"),
                 elapsed > 0 ? static_cast<double>(run_conversions) / elapsed : 0.0);
      if (!o.state.empty() && (finished || now_seconds() - last_save > 10)) {
        write_file_atomically(o.state, state_json(targets, other_entries, o.shard).dump() + "\n");
        last_save = now_seconds();
      }
      if (finished) break;
    }
    fmt::print(stderr, "\n");
    for (std::thread& t : pool) t.join();
  }

  const double seconds = now_seconds() - start;
  uint64_t mismatches = 0;
  for (const Target& t : targets) {
    mismatches += t.mismatches;
    fmt::print("  {:<5} {:<34} {:>11} inputs {:>6} mismatches {:>9.1f} s\n", t.unit, t.label, t.inputs, t.mismatches,
               t.seconds);
  }
  const uint32_t shard_chunks = last_chunk - first_chunk;
  fmt::print("{} targets, {} mismatches; this run: {} conversions in {:.1f} s wall = {:.3g} conversions/s\n",
             targets.size(), mismatches, run_conversions, seconds,
             seconds > 0 ? static_cast<double>(run_conversions) / seconds : 0.0);
  if (!o.report.empty()) {
    write_files_atomically(
        {{o.report + ".json",
          report_json(o, targets, seconds, run_conversions, seconds, shard_chunks, o.shard).dump(2) + "\n"},
         {o.report + ".md", markdown(o, targets, seconds, run_conversions, seconds, shard_chunks, o.shard)}});
    fmt::print("wrote {}.md and {}.json\n", o.report, o.report);
  }
  (void)run_worker_seconds;
  if (!o.wave.empty()) {
    // The run's first inputs: the boundary set's head, or chunk 0 (0, 1, 2, ...) when exhaustive.
    std::vector<uint32_t> first = o.exhaustive ? std::vector<uint32_t>() : verify::boundary_inputs();
    if (o.exhaustive)
      for (int i = 0; i < o.wave_values; ++i) first.push_back(static_cast<uint32_t>(i));
    write_wave(o, targets, first);
  }
  if (mismatches != 0) throw Error(fmt::format("{} mismatches between the RTL and vapr::core", mismatches));
}

}  // namespace

void add_rtl_verify_command(CLI::App& app) {
  auto o = std::make_shared<Options>();
  auto* cmd =
      app.add_subcommand("rtl-verify",
                         "Check the Verilated RTL converter units (fixed-format and configurable) against vapr::core, "
                         "on the boundary set or all 2^32 FP32 inputs; exits non-zero on any mismatch");
  cmd->add_flag("--exhaustive", o->exhaustive, "All 2^32 FP32 inputs per format (resumable with --state)");
  cmd->add_option("--unit", o->unit, "fixed, multi or both")->capture_default_str();
  cmd->add_option("-f,--format", o->formats, "Only these formats (repeatable); default: presets, catalog, variants");
  add_threads_option(cmd, &o->threads, "Worker threads");
  cmd->add_option("--shard", o->shard, "i/n: only the i-th of n chunk ranges")->capture_default_str();
  cmd->add_option("--state", o->state, "Resume file: finished chunks per (unit, format), rewritten atomically");
  add_finite_option(cmd, "--time-limit", &o->time_limit, 0, 1e9,
                    "Stop taking new chunks after this many seconds (state and report are kept; 0: none)");
  cmd->add_option("--report", o->report, "Write PREFIX.md and PREFIX.json (atomically)");
  add_path_option(cmd, "--wave", &o->wave,
                  "Write an FST waveform (gtkwave FILE) of one configurable-unit lane converting each format's "
                  "mismatching inputs, then its first --wave-values inputs");
  cmd->add_option("--wave-values", o->wave_values, "Inputs per format in the --wave waveform, 1..65536")
      ->check(CLI::Range(1, 65536))
      ->capture_default_str();
  cmd->callback([o] { run(*o); });
}

}  // namespace vapr::cli
