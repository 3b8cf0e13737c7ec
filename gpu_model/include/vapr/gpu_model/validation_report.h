// The report of `vapr validate-model` (validation.h's comparisons, written up): the native
// storage paths of every FP32 trace with an _fp16 / _fp8 sibling, the traffic proxy, and the
// DRAM bytes against Nsight Compute, each beside the trivial predictors (no change; the byte
// ratio) so that the model's score means something. Markdown, JSON and a per-shape CSV.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vapr/gpu_model/converter_timing.h"
#include "vapr/gpu_model/traffic_model.h"

namespace vapr::gpu_model {

/// Every <...>_fp32.trace.json[.gz] in the folders and their subfolders, sorted; throws
/// ConfigError for a folder that does not exist.
std::vector<std::filesystem::path> fp32_traces(const std::vector<std::filesystem::path>& dirs);

/// An optional measurement folder: missing when `required` is false gives a "Skipped" line.
struct OptionalSection {
  std::filesystem::path dir;  ///< empty: the section is left out without a line
  bool required = false;      ///< the user named it (the caller has checked that it exists)
};

struct ValidationInputs {
  std::vector<std::filesystem::path> trace_dirs;
  const ConverterTiming* timing = nullptr;
  std::string timing_label;              ///< the converter table as the report names it
  ModelOptions base_options;             ///< memory terms and fixed times per call
  std::string launch_fit_label;          ///< the fit's file as the report names it ("" = none)
  OptionalSection proxy;                 ///< folder of proxy_measured.json
  OptionalSection ncu;                   ///< folder of ncu_<fp32|fp16>_*.csv
  std::filesystem::path ncu_fp32_trace;  ///< the FP32 trace the ncu launches are compared with
  std::string shapes_csv_name;           ///< the per-shape CSV's file name, as the text cites it
  std::string command, git_revision, date;
};

struct ValidationReport {
  std::string markdown;
  nlohmann::ordered_json json;
  std::string shapes_csv;
};

/// Runs every comparison and writes it up; prints one progress line per run to stderr.
/// Throws ConfigError when no FP32 trace has a narrow sibling.
ValidationReport build_validation_report(const ValidationInputs& in);

}  // namespace vapr::gpu_model
