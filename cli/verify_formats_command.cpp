// `vapr verify-formats`: check the format library against the independent oracle and the
// external references (CUDA host conversions, GCC _Float16), sampled or over all 2^32 inputs.
#include <fmt/format.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "cli/commands.h"
#include "cli/options.h"
#include "vapr/core/atomic_file.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/core/provenance.h"
#include "vapr/core/progress.h"
#include "vapr/verify/checks.h"

namespace vapr::cli {
namespace {

struct VerifyOptions {
  bool exhaustive = false;
  std::vector<std::string> formats;
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::string report;
  bool json = false;
  std::string revision;  ///< taken when the run starts, so it names the code that ran
};

std::string markdown_report(const VerifyOptions& o, const std::vector<verify::CheckResult>& results,
                            const std::vector<std::string>& labels, double seconds) {
  std::string md = fmt::format(
      "# Format library verification ({})\n\n"
      "- command: `{}`\n- git revision: {}\n- CPU: {}\n- threads: {}\n- date: {}\n"
      "- total wall time: {:.1f} s\n\n"
      "Encode is checked on {} per format; decode on every code. `oracle` is vapr::verify's "
      "table-search encoder, which shares no code with vapr::core; `cuda:` rows are CUDA 13's "
      "host conversion functions compiled with g++; `gcc:_Float16` is GCC's conversion. NaN "
      "results count as equal when both are NaN codes.\n\n"
      "| format | check | reference | inputs | mismatches | seconds |\n|---|---|---|---:|---:|---:|\n",
      o.exhaustive ? "exhaustive" : "sampled", command_line(), o.revision, cpu_description(), o.threads,
      utc_timestamp(), seconds, o.exhaustive ? "all 2^32 FP32 inputs" : "the 2^22-input boundary set");
  for (size_t i = 0; i < results.size(); ++i) {
    const verify::CheckResult& r = results[i];
    md += fmt::format("| {} | {} | {} | {} | {} | {:.2f} |\n", labels[i], r.check, r.reference, r.inputs, r.mismatches,
                      r.seconds);
  }
  return md;
}

nlohmann::ordered_json json_report(const VerifyOptions& o, const std::vector<verify::CheckResult>& results,
                                   const std::vector<std::string>& labels, double seconds) {
  nlohmann::ordered_json j;
  j["schema"] = "vapr.verify-formats/1";
  j["mode"] = o.exhaustive ? "exhaustive" : "sampled";
  j["command"] = command_line();
  j["git_revision"] = o.revision;
  j["cpu"] = cpu_description();
  j["threads"] = o.threads;
  j["date"] = utc_timestamp();
  j["seconds"] = seconds;
  j["results"] = nlohmann::ordered_json::array();
  for (size_t i = 0; i < results.size(); ++i) {
    const verify::CheckResult& r = results[i];
    nlohmann::ordered_json row;
    row["format"] = labels[i];
    row["canonical"] = r.format;
    row["check"] = r.check;
    row["reference"] = r.reference;
    row["inputs"] = r.inputs;
    row["mismatches"] = r.mismatches;
    row["seconds"] = r.seconds;
    row["examples"] = nlohmann::ordered_json::array();
    for (const verify::Mismatch& m : r.examples)
      row["examples"].push_back({{"input", fmt::format("0x{:08x}", m.input)},
                                 {"got", fmt::format("0x{:x}", m.got)},
                                 {"expected", fmt::format("0x{:x}", m.expected)}});
    j["results"].push_back(row);
  }
  return j;
}

void run(VerifyOptions o) {
  if (o.threads < 1) throw ConfigError("--threads must be at least 1");
  o.revision = git_revision();
  std::vector<verify::VerifiedFormat> targets;
  if (o.formats.empty()) {
    targets = verify::formats_to_verify();
  } else {
    for (const std::string& name : o.formats) targets.push_back({name, core::parse_format(name)});
  }
  for (const verify::VerifiedFormat& t : targets)
    if (t.format.rounding == core::Rounding::kStochastic)
      throw ConfigError(
          fmt::format("format '{}': stochastic rounding is verified by the test suite "
                      "(exact bits and statistics), not by this command",
                      t.label));
  const auto start = std::chrono::steady_clock::now();
  const std::vector<uint32_t> sample = o.exhaustive ? std::vector<uint32_t>{} : verify::boundary_inputs();
  std::vector<verify::CheckResult> results;
  std::vector<std::string> labels;
  auto record = [&](const std::string& label, verify::CheckResult r) {
    if (!o.json)
      fmt::print("  {:<28} {:<6} {:<52} {:>11} inputs {:>6} mismatches {:>8.2f} s\n", label, r.check, r.reference,
                 r.inputs, r.mismatches, r.seconds);
    std::fflush(stdout);
    labels.push_back(label);
    results.push_back(std::move(r));
  };
  for (const verify::VerifiedFormat& t : targets) {
    const std::vector<verify::Reference> refs = verify::external_references(t.format);
    if (t.format.width() <= 16) record(t.label, verify::check_decode(t.format, nullptr));
    for (const verify::Reference& ref : refs)
      if (ref.decode) record(t.label, verify::check_decode(t.format, &ref));
    std::vector<const verify::Reference*> encode_refs = {nullptr};
    for (const verify::Reference& ref : refs) encode_refs.push_back(&ref);
    for (const verify::Reference* ref : encode_refs) {
      if (o.exhaustive) {
        const auto t0 = std::chrono::steady_clock::now();
        auto progress = [&](uint64_t done) {
          const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          fmt::print(stderr, "\r  {} encode vs {}: {:5.1f}%, {}   ", t.label, ref ? ref->name : "oracle",
                     100.0 * static_cast<double>(done) / 4294967296.0,
                     core::progress_text(done, uint64_t{1} << 32, el, "inputs"));
        };
        verify::CheckResult r =
            verify::check_encode_exhaustive(t.format, ref, verify::core_encoder(t.format), o.threads, progress);
        fmt::print(stderr, "\r\033[K");
        record(t.label, std::move(r));
      } else {
        record(t.label, verify::check_encode(t.format, ref, sample, verify::core_encoder(t.format)));
      }
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  uint64_t mismatches = 0;
  for (const verify::CheckResult& r : results) mismatches += r.mismatches;
  const nlohmann::ordered_json j = json_report(o, results, labels, seconds);
  if (o.json) fmt::print("{}\n", j.dump(2));
  if (!o.report.empty()) {
    write_files_atomically(
        {{o.report + ".json", j.dump(2) + "\n"}, {o.report + ".md", markdown_report(o, results, labels, seconds)}});
    if (!o.json) fmt::print("wrote {}.md and {}.json\n", o.report, o.report);
  }
  if (!o.json)
    fmt::print("{} checks, {} formats, {} mismatches, {:.1f} s ({})\n", results.size(), targets.size(), mismatches,
               seconds,
               verify::have_cuda_host_references() ? "CUDA host references included"
                                                   : "CUDA headers not found at build time: oracle and GCC only");
  if (mismatches != 0) throw Error(fmt::format("{} mismatches against the references", mismatches));
}

}  // namespace

void add_verify_formats_command(CLI::App& app) {
  auto o = std::make_shared<VerifyOptions>();
  auto* cmd =
      app.add_subcommand("verify-formats",
                         "Check encode/decode of every preset and catalog format against the independent oracle and "
                         "CUDA/GCC references; exits non-zero on any mismatch");
  cmd->add_flag("--exhaustive", o->exhaustive, "Encode all 2^32 FP32 inputs (minutes per format)");
  cmd->add_option("-f,--format", o->formats, "Only these formats (repeatable); default: all");
  add_threads_option(cmd, &o->threads, "Worker threads for --exhaustive");
  cmd->add_option("--report", o->report, "Write PREFIX.md and PREFIX.json (atomically)");
  cmd->add_flag("--json", o->json, "Print the JSON report on stdout instead of the table");
  cmd->callback([o] { run(*o); });
}
VAPR_REGISTER_COMMAND(30, add_verify_formats_command);

}  // namespace vapr::cli
