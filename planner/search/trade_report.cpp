// `vapr trade`; see trade_report.h.
#include "vapr/planner/search/trade_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "vapr/planner/search/search_space.h"
#include "vapr/core/atomic_file.h"
#include "vapr/core/error.h"
#include "vapr/core/plot.h"
#include "vapr/core/provenance.h"
#include "vapr/core/document.h"
#include "vapr/core/trace.h"
#include "vapr/gpu_model/converter_timing.h"
#include "vapr/gpu_model/simulation.h"
#include "vapr/gpu_model/simulation_report.h"
#include "vapr/gpu_model/traffic_model.h"

namespace vapr::planner::search {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// A row from one evaluation object of ENV.json (evaluation_json in format_search.cpp).
TradeRow row_of(const json& e, const std::string& env, const std::string& seeds, const std::string& role,
                int baseline_successes, const std::string& file) {
  TradeRow r;
  r.env = env;
  r.seeds = seeds;
  r.role = role;
  try {
    r.config = e.at("config").get<std::string>();
    r.bits = e.at("bits").get<int>();
    r.traffic_reduction = e.at("traffic_reduction").get<double>();
    r.successes = e.at("successes").get<int>();
    r.problems = e.at("problems").get<int>();
    if (e.contains("work_ratio") && e.at("work_ratio").is_number()) r.work_ratio = e.at("work_ratio").get<double>();
  } catch (const json::exception& x) {
    throw ConfigError(fmt::format("{}: {} entry: {}", file, role, x.what()));
  }
  r.baseline_successes = baseline_successes;
  return r;
}

fs::path trace_for(const fs::path& dir, const std::string& env, const std::string& seeds) {
  for (const char* suffix : {".trace.json", ".trace.json.gz"}) {
    const fs::path f = dir / (env + "_" + seeds + "_fp32" + suffix);
    if (fs::exists(f)) return f;
  }
  return {};
}

std::string times(double x) { return x > 0 ? fmt::format("{:.3f}x", x) : "-"; }

}  // namespace

TradeReport build_trade_report(const fs::path& search_dir, const fs::path& trace_dir,
                               const std::vector<gpu_model::DeviceProfile>& devices, const fs::path& converter_timing,
                               const gpu_model::ModelOptions& base) {
  TradeReport report;
  report.search_dir = search_dir;
  report.trace_dir = trace_dir;
  report.converter_timing = converter_timing;
  report.model = fmt::format(
      "memory part bounded by {}; fixed time per call {}", gpu_model::memory_terms_name(base.memory_terms),
      base.fixed_us_by_kernel.empty()
          ? fmt::format("{} us for every kernel", base.launch_us)
          : fmt::format("fitted for {} kernels (others {} us)", base.fixed_us_by_kernel.size(), base.launch_us));
  for (const gpu_model::DeviceProfile& d : devices) report.devices.push_back(d.name);
  if (!fs::is_directory(search_dir))
    throw ConfigError(fmt::format("{}: not a folder of search results", search_dir.string()));
  const gpu_model::ConverterTiming timing = gpu_model::load_converter_timing(converter_timing);
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(search_dir))
    if (entry.is_regular_file() && entry.path().extension() == ".json") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  for (const fs::path& file : files) {
    json j;
    try {
      j = json::parse(vapr::read_text_file(file));
    } catch (const json::exception& x) {
      throw ConfigError(fmt::format("{}: not JSON: {}", file.string(), x.what()));
    }
    if (!j.is_object() || j.value("schema", "") != "vapr.search/1") continue;  // search.json-like files of other kinds
    const std::string env = j.value("env", "");
    const std::string seeds = j.contains("settings") ? j["settings"].value("seeds", "default") : "default";
    if (env.empty() || !j.contains("best") || !j.contains("baseline"))
      throw ConfigError(fmt::format("{}: a vapr.search/1 result without env, baseline or best", file.string()));
    const int baseline = j["baseline"].value("successes", 0);
    std::vector<TradeRow> rows{row_of(j["best"], env, seeds, "answer", baseline, file.string())};
    for (const json& p : j.value("pareto", json::array()))
      if (p.value("config", "") != rows[0].config)
        rows.push_back(row_of(p, env, seeds, "front", baseline, file.string()));
    // The multi-fidelity rule's figures, where it ran (format_search.cpp's "confirmation").
    if (j.contains("confirmation")) {
      const json& c = j["confirmation"];
      for (TradeRow& r : rows)
        for (const json& f : c.value("front", json::array()))
          if (f.value("config", "") == r.config) {
            r.confirmed_successes = f.value("successes", 0);
            r.confirmed_problems = f.value("problems", 0);
            r.confirmed_baseline = c["baseline"].value("successes", 0);
          }
    }
    const fs::path trace_file = trace_for(trace_dir, env, seeds);
    if (trace_file.empty()) {
      report.notes.push_back(fmt::format("{}: no FP32 trace {}_{}_fp32.trace.json[.gz] in {}; not predicted", env, env,
                                         seeds, trace_dir.string()));
    } else {
      const gpu_model::SimulationTrace trace = gpu_model::load_simulation_trace(trace_file);
      for (TradeRow& r : rows) {
        const core::PrecisionConfig config = genome_config(parse_genome_key(r.config, file.string()), r.config);
        gpu_model::ModelOptions options = base;
        options.placement = gpu_model::Placement::kLoadStoreUnit;
        options.converter = timing.cost_for(config);
        for (const gpu_model::DeviceProfile& d : devices)
          r.predicted[d.name] =
              gpu_model::TrafficModel(trace.measured_on, d, options).predict(trace.trace, config).speedup();
      }
    }
    report.rows.insert(report.rows.end(), rows.begin(), rows.end());
  }
  if (report.rows.empty())
    throw ConfigError(fmt::format("{}: no vapr.search/1 results (ENV.json) in this folder", search_dir.string()));
  return report;
}

void write_trade_report(const TradeReport& r, const fs::path& out, const std::string& command) {
  fs::create_directories(out);
  const std::string revision = git_revision(), time = utc_timestamp();
  auto success = [](const TradeRow& row) { return fmt::format("{}/{}", row.successes, row.problems); };
  auto confirmed = [](const TradeRow& row) {
    return row.confirmed_successes ? fmt::format("{}/{} (FP32 {})", *row.confirmed_successes, *row.confirmed_problems,
                                                 *row.confirmed_baseline)
                                   : std::string("-");
  };
  std::string md = fmt::format(
      "# The trade: bits, traffic, success, work and predicted speedup of the search's answers\n\n"
      "Generated by `{}` ({}, revision {}) from the search results in `{}` and the FP32 traces in `{}`.\n\n"
      "Per environment, the answer (fewest bits with no success drop) and the rest of its Pareto front. *success*: "
      "on the search's problems, FP32 beside it; *confirmed*: on the multi-fidelity rule's larger set where it "
      "ran; *work*: the planner's kernel calls at a GPU's FP32 time per call, over FP32's, where the search "
      "measured it. *predicted*: the traffic model's whole-run speedup, bytes only (FP32's kernel sequence at the "
      "configuration's formats, LSU placement, converter cost from `{}`; {}): a configuration's extra planner work is "
      "in the work column, not in this figure (`vapr simulate --emulated` prices a run's own sequence). Success "
      "on perturbed problems the search did not see is not part of a search's results and is not measured here.\n\n",
      command, time, revision, r.search_dir.string(), r.trace_dir.string(), r.converter_timing.string(), r.model);
  md += "| env | role | configuration | bits | traffic reduction | success (FP32) | confirmed | work (x FP32) |";
  for (const std::string& d : r.devices) md += fmt::format(" {} |", d);
  md += "\n|---|---|---|---|---|---|---|---|";
  for (size_t i = 0; i < r.devices.size(); ++i) md += "---|";
  md += "\n";
  std::string csv =
      "env,seeds,role,config,bits,traffic_reduction,successes,problems,baseline_successes,"
      "confirmed_successes,confirmed_problems,confirmed_baseline,work_ratio";
  for (const std::string& d : r.devices) csv += ",predicted_" + d;
  csv += "\n";
  json j;
  j["schema"] = "vapr.trade/1";
  j["provenance"] = {{"command", command}, {"revision", revision}, {"time", time}};
  j["search_dir"] = r.search_dir.string();
  j["trace_dir"] = r.trace_dir.string();
  j["devices"] = r.devices;
  j["model"] = r.model;
  j["rows"] = json::array();
  std::string dat = "# success_rate predicted_speedup_first_device bits env config\n";
  for (const TradeRow& row : r.rows) {
    md += fmt::format("| {} | {} | {} | {} | {:.1f}% | {} ({}) | {} | {} |", row.env, row.role, row.config, row.bits,
                      100 * row.traffic_reduction, success(row), row.baseline_successes, confirmed(row),
                      row.work_ratio ? fmt::format("{:.3f}", *row.work_ratio) : "-");
    for (const std::string& d : r.devices) {
      const auto it = row.predicted.find(d);
      md += fmt::format(" {} |", it == row.predicted.end() ? "-" : times(it->second));
    }
    md += "\n";
    // The configuration key holds commas: quoted.
    csv += fmt::format("{},{},{},\"{}\",{},{:.6g},{},{},{},{},{},{},{}", row.env, row.seeds, row.role, row.config,
                       row.bits, row.traffic_reduction, row.successes, row.problems, row.baseline_successes,
                       row.confirmed_successes ? std::to_string(*row.confirmed_successes) : "",
                       row.confirmed_problems ? std::to_string(*row.confirmed_problems) : "",
                       row.confirmed_baseline ? std::to_string(*row.confirmed_baseline) : "",
                       row.work_ratio ? fmt::format("{:.6g}", *row.work_ratio) : "");
    json rj = {{"env", row.env},
               {"seeds", row.seeds},
               {"role", row.role},
               {"config", row.config},
               {"bits", row.bits},
               {"traffic_reduction", row.traffic_reduction},
               {"successes", row.successes},
               {"problems", row.problems},
               {"baseline_successes", row.baseline_successes},
               {"predicted_speedup", row.predicted}};
    if (row.confirmed_successes)
      rj["confirmed"] = {{"successes", *row.confirmed_successes},
                         {"problems", *row.confirmed_problems},
                         {"baseline_successes", *row.confirmed_baseline}};
    if (row.work_ratio) rj["work_ratio"] = *row.work_ratio;
    j["rows"].push_back(rj);
    for (const std::string& d : r.devices) {
      const auto it = row.predicted.find(d);
      csv += it == row.predicted.end() ? "," : fmt::format(",{:.6g}", it->second);
    }
    csv += "\n";
    if (!r.devices.empty() && row.predicted.count(r.devices.front()) && row.problems > 0)
      dat += fmt::format("{:.6g} {:.6g} {} {} {}\n", static_cast<double>(row.successes) / row.problems,
                         row.predicted.at(r.devices.front()), row.bits, row.env, row.config);
  }
  if (!r.notes.empty()) {
    md += "\n## Notes\n\n";
    for (const std::string& n : r.notes) md += "- " + n + "\n";
  }
  j["notes"] = r.notes;
  md +=
      "\nData: `trade.csv`, `trade.json`; plot: `trade_pareto.png` (predicted speedup on the first device against "
      "success on the search problems, one point per configuration).\n";
  const std::string first = r.devices.empty() ? "?" : r.devices.front();
  const std::string gp = fmt::format(
      "# gnuplot trade_pareto.gp -> trade_pareto.png (written by vapr trade)\n"
      "if (!exists(\"outfile\")) outfile = 'trade_pareto.png'\n"
      "set terminal pngcairo size 1000,650 noenhanced font ',10'\nset output outfile\n"
      "set title 'Predicted whole-run speedup ({}) against success on the search problems'\n"
      "set xlabel 'success rate on the search problems'\nset ylabel 'predicted speedup over FP32 ({}, bytes only)'\n"
      "set grid\nset key off\nset offsets 0.02, 0.06, 0, 0\n"
      "plot 'trade_pareto.dat' using 1:2 with points pt 7 ps 1.2, '' using 1:2:4 with labels offset 0,1 font ',8'\n",
      first, first);
  write_files_atomically({{out / "trade.md", md},
                          {out / "trade.csv", csv},
                          {out / "trade.json", j.dump(1) + "\n"},
                          {out / "trade_pareto.dat", dat},
                          {out / "trade_pareto.gp", gp}});
  const std::string gnuplot = find_gnuplot();
  if (!gnuplot.empty() && !run_gnuplot(out, gnuplot, "trade_pareto", "png"))
    fmt::print(stderr, "vapr trade: gnuplot failed; trade_pareto.gp, .dat and .gnuplot.log kept\n");
}

}  // namespace vapr::planner::search
