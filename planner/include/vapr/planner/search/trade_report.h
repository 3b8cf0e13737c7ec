// `vapr trade`: the search's answers as a trade an architect can read. Per environment, the
// answer and every configuration of its Pareto front with bits, traffic reduction, success on
// the search problems (and on the confirmation problems where the multi-fidelity rule ran),
// the planner's extra work where the search measured it, and the traffic model's predicted
// whole-run speedup on every device profile; with a plot of predicted speedup against success.
//
// Inputs are a search's own outputs (ENV.json, schema vapr.search/1, in one folder) and the FP32
// traces the predictions calibrate on (<env>_<seeds>_fp32.trace.json[.gz]). The prediction is
// bytes only: FP32's kernel sequence at the configuration's formats, LSU placement, with the
// converter cost of the timing table; a configuration's extra planner work shows in the work
// column, measured by the search, not in the predicted speedup. Success on perturbed problems
// is not part of a search's outputs: the report names where it is measured, or says it is not.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "vapr/gpu_model/device_profile.h"
#include "vapr/gpu_model/traffic_model.h"

namespace vapr::planner::search {

struct TradeRow {
  std::string env, seeds;
  std::string role;    ///< "answer" or "front"
  std::string config;  ///< genome key: the five tensors' formats
  int bits = 0;
  double traffic_reduction = 0;
  int successes = 0, problems = 0, baseline_successes = 0;
  std::optional<int> confirmed_successes, confirmed_problems, confirmed_baseline;
  std::optional<double> work_ratio;         ///< planner work over FP32's, when measured
  std::map<std::string, double> predicted;  ///< device profile -> predicted whole-run speedup
};

struct TradeReport {
  std::filesystem::path search_dir, trace_dir, converter_timing;
  std::vector<std::string> devices;
  std::vector<TradeRow> rows;
  std::vector<std::string> notes;  ///< environments left out, and why
  std::string model;               ///< the model settings, as the report states them
};

/// Reads every ENV.json of `search_dir` and predicts each row on `devices` from
/// `trace_dir`/<env>_<seeds>_fp32.trace.json[.gz]. Throws vapr::ConfigError naming the file for
/// a folder without search results or a result that cannot be read; an environment without a
/// trace is left out with a note.
/// `options`: the model's settings (memory terms, fitted fixed times); the converter cost comes
/// per configuration from the timing table and the placement is LSU.
TradeReport build_trade_report(const std::filesystem::path& search_dir, const std::filesystem::path& trace_dir,
                               const std::vector<gpu_model::DeviceProfile>& devices,
                               const std::filesystem::path& converter_timing,
                               const gpu_model::ModelOptions& options = {});

/// trade.md, trade.csv, trade.json (schema vapr.trade/1) and trade_pareto.{dat,gp} (.png where
/// gnuplot runs) in `out_dir`, each written atomically.
void write_trade_report(const TradeReport& report, const std::filesystem::path& out_dir, const std::string& command);

}  // namespace vapr::planner::search
