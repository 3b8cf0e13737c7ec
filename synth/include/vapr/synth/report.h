// Writes a SweepResult as reports/area_latency.{md,csv,json} plus gnuplot plots, the way a
// hardware architect reads it: per-library tables, pipeline depth per target clock, the
// configurable unit beside the fixed ones, ABC vs OpenSTA agreement and the cost per SM/chip.
#pragma once

#include <filesystem>
#include <string>

#include "vapr/synth/sweep.h"

namespace vapr::synth {

struct ReportOptions {
  std::filesystem::path report_dir;  ///< area_latency.{md,csv,json} go here
  std::filesystem::path plot_dir;    ///< *.svg, their data and gnuplot scripts
  int converters_per_sm = 32;        ///< one FP32<->FPn pair per load/store lane
  std::string gnuplot = "gnuplot";
};

/// Writes every output atomically; throws vapr::Error. Returns the markdown text.
std::string write_reports(const SweepResult& sweep, const ReportOptions& options);

}  // namespace vapr::synth
