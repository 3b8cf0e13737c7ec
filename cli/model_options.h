// The traffic model's options that `simulate` and `validate-model` share: which terms bound the
// memory part, and the fixed time per call fitted by `vapr fit-launch`.
#pragma once

#include <CLI/CLI.hpp>

#include <filesystem>
#include <string>

#include "vapr/gpu_model/launch_fit.h"
#include "vapr/gpu_model/traffic_model.h"

namespace vapr::cli {

struct ModelTermArgs {
  std::string memory_terms = gpu_model::memory_terms_name({});
  std::string launch_fit;  ///< "" : the committed fit when there is one; "none": the constant
};

inline void add_model_term_options(CLI::App* cmd, ModelTermArgs* a) {
  cmd->add_option("--launch-fit", a->launch_fit,
                  "fixed time per kernel call fitted by `vapr fit-launch` (default: reports/validation/launch/fit.json "
                  "when committed; 'none': --launch-us for every kernel)");
  cmd->add_option("--memory-terms", a->memory_terms,
                  "what bounds a kernel's memory part: dram, dram+l2, dram+lsu or dram+l2+lsu (traffic_model.h)")
      ->capture_default_str();
}

/// Sets the options' memory terms and fitted fixed times; returns the fit file used ("" : none).
inline std::string apply_model_term_options(const ModelTermArgs& a, const std::filesystem::path& root,
                                            gpu_model::ModelOptions* o) {
  o->memory_terms = gpu_model::parse_memory_terms(a.memory_terms, "--memory-terms");
  const std::filesystem::path committed = gpu_model::committed_launch_fit(root);
  if (a.launch_fit == "none" || (a.launch_fit.empty() && !std::filesystem::exists(committed))) return "";
  const std::filesystem::path file = a.launch_fit.empty() ? committed : std::filesystem::path(a.launch_fit);
  o->fixed_us_by_kernel = gpu_model::read_launch_fit(file);
  return file.string();
}

}  // namespace vapr::cli
