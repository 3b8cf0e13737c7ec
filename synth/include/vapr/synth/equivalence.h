// Is a retimed netlist still the RTL? A bounded sequential equivalence check with Yosys's SAT
// solver (synth/scripts/equivalence.ys.in): the RTL and the run's retimed netlist side by side
// in a miter, unrolled from reset for a number of cycles, every output compared once each
// register has been loaded. Retiming moves registers across logic, so a combinational
// equivalence check cannot compare them; a simulation compares only the vectors it is given.
#pragma once

#include <filesystem>
#include <string>

#include "vapr/synth/flow.h"

namespace vapr::synth {

struct EquivalenceResult {
  bool equivalent = false;
  int cycles = 0;         ///< unrolled clock cycles
  int compared_from = 0;  ///< first compared cycle
  bool from_cache = false;
  std::filesystem::path log;  ///< Yosys's log (the counterexample when not equivalent)
};

/// Checks `result`'s retimed netlist (a run of a job with `retime` set and a reset port
/// rst_ni) against `job`'s RTL over `extra_cycles` cycles after the pipeline has filled
/// (NumPipeRegs + 2 cycles from reset). The answer is cached in the run folder.
/// `gold_parameters` replaces the RTL's parameters when not empty (the tests use it to check
/// that a different design is told apart). Throws vapr::Error when Yosys fails for another
/// reason than a counterexample, and vapr::ConfigError for a job that was not retimed.
EquivalenceResult check_retimed_equivalence(
    const SynthJob& job, const SynthResult& result, const FlowSettings& settings, int extra_cycles = 10,
    const std::vector<std::pair<std::string, std::string>>& gold_parameters = {});

}  // namespace vapr::synth
