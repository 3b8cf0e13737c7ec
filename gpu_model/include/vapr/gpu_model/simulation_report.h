// Writes a SimulationResult as the files of `vapr simulate` (all atomically), in one folder:
//
//   simulate.md            the report: inputs, speedups, per-environment phases, per-kernel
//                          breakdown per device, tensor sizes against seeds and L2
//   simulate.json          everything above, machine-readable (schema vapr.simulate/1)
//   speedups.csv           device x configuration x seed setting: whole run and per phase
//   phases.csv             device x configuration x trace x phase
//   kernels.csv            device x configuration x trace x phase x kernel
//   tensor_sizes.csv       each tensor's largest buffer per trace and phase
//   tensor_sizes_sweep.csv the same scaled to a sweep of seed counts
//   speedups.{dat,gp,png}  bar plot of the speedups per device
//   kernels.{dat,gp,png}   FP32 vs configuration time per kernel, one panel per device
//   tensor_sizes.{dat,gp,png}  sizes against seeds, with each device's L2 marked
//   batch_gain.csv         (with batch traces) speedup per batch size x device x configuration x
//                          placement x item (run, phase, tensor kernel); simulate.md names the
//                          first batch size that gains kFirstGainSpeedup
//   batch_gain.{dat,gp,png}  whole-run speedup against IK seeds, per device and placement
//
// PNGs need gnuplot; without it the .gp/.dat files are still written and a note says so.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "vapr/gpu_model/simulation.h"

namespace vapr::gpu_model {

inline constexpr std::string_view kSimulateSchema = "vapr.simulate/1";

struct SimulationReportOptions {
  std::filesystem::path out_dir;
  std::string gnuplot;              ///< gnuplot executable; "" skips the PNGs
  std::string command;              ///< the command line, for the report's provenance
  std::filesystem::path path_base;  ///< files inside it are named relative to it (the repository root)
};

struct SimulationReportFiles {
  std::vector<std::filesystem::path> written;
  std::vector<std::string> notes;  ///< plots skipped or failed, and why
};

/// Writes every file; throws vapr::Error when a file cannot be written (never for gnuplot).
SimulationReportFiles write_simulation_report(const SimulationResult& result, const SimulationReportOptions& options);

/// The short table `vapr simulate` prints on stdout: speedups per device, configuration and
/// seed setting, whole run and per phase.
std::string simulation_summary(const SimulationResult& result);

}  // namespace vapr::gpu_model
