// `vapr rtl-verify`: the Verilated RTL converter units against vapr::core, bit for bit.
//
// Sampled (default): the 2^22-input boundary set of the CI suite. --exhaustive: all 2^32 FP32
// inputs through verify::run_exhaustive (verify/exhaustive.h: chunks, strided order, shards,
// the resumable state file). This file builds the targets (one per unit and format: the
// fixed-format tops convert a chunk into all their slots in one pass, the configurable unit
// vapr_cast_multi is re-selected per format), prints progress, and writes the report: inputs,
// mismatches and seconds per (unit, format), the command, git revision, CPU, and the measured
// conversions per second.
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <csignal>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/options.h"
#include "vapr/core/atomic_file.h"
#include "vapr/core/convert.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/core/progress.h"
#include "vapr/core/provenance.h"
#include "vapr/generated/rtl_verify_m0_units_hash.h"
#include "vapr/generated/rtl_verify_units_hash.h"
#include "vapr/rtl/models.h"
#include "vapr/verify/checks.h"
#include "vapr/verify/exhaustive.h"

namespace vapr::cli {
namespace {

using verify::kExhaustiveChunkBits;
using verify::kExhaustiveChunks;
using Target = verify::ExhaustiveTarget;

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

// The encoder groups of a run: every target reads one output of one of them.
enum Group : size_t { kFixedGroup = 0, kNoMantissaGroup = 1, kMultiGroup = 2 };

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
      shard_chunks, kExhaustiveChunks, kExhaustiveChunkBits, utc_timestamp(), seconds, run_conversions,
      run_seconds > 0 ? static_cast<double>(run_conversions) / run_seconds : 0.0);
  for (const Target& t : targets) {
    std::string complete;
    if (o.exhaustive) {
      const auto done = static_cast<uint32_t>(std::count(t.done.begin(), t.done.end(), uint8_t{1}));
      complete = fmt::format("{:.1f}%", 100.0 * done / shard_chunks);
    } else {
      complete = "sample";
    }
    md += fmt::format("| {} | {} | {} | {} | {} | {} | {:.1f} |\n", t.encoder, t.label, core::format_name(t.format),
                      t.inputs, complete, t.mismatches, t.seconds);
  }
  bool any = false;
  for (const Target& t : targets)
    for (const verify::Mismatch& m : t.examples) {
      if (!any) md += "\n## Mismatch examples\n\n| unit | format | input | got | expected |\n|---|---|---|---|---|\n";
      any = true;
      md += fmt::format("| {} | {} | 0x{:08x} | 0x{:x} | 0x{:x} |\n", t.encoder, core::format_name(t.format), m.input,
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
  j["chunk_bits"] = kExhaustiveChunkBits;
  j["date"] = utc_timestamp();
  j["wall_seconds"] = seconds;
  j["run_conversions"] = run_conversions;
  j["conversions_per_second"] = run_seconds > 0 ? static_cast<double>(run_conversions) / run_seconds : 0.0;
  j["results"] = nlohmann::ordered_json::array();
  for (const Target& t : targets) {
    nlohmann::ordered_json r;
    r["unit"] = t.encoder;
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

// The run's targets, one per unit and format, each reading one output of the groups built in
// run(): the fixed-format tops' slots, or the configurable unit re-selected (`selects` gets
// the configurable unit's selects in output order).
std::vector<Target> make_targets(const Options& o, std::vector<rtl::MultiModel::Select>& selects) {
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
      t.encoder = unit;
      t.label = v.label;
      t.format = v.format;
      t.key = t.encoder + "|" + core::format_name(t.format);
      // Targets of the same format (fixed and multi) share vapr::core's expected codes.
      t.expected = verify::core_encoder(v.format);
      t.expected_key = core::format_name(v.format);
      if (t.encoder == "fixed") {
        const bool no_mantissa = v.format.man_bits == 0;
        const int slot = no_mantissa ? probe_m0.slot_of(v.format) : probe_fixed.slot_of(v.format);
        if (slot < 0)
          throw ConfigError(fmt::format("format '{}': {} has no unit for it", v.label,
                                        no_mantissa ? "vapr_verif_m0_top" : "vapr_verif_fixed_top"));
        t.group = no_mantissa ? kNoMantissaGroup : kFixedGroup;
        t.output = static_cast<size_t>(slot);
        // The M = 0 units have their own sources, so each set's progress follows its own.
        t.sources = no_mantissa ? generated::kRtlVerifyM0UnitsHash : generated::kRtlVerifyUnitsHash;
      } else {
        const auto select = probe_multi.select_for(v.format);
        if (!select)
          throw ConfigError(fmt::format("format '{}': vapr_cast_multi's table cannot express it{}", v.label,
                                        v.format.man_bits == 0 ? " (it has no M = 0 format: use --unit fixed)" : ""));
        t.group = kMultiGroup;
        t.output = selects.size();
        t.sources = generated::kRtlVerifyUnitsHash;
        selects.push_back(*select);
      }
      targets.push_back(std::move(t));
    }
  }
  return targets;
}

void run(const Options& o) {
  if (o.threads < 1) throw ConfigError("--threads must be at least 1");
  if (o.unit != "fixed" && o.unit != "multi" && o.unit != "both")
    throw ConfigError(fmt::format("--unit '{}': expected fixed, multi or both", o.unit));
  const verify::Shard shard = verify::Shard::parse(o.shard);
  std::vector<rtl::MultiModel::Select> selects;  // output i of the configurable unit's group
  std::vector<Target> targets = make_targets(o, selects);
  const std::vector<verify::GroupFactory> groups = {rtl::fixed_rtl_group(), rtl::no_mantissa_rtl_group(),
                                                    rtl::multi_rtl_group(selects)};

  verify::RunSummary summary;
  if (!o.exhaustive) {
    summary = verify::run_sampled(groups, targets, verify::boundary_inputs(), o.threads);
  } else {
    verify::ExhaustiveSettings settings;
    settings.threads = o.threads;
    settings.shard = shard;
    settings.state = o.state;
    settings.state_schema = "vapr.rtl-verify-state/1";
    settings.time_limit = o.time_limit;
    settings.stop = &g_stop;
    bool announced = false;
    settings.progress = [&](const verify::Progress& p) {
      if (!announced)
        fmt::print(stderr, "rtl-verify: {} targets, {} (chunk, target) pairs of 2^{} inputs to do in shard {}\n",
                   targets.size(), p.pairs_todo, kExhaustiveChunkBits, o.shard);
      announced = true;
      fmt::print(stderr, "\rrtl-verify: {:6.2f}% of shard work ({}), {:.3g} conversions/s   ",
                 p.pairs_todo ? 100.0 * static_cast<double>(p.pairs_done) / static_cast<double>(p.pairs_todo) : 100.0,
                 core::progress_text(p.pairs_done, p.pairs_todo, p.elapsed, "chunks"),
                 p.elapsed > 0 ? static_cast<double>(p.conversions) / p.elapsed : 0.0);
    };
    std::signal(SIGINT, request_stop);
    std::signal(SIGTERM, request_stop);
    summary = verify::run_exhaustive(groups, targets, settings);
    fmt::print(stderr, "\n");
  }

  const double seconds = summary.wall_seconds;
  const uint64_t run_conversions = summary.conversions;
  uint64_t mismatches = 0;
  for (const Target& t : targets) {
    mismatches += t.mismatches;
    fmt::print("  {:<5} {:<34} {:>11} inputs {:>6} mismatches {:>9.1f} s\n", t.encoder, t.label, t.inputs, t.mismatches,
               t.seconds);
  }
  const uint32_t shard_chunks = shard.chunks();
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
VAPR_REGISTER_COMMAND(40, add_rtl_verify_command);

}  // namespace vapr::cli
