// `vapr simulate`'s files: markdown, CSV, JSON and gnuplot plots of a SimulationResult; see
// simulation_report.h for the list. Every figure comes from the result; nothing is recomputed
// here except sums and ratios.
#include "vapr/gpu_model/simulation_report.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "vapr/core/atomic_file.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/core/plot.h"
#include "vapr/core/pack.h"
#include "vapr/core/provenance.h"

namespace vapr::gpu_model {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

constexpr double kMiB = 1024.0 * 1024.0;
/// Kernels named in each panel of kernels.png; the rest share one row.
constexpr size_t kKernelPlotTop = 12;

std::string_view phase_name(core::Phase p) { return core::kPhaseNames[static_cast<int>(p)]; }

// A prediction's records summed per (phase, kernel), in order of first appearance.
struct KernelRow {
  core::Phase phase = core::Phase::kOther;
  std::string kernel;
  uint64_t invocations = 0;
  double measured_us = 0, fp32_us = 0, us = 0;
  double dram_fp32 = 0, dram = 0, tensor_fp32 = 0, tensor = 0, convert_us = 0;
  double speedup() const { return us > 0 ? fp32_us / us : 0.0; }
  void add(const KernelRow& o) {
    invocations += o.invocations;
    measured_us += o.measured_us, fp32_us += o.fp32_us, us += o.us;
    dram_fp32 += o.dram_fp32, dram += o.dram, tensor_fp32 += o.tensor_fp32, tensor += o.tensor;
    convert_us += o.convert_us;
  }
};

void add_kernels(const Prediction& p, std::vector<KernelRow>& rows) {
  for (const KernelPrediction& k : p.kernels) {
    KernelRow r{k.phase,           k.kernel,     k.invocations,       k.measured_us,  k.fp32_us,   k.predicted_us,
                k.dram_bytes_fp32, k.dram_bytes, k.tensor_bytes_fp32, k.tensor_bytes, k.convert_us};
    auto it = std::find_if(rows.begin(), rows.end(),
                           [&](const KernelRow& x) { return x.phase == k.phase && x.kernel == k.kernel; });
    if (it == rows.end())
      rows.push_back(r);
    else
      it->add(r);
  }
}

std::vector<KernelRow> kernels_of(const Prediction& p) {
  std::vector<KernelRow> rows;
  add_kernels(p, rows);
  return rows;
}

// Phases with time in any run, in enum order.
std::vector<core::Phase> active_phases(const SimulationResult& r) {
  std::set<int> seen;
  for (const SimulationRun& run : r.runs)
    for (const KernelPrediction& k : run.prediction.kernels) seen.insert(static_cast<int>(k.phase));
  std::vector<core::Phase> out;
  for (int p : seen) out.push_back(static_cast<core::Phase>(p));
  return out;
}

std::vector<std::string> groups_of(const SimulationResult& r) {
  std::vector<std::string> groups;
  for (const SpeedupRow& row : r.speedups)
    if (std::find(groups.begin(), groups.end(), row.group) == groups.end()) groups.push_back(row.group);
  return groups;
}

std::string times(double x) { return x > 0 && std::isfinite(x) ? fmt::format("{:.2f}x", x) : "-"; }
std::string dat_number(double x) { return x > 0 && std::isfinite(x) ? fmt::format("{:.6g}", x) : "NaN"; }
std::string csv_number(double x) { return std::isfinite(x) ? fmt::format("{:.6g}", x) : ""; }
std::string quoted(const std::string& s) { return "\"" + s + "\""; }
// gnuplot single-quoted strings: no escapes except '' for a quote; underscores are literal
// only with `noenhanced`, which every plot sets.
std::string gp_string(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

const std::string& config_name(const SimulationResult& r, size_t c) { return r.inputs.configs[c].config.name; }
std::string placement_name(Placement p) { return p == Placement::kLoadStoreUnit ? "lsu" : "sm"; }

double bytes_in(double elements, const core::FpFormat& f) {
  return static_cast<double>(core::packed_bytes(static_cast<size_t>(elements), f));
}
/// Tensor `t` under `config`, a block format's scales included.
double bytes_in(double elements, const core::PrecisionConfig& config, core::Tensor t) {
  return static_cast<double>(config.storage_bytes(t, static_cast<size_t>(elements)));
}

// ---- gnuplot ---------------------------------------------------------------------------------

// Runs `name`.gp in the output folder into `name`.png (core/plot.h: never half-written).
void run_gnuplot(const SimulationReportOptions& o, const std::string& name, SimulationReportFiles& files) {
  if (o.gnuplot.empty()) return;
  if (!vapr::run_gnuplot(o.out_dir, o.gnuplot, name, "png")) {
    files.notes.push_back(fmt::format("gnuplot failed on {}.gp; see {}.gnuplot.log in the report folder", name, name));
    return;
  }
  files.written.push_back(o.out_dir / (name + ".png"));
}

// Writes out_dir/name atomically and lists it among the written files.
void write_output(const SimulationReportOptions& o, SimulationReportFiles& files, const std::string& name,
                  const std::string& content) {
  write_file_atomically(o.out_dir / name, content);
  files.written.push_back(o.out_dir / name);
}

// Writes name.gp and draws name.png from it where gnuplot exists.
void write_plot(const SimulationReportOptions& o, SimulationReportFiles& files, const std::string& name,
                const std::string& gp) {
  write_output(o, files, name + ".gp", gp);
  run_gnuplot(o, name, files);
}

std::string gp_header(const std::string& name, int width, int height) {
  return fmt::format(
      "# gnuplot {0}.gp -> {0}.png (written by vapr simulate; `gnuplot -e \"outfile='x.png'\" {0}.gp` "
      "names another output)\n"
      "set terminal pngcairo size {1},{2} noenhanced font ',10'\n{3}",
      name, width, height, vapr::gnuplot_output(name + ".png"));
}

// ---- speedups --------------------------------------------------------------------------------

void write_speedups(const SimulationResult& r, const SimulationReportOptions& o, SimulationReportFiles& files) {
  const std::vector<core::Phase> phases = active_phases(r);
  std::string csv = "device,config,seeds,traces,fp32_us,predicted_us,speedup";
  for (std::string_view p : core::kPhaseNames) csv += fmt::format(",{0}_fp32_us,{0}_us,{0}_speedup", p);
  csv += "\n";
  for (const SpeedupRow& s : r.speedups) {
    csv += fmt::format("{},{},{},{},{},{},{}", r.inputs.devices[s.device].name, config_name(r, s.config), s.group,
                       s.traces, csv_number(s.fp32_us), csv_number(s.us), csv_number(s.speedup()));
    for (size_t p = 0; p < core::kPhaseNames.size(); ++p)
      csv += fmt::format(",{},{},{}", csv_number(s.phase_fp32_us[p]), csv_number(s.phase_us[p]),
                         s.phase_us[p] > 0 ? csv_number(s.phase_speedup(static_cast<core::Phase>(p))) : "");
    csv += "\n";
  }
  write_output(o, files, "speedups.csv", csv);

  // One data block per configuration; rows are device (x seed setting when there are several).
  const std::vector<std::string> groups = groups_of(r);
  std::string dat = "# label whole";
  for (core::Phase p : phases) dat += fmt::format(" {}", phase_name(p));
  dat += "\n";
  for (size_t c = 0; c < r.inputs.configs.size(); ++c) {
    dat += fmt::format("# configuration {}\n", config_name(r, c));
    for (const SpeedupRow& s : r.speedups) {
      if (s.config != c) continue;
      const std::string& device = r.inputs.devices[s.device].name;
      dat += fmt::format("\"{}{}{}\" {}", device, groups.size() > 1 ? " " : "", groups.size() > 1 ? s.group : "",
                         dat_number(s.speedup()));
      for (core::Phase p : phases) dat += fmt::format(" {}", dat_number(s.phase_speedup(p)));
      dat += "\n";
    }
    dat += "\n\n";
  }
  write_output(o, files, "speedups.dat", dat);

  // Bars of the gain in percent (speedup - 1) from a zero line, so that no bar's length is set
  // by where an axis happens to start; the axis spans the gains shown (and zero), padded.
  double lo = 0, hi = 0;
  for (const SpeedupRow& s : r.speedups) {
    std::vector<double> values{s.speedup()};
    for (core::Phase p : phases) values.push_back(s.phase_speedup(p));
    for (double v : values)
      if (v > 0 && std::isfinite(v)) lo = std::min(lo, 100 * (v - 1)), hi = std::max(hi, 100 * (v - 1));
  }
  const double pad = std::max(0.12 * (hi - lo), 0.01);
  const size_t n = r.inputs.configs.size();
  std::string gp = gp_header("speedups", 1100, static_cast<int>(420 * n));
  gp += fmt::format(
      "set multiplot layout {},1\nset style data histograms\nset style histogram clustered gap 1\n"
      "set style fill solid 0.8 border -1\nset ylabel 'predicted gain over FP32 (%, speedup - 1)'\n"
      "set yrange [{:.6g}:{:.6g}]\nset grid ytics\nset key outside right top\n"
      "set xtics rotate by -25 scale 0\nset bmargin 6\n"
      "set arrow 1 from graph 0, first 0 to graph 1, first 0 nohead lc rgb '#333333'\n",
      n, lo - pad, hi + pad);
  for (size_t c = 0; c < n; ++c) {
    gp += fmt::format("set title {}\n",
                      gp_string(fmt::format("vapr simulate: {} ({} placement), predicted gain per "
                                            "device (speedups.csv)",
                                            config_name(r, c), placement_name(r.inputs.options.placement))));
    gp += fmt::format("plot 'speedups.dat' index {0} using (100*($2-1)):xtic(1) title 'whole run'", c);
    for (size_t i = 0; i < phases.size(); ++i)
      gp += fmt::format(", '' index {} using (100*(${}-1)) title {}", c, i + 3,
                        gp_string(std::string(phase_name(phases[i]))));
    gp += "\n";
  }
  gp += "unset multiplot\n";
  write_plot(o, files, "speedups", gp);
}

// ---- batch sizes -----------------------------------------------------------------------------

std::string batch_label(const SimulationTrace& t) { return fmt::format("{}/{}", t.ik_seeds, t.to_seeds); }

// The first batch trace (in IK-seed order) where `item` gains kFirstGainSpeedup, or -1.
struct FirstGain {
  int trace = -1;
  double speedup_there = 0, speedup_at_largest = 0;
};
FirstGain first_gain(const SimulationResult& r, size_t device, size_t config, Placement placement,
                     const std::string& item) {
  FirstGain g;
  for (const BatchGainPoint& b : r.batch_gain) {
    if (b.device != device || b.config != config || b.placement != placement || b.item != item) continue;
    if (g.trace < 0 && b.speedup() >= kFirstGainSpeedup)
      g.trace = static_cast<int>(b.trace), g.speedup_there = b.speedup();
    g.speedup_at_largest = b.speedup();  // points come in batch order
  }
  return g;
}

std::vector<std::string> batch_items(const SimulationResult& r) {
  std::vector<std::string> items;
  for (const BatchGainPoint& b : r.batch_gain)
    if (std::find(items.begin(), items.end(), b.item) == items.end()) items.push_back(b.item);
  return items;
}

void write_batch_gain(const SimulationResult& r, const SimulationReportOptions& o, SimulationReportFiles& files) {
  const SimulationInputs& in = r.inputs;
  if (in.batch_traces.empty()) return;
  std::string csv = "device,config,placement,env,ik_seeds,to_seeds,item,fp32_us,predicted_us,speedup\n";
  for (const BatchGainPoint& b : r.batch_gain) {
    const SimulationTrace& t = in.batch_traces[b.trace];
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{}\n", in.devices[b.device].name, config_name(r, b.config),
                       placement_name(b.placement), t.env, t.ik_seeds, t.to_seeds, b.item, csv_number(b.fp32_us),
                       csv_number(b.us), csv_number(b.speedup()));
  }
  write_output(o, files, "batch_gain.csv", csv);

  // One block per configuration x device x placement: IK seeds, TO seeds, whole-run speedup.
  std::string dat = "# ik_seeds to_seeds run_speedup\n";
  std::string gp = gp_header("batch_gain", 1100, static_cast<int>(480 * in.configs.size()));
  gp += fmt::format(
      "set multiplot layout {},1\nset logscale x\nset xlabel 'IK seeds of the trace (batch_gain.csv "
      "lists its TO seeds)'\nset ylabel 'predicted whole-run speedup over FP32'\nset grid\n"
      "set yrange [*<0.99:1.06<*]\n"
      "set key outside right top\n",
      in.configs.size());
  gp += fmt::format("set arrow 1 from graph 0, first {0} to graph 1, first {0} nohead dt 2 lc rgb '#aa0000'\n",
                    kFirstGainSpeedup);
  int block = 0;
  for (size_t c = 0; c < in.configs.size(); ++c) {
    std::string plot;
    for (size_t d = 0; d < in.devices.size(); ++d)
      for (const Placement placement : {Placement::kLoadStoreUnit, Placement::kSmInstructions}) {
        dat += fmt::format("# {} {} {}\n", config_name(r, c), in.devices[d].name, placement_name(placement));
        for (const BatchGainPoint& b : r.batch_gain)
          if (b.config == c && b.device == d && b.placement == placement && b.item == "run")
            dat += fmt::format("{} {} {}\n", in.batch_traces[b.trace].ik_seeds, in.batch_traces[b.trace].to_seeds,
                               dat_number(b.speedup()));
        dat += "\n\n";
        plot +=
            fmt::format("{}'batch_gain.dat' index {} using 1:3 with linespoints lc {} dt {} title {}",
                        plot.empty() ? "plot " : ", ", block++, d + 1, placement == Placement::kLoadStoreUnit ? 1 : 2,
                        gp_string(fmt::format("{} {}", in.devices[d].name, placement_name(placement))));
      }
    gp += fmt::format(
        "set title {}\n{}\n",
        gp_string(fmt::format("vapr simulate: {} against batch size ({}; dashed "
                              "line: {:.0f}% gain)",
                              config_name(r, c), in.batch_traces.front().env, 100 * (kFirstGainSpeedup - 1))),
        plot);
  }
  gp += "unset multiplot\n";
  write_output(o, files, "batch_gain.dat", dat);
  write_plot(o, files, "batch_gain", gp);
}

// ---- kernels and phases ----------------------------------------------------------------------

void write_kernels(const SimulationResult& r, const SimulationReportOptions& o, SimulationReportFiles& files) {
  std::string kcsv =
      "device,config,trace,env,seeds,phase,kernel,invocations,measured_us,fp32_us,predicted_us,speedup,"
      "dram_bytes_fp32,dram_bytes,tensor_bytes_fp32,tensor_bytes,convert_us\n";
  std::string pcsv = "device,config,trace,env,seeds,phase,fp32_us,predicted_us,speedup\n";
  for (const SimulationRun& run : r.runs) {
    const SimulationTrace& t = r.inputs.traces[run.trace];
    const std::string prefix = fmt::format("{},{},{},{},{}", r.inputs.devices[run.device].name,
                                           config_name(r, run.config), t.label, t.env, t.seeds);
    for (const KernelRow& k : kernels_of(run.prediction))
      kcsv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{}\n", prefix, phase_name(k.phase), k.kernel,
                          k.invocations, csv_number(k.measured_us), csv_number(k.fp32_us), csv_number(k.us),
                          csv_number(k.speedup()), csv_number(k.dram_fp32), csv_number(k.dram),
                          csv_number(k.tensor_fp32), csv_number(k.tensor), csv_number(k.convert_us));
    for (core::Phase p : active_phases(r)) {
      const double f = run.prediction.phase_fp32_us(p), u = run.prediction.phase_us(p);
      if (f == 0 && u == 0) continue;
      pcsv += fmt::format("{},{},{},{},{}\n", prefix, phase_name(p), csv_number(f), csv_number(u),
                          csv_number(u > 0 ? f / u : 0.0));
    }
  }
  write_output(o, files, "kernels.csv", kcsv);
  write_output(o, files, "phases.csv", pcsv);

  // Plot: one panel per device x seed setting, kernels summed over that setting's traces: the
  // kKernelPlotTop kernels of most FP32 time, longest first, and the rest summed in one row, as
  // horizontal bars (FP32 and each configuration) on a log time axis, each row labelled with
  // the configurations' speedups, since at equal lengths the bars alone cannot show them.
  const std::vector<std::string> groups = groups_of(r);
  const size_t n_config = r.inputs.configs.size(), n_series = n_config + 1;
  std::string dat = "# row kernel fp32_ms";
  for (size_t c = 0; c < n_config; ++c) dat += " " + config_name(r, c) + "_ms";
  dat += "\n";
  std::string gp = gp_header("kernels", static_cast<int>(760 * groups.size()),
                             static_cast<int>(std::max<size_t>(1, r.inputs.devices.size()) * 460));
  const double bar = 0.8 / static_cast<double>(n_series);
  gp += fmt::format(
      "set multiplot layout {},{}\nset style fill solid 0.8 border -1\nset logscale x\n"
      "set xlabel 'time (ms), all invocations (log scale)'\nset grid xtics\nset key below horizontal\n"
      "set rmargin 12\nset ytics scale 0 font ',8'\nbar = {:.6g}\n",
      r.inputs.devices.size(), groups.size(), bar);
  size_t panel = 0;
  for (size_t d = 0; d < r.inputs.devices.size(); ++d)
    for (const std::string& g : groups) {
      std::vector<std::vector<KernelRow>> per_config(n_config);
      for (const SimulationRun& run : r.runs)
        if (run.device == d && r.group_of(r.inputs.traces[run.trace]) == g)
          add_kernels(run.prediction, per_config[run.config]);
      // Row order: the kernels by FP32 time, longest first; every configuration has the same rows.
      std::vector<size_t> order(per_config.empty() ? 0 : per_config[0].size());
      for (size_t i = 0; i < order.size(); ++i) order[i] = i;
      std::stable_sort(order.begin(), order.end(),
                       [&](size_t x, size_t y) { return per_config[0][x].fp32_us > per_config[0][y].fp32_us; });
      struct PlotRow {
        std::string label;
        double fp32_ms = 0;
        std::vector<double> ms;
      };
      std::vector<PlotRow> rows;
      for (size_t k = 0; k < order.size(); ++k) {
        const KernelRow& first = per_config[0][order[k]];
        if (k == kKernelPlotTop)
          rows.push_back({fmt::format("{} other kernels", order.size() - k), 0, std::vector<double>(n_config, 0.0)});
        if (k < kKernelPlotTop)
          rows.push_back(
              {fmt::format("{}:{}", phase_name(first.phase), first.kernel), 0, std::vector<double>(n_config, 0.0)});
        rows.back().fp32_ms += first.fp32_us / 1e3;
        for (size_t c = 0; c < n_config; ++c) rows.back().ms[c] += per_config[c][order[k]].us / 1e3;
      }
      double smallest = 0;  // the shortest positive bar of the panel
      auto keep_smallest = [&smallest](double v) {
        if (v > 0 && (smallest == 0 || v < smallest)) smallest = v;
      };
      dat += fmt::format("# {} seeds {}\n", r.inputs.devices[d].name, g);
      std::string ytics, labels;
      for (size_t i = 0; i < rows.size(); ++i) {
        dat += fmt::format("{} \"{}\" {}", i, rows[i].label, dat_number(rows[i].fp32_ms));
        std::vector<std::string> gains;
        for (size_t c = 0; c < n_config; ++c) {
          dat += fmt::format(" {}", dat_number(rows[i].ms[c]));
          gains.push_back(times(rows[i].ms[c] > 0 ? rows[i].fp32_ms / rows[i].ms[c] : 0.0));
        }
        dat += "\n";
        keep_smallest(rows[i].fp32_ms);
        for (double v : rows[i].ms) keep_smallest(v);
        ytics += fmt::format("{}{} {}", ytics.empty() ? "" : ", ", gp_string(rows[i].label), i);
        labels += fmt::format("set label {} {} at graph 1.01, first {} left font ',8'\n", i + 1,
                              gp_string(fmt::format("{}", fmt::join(gains, " / "))), i);
      }
      dat += "\n\n";
      // A decade below the shortest bar, so every bar has a visible length on the log axis.
      const double floor_ms = smallest > 0 ? std::pow(10.0, std::floor(std::log10(smallest)) - 1) : 1e-3;
      gp += fmt::format(
          "unset label\nset title {}\nset ytics ({})\nset yrange [{}:-0.6]\nset xrange [{:.6g}:*]\n{}",
          gp_string(fmt::format("{}, seeds {}: top {} kernels (right: speedup of {})", r.inputs.devices[d].name, g,
                                kKernelPlotTop, n_config == 1 ? config_name(r, 0) : std::string("each configuration"))),
          ytics.empty() ? "'' 0" : ytics, rows.size() > 0 ? rows.size() - 0.4 : 0.6, floor_ms, labels);
      gp += fmt::format(
          "base = {:.6g}\nplot 'kernels.dat' index {} using (base):($1-0.4+bar*0.5):(base):3:"
          "($1-0.4):($1-0.4+bar) with boxxyerror title 'FP32'",
          floor_ms, panel);
      for (size_t c = 0; c < n_config; ++c)
        gp += fmt::format(
            ", '' index {0} using (base):($1-0.4+bar*{1}.5):(base):{2}:($1-0.4+bar*{1}):($1-0.4+bar*{3}) "
            "with boxxyerror title {4}",
            panel, c + 1, c + 4, c + 2, gp_string(config_name(r, c)));
      gp += "\n";
      ++panel;
    }
  write_output(o, files, "kernels.dat", dat);
  gp += "unset multiplot\n";
  write_plot(o, files, "kernels", gp);
}

// ---- tensor sizes ----------------------------------------------------------------------------

void write_tensor_sizes(const SimulationResult& r, const SimulationReportOptions& o, SimulationReportFiles& files) {
  std::string head = "phase,tensor,seeds,elements,fp32_bytes";
  for (size_t c = 0; c < r.inputs.configs.size(); ++c) head += fmt::format(",{}_bytes", config_name(r, c));
  std::string csv = "trace," + head + "\n";
  for (const TensorFootprint& f : r.footprints) {
    csv += fmt::format("{},{},{},{},{},{}", r.inputs.traces[f.trace].label, phase_name(f.phase),
                       core::tensor_name(f.tensor), f.seeds, f.elements, bytes_in(f.elements, core::kFp32));
    for (const SimulationConfig& c : r.inputs.configs)
      csv += fmt::format(",{}", bytes_in(static_cast<double>(f.elements), c.config, f.tensor));
    csv += "\n";
  }
  write_output(o, files, "tensor_sizes.csv", csv);
  std::string sweep = head + "\n";
  for (const SweepPoint& s : r.sweep) {
    sweep += fmt::format("{},{},{},{},{}", phase_name(s.phase), core::tensor_name(s.tensor), s.seeds, s.elements,
                         bytes_in(s.elements, core::kFp32));
    for (const SimulationConfig& c : r.inputs.configs)
      sweep += fmt::format(",{}", bytes_in(s.elements, c.config, s.tensor));
    sweep += "\n";
  }
  write_output(o, files, "tensor_sizes_sweep.csv", sweep);

  // Data blocks: per (phase, tensor) FP32 curve; per phase the five tensors' total at FP32 and
  // under each configuration; then the traces' phase totals at FP32 as points.
  std::string dat;
  std::vector<std::pair<std::string, std::string>> blocks;  // title, style
  std::set<std::pair<int, int>> keys;
  for (const SweepPoint& s : r.sweep) keys.insert({static_cast<int>(s.phase), static_cast<int>(s.tensor)});
  for (const auto& [phase, tensor] : keys) {
    dat += fmt::format("# {} {} FP32: seeds MiB\n", core::kPhaseNames[phase], core::kTensorNames[tensor]);
    for (const SweepPoint& s : r.sweep)
      if (static_cast<int>(s.phase) == phase && static_cast<int>(s.tensor) == tensor)
        dat += fmt::format("{} {:.6g}\n", s.seeds, bytes_in(s.elements, core::kFp32) / kMiB);
    dat += "\n\n";
    blocks.push_back(
        {fmt::format("{} {} (FP32)", core::kPhaseNames[phase], core::kTensorNames[tensor]), "with lines dt 3 lw 1"});
  }
  std::set<int> phases;
  for (const auto& key : keys) phases.insert(key.first);
  for (int phase : phases) {
    for (int c = -1; c < static_cast<int>(r.inputs.configs.size()); ++c) {
      std::map<int, double> total;
      for (const SweepPoint& s : r.sweep)
        if (static_cast<int>(s.phase) == phase)
          total[s.seeds] +=
              c < 0 ? bytes_in(s.elements, core::kFp32) : bytes_in(s.elements, r.inputs.configs[c].config, s.tensor);
      const std::string which = c < 0 ? "FP32" : config_name(r, static_cast<size_t>(c));
      dat += fmt::format("# {} five tensors, {}: seeds MiB\n", core::kPhaseNames[phase], which);
      for (const auto& [seeds, bytes] : total) dat += fmt::format("{} {:.6g}\n", seeds, bytes / kMiB);
      dat += "\n\n";
      blocks.push_back({fmt::format("{} all tensors, {}", core::kPhaseNames[phase], which), "with lines lw 3"});
    }
  }
  std::map<std::pair<int, int>, double> trace_totals;  // (trace, phase) -> FP32 bytes
  for (const TensorFootprint& f : r.footprints)
    if (f.seeds > 0)
      trace_totals[{static_cast<int>(f.trace), static_cast<int>(f.phase)}] += bytes_in(f.elements, core::kFp32);
  if (!trace_totals.empty()) {
    dat += "# traces: seeds MiB (FP32, five tensors of the phase)\n";
    for (const auto& [key, bytes] : trace_totals) {
      const SimulationTrace& t = r.inputs.traces[key.first];
      const int seeds = key.second == static_cast<int>(core::Phase::kIk) ? t.ik_seeds : t.to_seeds;
      dat += fmt::format("{} {:.6g} {}\n", seeds, bytes / kMiB, quoted(t.label));
    }
    dat += "\n\n";
    blocks.push_back({"traces (FP32, per phase)", "with points pt 7 ps 1.2 lc rgb 'black'"});
  }
  write_output(o, files, "tensor_sizes.dat", dat);

  std::string gp = gp_header("tensor_sizes", 1200, 800);
  gp +=
      "set logscale xy\nset xlabel 'seeds of the phase (IK: ik_seeds, trajopt: to_seeds)'\n"
      "set ylabel 'bytes (MiB)'\nset grid\nset key outside right top font ',8'\n"
      "set title 'vapr simulate: tensor sizes against seeds, L2 of each device marked'\n";
  std::map<double, std::string> l2_lines;  // one line per L2 size, naming every device that has it
  for (const DeviceProfile& d : r.inputs.devices) {
    std::string& names = l2_lines[d.l2_size_mib.value];
    names += (names.empty() ? "" : ", ") + d.name;
  }
  int arrow = 1;
  for (const auto& [l2, devices] : l2_lines) {
    gp += fmt::format("set arrow {} from graph 0, first {} to graph 1, first {} nohead dt 2 lw 1.5 lc rgb '#aa0000'\n",
                      arrow, l2, l2);
    // Labels alternate right below their line and left above it, so close sizes (H100 50,
    // H200 60 MiB) do not collide.
    gp += fmt::format("set label {} {} at graph {}, first {} {} offset 0,{} font ',8' tc rgb '#aa0000' front\n", arrow,
                      gp_string(fmt::format("L2 {:g} MiB: {}", l2, devices)), arrow % 2 ? "0.99" : "0.01", l2,
                      arrow % 2 ? "right" : "left", arrow % 2 ? "-0.9" : "0.9");
    ++arrow;
  }
  if (blocks.empty()) {
    gp +=
        "set label 100 'no seed counts in the traces (source ik_seeds/to_seeds): nothing to plot' at graph 0.5, "
        "graph 0.5 center\nset xrange [1:10000]\nset yrange [0.1:1000]\nplot NaN notitle\n";
  } else {
    gp += "plot ";
    for (size_t i = 0; i < blocks.size(); ++i)
      gp += fmt::format("{}'tensor_sizes.dat' index {} using 1:2 {} title {}", i ? ", \\\n     " : "", i,
                        blocks[i].second, gp_string(blocks[i].first));
    gp += "\n";
  }
  write_plot(o, files, "tensor_sizes", gp);
}

// ---- markdown --------------------------------------------------------------------------------

std::string markdown(const SimulationResult& r, const SimulationReportOptions& o, const SimulationReportFiles& files,
                     const std::string& revision, const std::string& time) {
  const SimulationInputs& in = r.inputs;
  const ModelOptions& mo = in.options;
  const std::vector<core::Phase> phases = active_phases(r);
  const std::vector<std::string> groups = groups_of(r);
  std::string md;
  auto out = [&]<typename... T>(fmt::format_string<T...> f, T&&... args) {
    md += fmt::format(f, std::forward<T>(args)...);
  };

  out("# vapr simulate: predicted speedups of narrow tensor storage\n\n");
  out("Generated by `{}` on {} (revision {}, {}). The memory-traffic model "
      "(`gpu_model/include/vapr/gpu_model/traffic_model.h`) calibrates each kernel on its FP32 trace and predicts "
      "it under each precision configuration on each device profile. Nothing here is measured except the traces' "
      "FP32 times.\n\n",
      o.command, time, revision, cpu_description());
  out("Model: placement `{}`, L2 usable fraction {}, compute/memory overlap {}, launch {} us, {} bandwidth, "
      "memory part bounded by `{}`. "
      "Converter timing from `{}` (worst case over each configuration's formats; "
      "`gpu_model/include/vapr/gpu_model/converter_timing.h`).\n\n",
      placement_name(mo.placement), mo.l2_usable_fraction, mo.overlap, mo.launch_us,
      mo.measured_bandwidth ? "measured copy (where a profile has one)" : "peak", memory_terms_name(mo.memory_terms),
      path_for_report(in.converter_file, o.path_base));
  // Only where a configuration stores a tensor in a block format does that second table enter.
  const bool any_block = std::any_of(in.configs.begin(), in.configs.end(),
                                     [](const SimulationConfig& c) { return c.config.has_blocks(); });
  if (any_block)
    out("Block-format tensors are converted by the OCP MX block converters where `{}` times them (`vapr sim "
        "--block`: one quantiser and one dequantiser per SM); others by their element format's unit.\n\n",
        in.block_timing_file.empty() ? std::string("(no block timing table)")
                                     : path_for_report(in.block_timing_file, o.path_base));
  if (mo.sm_scaling == SmScaling::kLinear)
    out("SM scaling: linear (the compute part scales with SMs x clock).\n\n");
  else
    out("SM scaling: by clock and occupied SMs, with each kernel's issue demand {} (`traffic_model.h`).\n\n",
        in.issue_demand_file.empty() ? fmt::format("{} for every kernel (no fit given)", mo.default_issue_demand)
                                     : fmt::format("fitted on CUDA MPS slices in `{}` ({} kernels; others {})",
                                                   path_for_report(in.issue_demand_file, o.path_base),
                                                   mo.issue_demand.size(), mo.default_issue_demand));

  out("Fixed time per kernel call: {}.\n\n",
      in.launch_fit_file.empty()
          ? fmt::format("{} us for every kernel (an assumption; no fit given)", mo.launch_us)
          : fmt::format("fitted per kernel class on measured traces in `{}` ({} kernels; others {} us)",
                        path_for_report(in.launch_fit_file, o.path_base), mo.fixed_us_by_kernel.size(), mo.launch_us));
  out("## Inputs\n\n| configuration | file |");
  for (std::string_view t : core::kTensorNames) out(" {} |", t);
  out(" converter latency (cycles) | values/cycle/SM | SM ops/value |\n|---|---|");
  for (size_t i = 0; i < core::kTensorCount + 3; ++i) out("---|");
  out("\n");
  for (const SimulationConfig& c : in.configs) {
    out("| {} | {} |", c.config.name, c.file.empty() ? "-" : path_for_report(c.file, o.path_base));
    for (size_t t = 0; t < core::kTensorCount; ++t) out(" {} |", c.config.format_name_of(static_cast<core::Tensor>(t)));
    out(" {:g} | {:g} | {:g} |\n", c.converter.latency_cycles, c.converter.values_per_cycle_per_sm,
        c.converter.sm_issue_slots_per_value);
  }
  out("\n| device | SMs | SM clock (MHz) | L2 (MiB) | DRAM (GB/s) | file |\n|---|---|---|---|---|---|\n");
  for (const DeviceProfile& d : in.devices)
    out("| {} | {:g} | {:g} | {:g} | {:g}{} | {} |\n", d.name, d.sms.value, d.sm_clock_mhz.value, d.l2_size_mib.value,
        d.dram_bandwidth_gbps.value,
        d.measured_copy_bandwidth_gbps ? fmt::format(" ({:g} measured)", d.measured_copy_bandwidth_gbps->value) : "",
        path_for_report(d.file, o.path_base));
  out("\n| trace | file | gpu | calibrated on | ik_seeds | to_seeds | records | measured FP32 (ms) |\n"
      "|---|---|---|---|---|---|---|---|\n");
  for (const SimulationTrace& t : in.traces) {
    double measured = 0;
    for (const core::KernelInvocation& k : t.trace.invocations) measured += k.time_us * static_cast<double>(k.count());
    out("| {} | {} | {} | {} | {} | {} | {} | {:.3f} |\n", t.label, path_for_report(t.file, o.path_base),
        t.gpu.empty() ? "-" : t.gpu, t.measured_on.name, t.ik_seeds ? std::to_string(t.ik_seeds) : "-",
        t.to_seeds ? std::to_string(t.to_seeds) : "-", t.trace.invocations.size(), measured / 1e3);
  }

  out("\n## Predicted speedups\n\nWhole run (every kernel of every attempt) and per phase, summed over the "
      "traces of each seed setting. Plot: `speedups.png`; data: `speedups.csv`.\n\n"
      "| device | configuration | seeds | traces | FP32 (ms) | predicted (ms) | speedup |");
  for (core::Phase p : phases) out(" {} |", phase_name(p));
  out("\n|---|---|---|---|---|---|---|");
  for (size_t i = 0; i < phases.size(); ++i) out("---|");
  out("\n");
  for (const SpeedupRow& s : r.speedups) {
    out("| {} | {} | {} | {} | {:.3f} | {:.3f} | {} |", in.devices[s.device].name, config_name(r, s.config), s.group,
        s.traces, s.fp32_us / 1e3, s.us / 1e3, times(s.speedup()));
    for (core::Phase p : phases) out(" {} |", times(s.phase_speedup(p)));
    out("\n");
  }

  out("\n## Per environment and phase\n\nModel FP32 time -> predicted time in ms (speedup). All rows: "
      "`phases.csv`.\n");
  for (size_t c = 0; c < in.configs.size(); ++c) {
    out("\n### {}\n\n| device | trace |", config_name(r, c));
    for (core::Phase p : phases) out(" {} |", phase_name(p));
    out(" whole run |\n|---|---|");
    for (size_t i = 0; i <= phases.size(); ++i) out("---|");
    out("\n");
    for (const SimulationRun& run : r.runs) {
      if (run.config != c) continue;
      out("| {} | {} |", in.devices[run.device].name, in.traces[run.trace].label);
      for (core::Phase p : phases) {
        const double f = run.prediction.phase_fp32_us(p), u = run.prediction.phase_us(p);
        if (f == 0 && u == 0)
          out(" - |");
        else
          out(" {:.3f} -> {:.3f} ({}) |", f / 1e3, u / 1e3, times(u > 0 ? f / u : 0));
      }
      out(" {:.3f} -> {:.3f} ({}) |\n", run.prediction.total_fp32_us() / 1e3, run.prediction.total_us() / 1e3,
          times(run.prediction.speedup()));
    }
  }

  out("\n## Per-kernel breakdown\n\nSummed over the traces of each seed setting; `measured` is the FP32 trace on "
      "its own GPU, `FP32` and the configuration are the model on the device. DRAM is the L2 model's traffic. "
      "Per environment: `kernels.csv`; plot: `kernels.png`.\n");
  for (size_t c = 0; c < in.configs.size(); ++c)
    for (size_t d = 0; d < in.devices.size(); ++d)
      for (const std::string& g : groups) {
        std::vector<KernelRow> rows;
        for (const SimulationRun& run : r.runs)
          if (run.config == c && run.device == d && r.group_of(in.traces[run.trace]) == g)
            add_kernels(run.prediction, rows);
        out("\n### {} on {}, seeds {}\n\n"
            "| phase | kernel | calls | measured (ms) | FP32 (ms) | {} (ms) | speedup | DRAM FP32 -> cfg (MB) | "
            "converter (us) |\n|---|---|---|---|---|---|---|---|---|\n",
            config_name(r, c), in.devices[d].name, g, config_name(r, c));
        for (const KernelRow& k : rows)
          out("| {} | {} | {} | {:.3f} | {:.3f} | {:.3f} | {} | {:.1f} -> {:.1f} | {:.1f} |\n", phase_name(k.phase),
              k.kernel, k.invocations, k.measured_us / 1e3, k.fp32_us / 1e3, k.us / 1e3, times(k.speedup()),
              k.dram_fp32 / 1e6, k.dram / 1e6, k.convert_us);
      }

  if (!in.batch_traces.empty()) {
    out("\n## Batch size at which the configuration first gains {:.0f}%\n\n"
        "FP32 traces of {} at {} batch sizes (IK / TO seeds: ",
        100 * (kFirstGainSpeedup - 1), in.batch_traces.front().env, in.batch_traces.size());
    for (size_t t = 0; t < in.batch_traces.size(); ++t)
      out("{}{} (`{}`)", t ? ", " : "", batch_label(in.batch_traces[t]),
          path_for_report(in.batch_traces[t].file, o.path_base));
    out("), each predicted under both placements: `lsu` (the proposed converter in the load/store path) and `sm` "
        "(conversion in SM instructions, today's paths). Each row names the first measured batch size whose "
        "predicted speedup reaches {:.2f}x (with the speedup there), or `none` when no measured batch size does; "
        "the speedup in parentheses after it is the prediction at the largest measured batch, {}. Kernel columns add "
        "the kernel's calls in every phase. Data: "
        "`batch_gain.csv`; plot (whole run): `batch_gain.png`. These are predictions from measured FP32 traces, "
        "not measured narrow runs.\n",
        kFirstGainSpeedup, batch_label(in.batch_traces.back()));
    const std::vector<std::string> items = batch_items(r);
    for (size_t c = 0; c < in.configs.size(); ++c) {
      out("\n### {}\n\n| device | placement |", config_name(r, c));
      for (const std::string& item : items) out(" {} |", item);
      out("\n|---|---|");
      for (size_t i = 0; i < items.size(); ++i) out("---|");
      out("\n");
      for (size_t d = 0; d < in.devices.size(); ++d)
        for (const Placement placement : {Placement::kLoadStoreUnit, Placement::kSmInstructions}) {
          out("| {} | {} |", in.devices[d].name, placement_name(placement));
          for (const std::string& item : items) {
            const FirstGain g = first_gain(r, d, c, placement, item);
            if (g.trace >= 0)
              out(" {} ({}; {}) |", batch_label(in.batch_traces[static_cast<size_t>(g.trace)]), times(g.speedup_there),
                  times(g.speedup_at_largest));
            else
              out(" none ({}) |", times(g.speedup_at_largest));
          }
          out("\n");
        }
    }
  }

  out("\n## Tensor sizes against seeds\n\nEach tensor's largest buffer in each phase of each trace (MiB); the model "
      "keeps the five tensors in {:g} % of L2 between kernels. Sweep over seed counts (values per seed from the "
      "traces, [B,H,S,4] with B = seeds x line-search points): `tensor_sizes_sweep.csv`; plot: `tensor_sizes.png`.\n\n",
      100 * mo.l2_usable_fraction);
  out("| device | L2 (MiB) | usable for the tensors (MiB) |\n|---|---|---|\n");
  for (const DeviceProfile& d : in.devices)
    out("| {} | {:g} | {:.1f} |\n", d.name, d.l2_size_mib.value, d.l2_size_mib.value * mo.l2_usable_fraction);
  out("\n| trace | phase | tensor | seeds | values | FP32 (MiB) |");
  for (size_t c = 0; c < in.configs.size(); ++c) out(" {} (MiB) |", config_name(r, c));
  out("\n|---|---|---|---|---|---|");
  for (size_t c = 0; c < in.configs.size(); ++c) out("---|");
  out("\n");
  for (const TensorFootprint& f : r.footprints) {
    out("| {} | {} | {} | {} | {} | {:.3f} |", in.traces[f.trace].label, phase_name(f.phase),
        core::tensor_name(f.tensor), f.seeds ? std::to_string(f.seeds) : "-", f.elements,
        bytes_in(static_cast<double>(f.elements), core::kFp32) / kMiB);
    for (const SimulationConfig& c : in.configs)
      out(" {:.3f} |", bytes_in(static_cast<double>(f.elements), c.config, f.tensor) / kMiB);
    out("\n");
  }
  if (!r.sweep.empty()) {
    out("\nFive tensors of a phase together (MiB) at selected seed counts:\n\n| phase | seeds | FP32 |");
    for (size_t c = 0; c < in.configs.size(); ++c) out(" {} |", config_name(r, c));
    out("\n|---|---|---|");
    for (size_t c = 0; c < in.configs.size(); ++c) out("---|");
    out("\n");
    std::map<std::pair<int, int>, std::vector<double>> totals;  // (phase, seeds) -> FP32, configs...
    for (const SweepPoint& s : r.sweep) {
      auto& t = totals[{static_cast<int>(s.phase), s.seeds}];
      t.resize(in.configs.size() + 1, 0.0);
      t[0] += bytes_in(s.elements, core::kFp32);
      for (size_t c = 0; c < in.configs.size(); ++c) t[c + 1] += bytes_in(s.elements, in.configs[c].config, s.tensor);
    }
    for (const auto& [key, t] : totals) {
      out("| {} | {} |", core::kPhaseNames[key.first], key.second);
      for (double b : t) out(" {:.2f} |", b / kMiB);
      out("\n");
    }
  }
  if (!files.notes.empty()) {
    out("\n## Notes\n\n");
    for (const std::string& n : files.notes) out("- {}\n", n);
  }
  return md;
}

// ---- JSON ------------------------------------------------------------------------------------

Json phase_json(double fp32_us, double us) {
  Json j;
  j["fp32_us"] = fp32_us;
  j["predicted_us"] = us;
  j["speedup"] = us > 0 ? fp32_us / us : 0.0;
  return j;
}

Json result_json(const SimulationResult& r, const SimulationReportOptions& o, const SimulationReportFiles& files,
                 const std::string& revision, const std::string& time) {
  const SimulationInputs& in = r.inputs;
  Json j;
  j["schema"] = kSimulateSchema;
  j["provenance"] = {{"command", o.command}, {"revision", revision}, {"time", time}, {"machine", cpu_description()}};
  j["model"] = {
      {"placement", placement_name(in.options.placement)},
      {"l2_usable_fraction", in.options.l2_usable_fraction},
      {"overlap", in.options.overlap},
      {"launch_us", in.options.launch_us},
      {"measured_bandwidth", in.options.measured_bandwidth},
      {"memory_terms", memory_terms_name(in.options.memory_terms)},
      {"sm_scaling", in.options.sm_scaling == SmScaling::kLinear ? "linear" : "occupancy"},
      {"issue_demand", in.options.issue_demand},
      {"issue_demand_file", in.issue_demand_file.empty() ? "" : path_for_report(in.issue_demand_file, o.path_base)},
      {"fixed_us_by_kernel", in.options.fixed_us_by_kernel},
      {"launch_fit_file", in.launch_fit_file.empty() ? "" : path_for_report(in.launch_fit_file, o.path_base)},
      {"converter_timing", path_for_report(in.converter_file, o.path_base)}};
  for (const SimulationConfig& c : in.configs) {
    Json cj;
    cj["name"] = c.config.name;
    cj["file"] = path_for_report(c.file, o.path_base);
    for (size_t t = 0; t < core::kTensorCount; ++t)
      cj["tensors"][std::string(core::kTensorNames[t])] = c.config.format_name_of(static_cast<core::Tensor>(t));
    cj["converter"] = {{"latency_cycles", c.converter.latency_cycles},
                       {"values_per_cycle_per_sm", c.converter.values_per_cycle_per_sm},
                       {"sm_issue_slots_per_value", c.converter.sm_issue_slots_per_value}};
    j["configs"].push_back(cj);
  }
  for (const DeviceProfile& d : in.devices)
    j["devices"].push_back({{"name", d.name},
                            {"file", path_for_report(d.file, o.path_base)},
                            {"l2_mib", d.l2_size_mib.value},
                            {"sms", d.sms.value},
                            {"sm_clock_mhz", d.sm_clock_mhz.value},
                            {"dram_gbps", d.dram_bandwidth_gbps.value}});
  for (const SimulationTrace& t : in.traces)
    j["traces"].push_back({{"label", t.label},
                           {"file", path_for_report(t.file, o.path_base)},
                           {"env", t.env},
                           {"seeds", t.seeds},
                           {"gpu", t.gpu},
                           {"ik_seeds", t.ik_seeds},
                           {"to_seeds", t.to_seeds},
                           {"calibrated_on", t.measured_on.name},
                           {"records", t.trace.invocations.size()}});
  j["speedups"] = Json::array();
  for (const SpeedupRow& s : r.speedups) {
    Json sj = {{"device", in.devices[s.device].name},
               {"config", config_name(r, s.config)},
               {"seeds", s.group},
               {"traces", s.traces}};
    sj["whole"] = phase_json(s.fp32_us, s.us);
    for (size_t p = 0; p < core::kPhaseNames.size(); ++p)
      if (s.phase_fp32_us[p] > 0 || s.phase_us[p] > 0)
        sj["phases"][std::string(core::kPhaseNames[p])] = phase_json(s.phase_fp32_us[p], s.phase_us[p]);
    j["speedups"].push_back(sj);
  }
  j["runs"] = Json::array();
  for (const SimulationRun& run : r.runs) {
    Json rj = {{"trace", in.traces[run.trace].label},
               {"device", in.devices[run.device].name},
               {"config", config_name(r, run.config)}};
    rj["whole"] = phase_json(run.prediction.total_fp32_us(), run.prediction.total_us());
    for (core::Phase p : active_phases(r)) {
      const double f = run.prediction.phase_fp32_us(p), u = run.prediction.phase_us(p);
      if (f > 0 || u > 0) rj["phases"][std::string(phase_name(p))] = phase_json(f, u);
    }
    rj["kernels"] = Json::array();
    for (const KernelRow& k : kernels_of(run.prediction))
      rj["kernels"].push_back({{"phase", phase_name(k.phase)},
                               {"kernel", k.kernel},
                               {"invocations", k.invocations},
                               {"measured_us", k.measured_us},
                               {"fp32_us", k.fp32_us},
                               {"predicted_us", k.us},
                               {"dram_bytes_fp32", k.dram_fp32},
                               {"dram_bytes", k.dram},
                               {"tensor_bytes_fp32", k.tensor_fp32},
                               {"tensor_bytes", k.tensor},
                               {"convert_us", k.convert_us}});
    j["runs"].push_back(rj);
  }
  j["tensor_sizes"] = Json::array();
  for (const TensorFootprint& f : r.footprints) {
    Json fj = {{"trace", in.traces[f.trace].label},
               {"phase", phase_name(f.phase)},
               {"tensor", core::tensor_name(f.tensor)},
               {"seeds", f.seeds},
               {"elements", f.elements},
               {"fp32_bytes", bytes_in(static_cast<double>(f.elements), core::kFp32)}};
    for (const SimulationConfig& c : in.configs)
      fj["bytes"][c.config.name] = bytes_in(static_cast<double>(f.elements), c.config, f.tensor);
    j["tensor_sizes"].push_back(fj);
  }
  j["tensor_size_sweep"] = Json::array();
  for (const SweepPoint& s : r.sweep) {
    Json sj = {{"phase", phase_name(s.phase)},
               {"tensor", core::tensor_name(s.tensor)},
               {"seeds", s.seeds},
               {"elements", s.elements},
               {"fp32_bytes", bytes_in(s.elements, core::kFp32)}};
    for (const SimulationConfig& c : in.configs) sj["bytes"][c.config.name] = bytes_in(s.elements, c.config, s.tensor);
    j["tensor_size_sweep"].push_back(sj);
  }
  j["batch_gain"] = Json::array();
  for (const BatchGainPoint& b : r.batch_gain) {
    const SimulationTrace& t = in.batch_traces[b.trace];
    j["batch_gain"].push_back({{"device", in.devices[b.device].name},
                               {"config", config_name(r, b.config)},
                               {"placement", placement_name(b.placement)},
                               {"trace", path_for_report(t.file, o.path_base)},
                               {"ik_seeds", t.ik_seeds},
                               {"to_seeds", t.to_seeds},
                               {"item", b.item},
                               {"fp32_us", b.fp32_us},
                               {"predicted_us", b.us},
                               {"speedup", b.speedup()}});
  }
  j["first_gain_speedup"] = kFirstGainSpeedup;
  j["notes"] = files.notes;
  return j;
}

}  // namespace

SimulationReportFiles write_simulation_report(const SimulationResult& r, const SimulationReportOptions& o) {
  SimulationReportFiles files;
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) throw Error(fmt::format("{}: cannot create the output folder: {}", o.out_dir.string(), ec.message()));
  if (o.gnuplot.empty())
    files.notes.push_back(
        "gnuplot not found on PATH: wrote the .gp and .dat files, no PNGs (install gnuplot and "
        "run `gnuplot NAME.gp` in this folder)");
  write_speedups(r, o, files);
  write_kernels(r, o, files);
  write_tensor_sizes(r, o, files);
  write_batch_gain(r, o, files);
  const std::string revision = git_revision(), time = utc_timestamp();
  write_file_atomically(o.out_dir / "simulate.md", markdown(r, o, files, revision, time));
  write_file_atomically(o.out_dir / "simulate.json", result_json(r, o, files, revision, time).dump(1) + "\n");
  files.written.push_back(o.out_dir / "simulate.md");
  files.written.push_back(o.out_dir / "simulate.json");
  return files;
}

std::string simulation_summary(const SimulationResult& r) {
  const std::vector<core::Phase> phases = active_phases(r);
  size_t dw = 6, cw = 13, gw = 5;
  for (const DeviceProfile& d : r.inputs.devices) dw = std::max(dw, d.name.size());
  for (const SimulationConfig& c : r.inputs.configs) cw = std::max(cw, c.config.name.size());
  for (const SpeedupRow& s : r.speedups) gw = std::max(gw, s.group.size());
  std::string out = fmt::format("{:<{}}  {:<{}}  {:<{}}  {:>6}  {:>10}  {:>10}  {:>8}", "device", dw, "configuration",
                                cw, "seeds", gw, "traces", "FP32 ms", "pred. ms", "speedup");
  for (core::Phase p : phases) out += fmt::format("  {:>9}", phase_name(p));
  out += "\n";
  for (const SpeedupRow& s : r.speedups) {
    out += fmt::format("{:<{}}  {:<{}}  {:<{}}  {:>6}  {:>10.3f}  {:>10.3f}  {:>8}", r.inputs.devices[s.device].name,
                       dw, config_name(r, s.config), cw, s.group, gw, s.traces, s.fp32_us / 1e3, s.us / 1e3,
                       times(s.speedup()));
    for (core::Phase p : phases) out += fmt::format("  {:>9}", times(s.phase_speedup(p)));
    out += "\n";
  }
  return out;
}

}  // namespace vapr::gpu_model
