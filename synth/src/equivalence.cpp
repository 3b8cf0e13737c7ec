// Bounded sequential equivalence of a retimed netlist and its RTL, with Yosys's `sat`.
#include "vapr/synth/equivalence.h"

#include "tool_io.h"

#include <fmt/format.h>

#include <cstdlib>
#include <nlohmann/json.hpp>

#include "vapr/core/atomic_file.h"
#include "vapr/core/error.h"

namespace vapr::synth {
namespace fs = std::filesystem;
using nlohmann::json;
using namespace detail;

namespace {

int pipe_regs_of(const SynthJob& job) {
  for (const auto& [k, v] : job.parameters)
    if (k == "NumPipeRegs") return std::stoi(v);
  throw ConfigError(fmt::format("{}: no NumPipeRegs parameter, not a pipelined unit", job.label));
}

}  // namespace

EquivalenceResult check_retimed_equivalence(const SynthJob& job, const SynthResult& result,
                                            const FlowSettings& settings, int extra_cycles,
                                            const std::vector<std::pair<std::string, std::string>>& gold_parameters) {
  if (!job.retime_enable) throw ConfigError(fmt::format("{}: not a retimed run; nothing to check", job.label));
  if (extra_cycles < 1)
    throw ConfigError(fmt::format("equivalence check: {} cycles; expected at least 1", extra_cycles));
  const fs::path dir = result.run_dir;
  const fs::path netlist = dir / "retimed.v";
  if (!fs::is_regular_file(netlist))
    throw Error(fmt::format("{}: {} not found (a run of an older synth_retime.ys.in?)", job.label, netlist.string()));
  const fs::path tmpl = settings.script_dir / "equivalence.ys.in";

  EquivalenceResult r;
  r.compared_from = pipe_regs_of(job) + 2;  // reset, NumPipeRegs loads, then compare
  r.cycles = r.compared_from + extra_cycles;
  const bool mutant = !gold_parameters.empty();
  const std::string stem = mutant ? "equivalence_other_gold" : "equivalence";
  r.log = dir / (stem + ".log");
  const std::string key = fmt::format("{} {} {}", content_hash(tmpl), content_hash(netlist), r.cycles);
  const fs::path cache = dir / "equivalence.json";
  if (!mutant && fs::is_regular_file(cache)) {
    const json j = json::parse(read_text(cache));
    if (j.value("key", "") == key) {
      r.equivalent = j.at("equivalent").get<bool>();
      r.from_cache = true;
      return r;
    }
  }

  std::string read_sources, chparams, reset = "-set-at 1 in_rst_ni 0";
  for (const fs::path& src : job.sources) read_sources += "read_verilog -sv " + fs::absolute(src).string() + "\n";
  for (const auto& [k, v] : mutant ? gold_parameters : job.parameters) chparams += " -chparam " + k + " " + v;
  for (int c = 2; c <= r.cycles; ++c) reset += fmt::format(" -set-at {} in_rst_ni 1", c);
  write_file_atomically(dir / (stem + ".ys"), fill(read_text(tmpl),
                                                   {{"READ_SOURCES", read_sources},
                                                    {"TOP", job.top},
                                                    {"CHPARAMS", chparams},
                                                    {"COMB_LIB", job.library.comb_lib.string()},
                                                    {"NETLIST", netlist.string()},
                                                    {"CYCLES", std::to_string(r.cycles)},
                                                    {"SKIP", std::to_string(r.compared_from)},
                                                    {"RESET", reset}},
                                                   tmpl));
  const std::string cmd = fmt::format("cd {} && timeout {} {} -q -l '{}.log' -s '{}.ys' > '{}.stdout' 2>&1", quote(dir),
                                      settings.timeout_s, quote(settings.yosys), stem, stem, stem);
  std::system(cmd.c_str());  // a counterexample exits non-zero too; the log says which
  const std::string log = read_text(r.log);
  if (log.find("SAT proof finished - no model found: SUCCESS!") != std::string::npos) {
    r.equivalent = true;
  } else if (log.find("SAT proof finished - model found: FAIL!") != std::string::npos) {
    r.equivalent = false;
  } else {
    throw Error(fmt::format("{}: the equivalence check did not finish; see {}", job.label, r.log.string()));
  }
  if (!mutant)
    write_file_atomically(
        cache,
        json{{"key", key}, {"equivalent", r.equivalent}, {"cycles", r.cycles}, {"compared_from", r.compared_from}}.dump(
            2) +
            "\n");
  return r;
}

}  // namespace vapr::synth
