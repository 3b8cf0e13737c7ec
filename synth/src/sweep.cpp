// The issue-7 sweep: calibration, unpipelined units on every library, pipeline depth search
// on ASAP7, and the configurable unit. Every figure comes from a run_synthesis() call.
#include "vapr/synth/sweep.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "vapr/core/catalog.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/core/provenance.h"

#ifndef VAPR_SYNTH_FIXTURE_DIR
#define VAPR_SYNTH_FIXTURE_DIR "synth/fixtures"
#endif

namespace vapr::synth {
namespace fs = std::filesystem;

double map_target_ps() { return kClockTargets.back().period_ps(); }

std::vector<std::pair<core::FpFormat, std::string>> sweep_formats(UnitKind kind) {
  const bool decode_like = kind == UnitKind::kDecode || kind == UnitKind::kUnpack;
  auto same_hw = [&](const core::FpFormat& a, const core::FpFormat& b) {
    if (decode_like) return a.exp_bits == b.exp_bits && a.man_bits == b.man_bits && a.specials == b.specials;
    return a == b;
  };
  std::vector<std::pair<core::FpFormat, std::string>> out;
  auto add = [&](const core::FpFormat& f, std::string_view name) {
    for (auto& [g, aliases] : out)
      if (same_hw(f, g)) {
        if (core::format_name(g) != name) {
          if (!aliases.empty()) aliases += ' ';
          aliases += name;
        }
        return;
      }
    out.emplace_back(f, core::format_name(f) != name ? std::string(name) : std::string());
  };
  for (const auto& e : core::kCatalog) add(e.format, e.name);
  for (const auto& e : core::kPresets) add(e.format, e.name);
  return out;
}

Calibration calibrate(const CellLibrary& library, const FlowSettings& flow) {
  SynthJob job;
  job.label = library.name + "-calibration-reg2reg";
  job.top = "vapr_synth_reg_to_reg";
  job.sources = {fs::path(VAPR_SYNTH_FIXTURE_DIR) / "reg_to_reg.sv"};
  job.library = library;
  job.target_ps = 2000;
  job.clock_port = "clk_i";
  const SynthResult r = run_synthesis(job, flow);
  if (!r.sta_reg2reg_ps || !r.sta_reg2reg_arrival_ps)
    throw Error(
        fmt::format("{}: calibration found no register-to-register path; see {}", library.name, r.run_dir.string()));
  return Calibration{library.name, *r.sta_reg2reg_arrival_ps, *r.sta_reg2reg_ps - *r.sta_reg2reg_arrival_ps};
}

namespace {

struct Runner {
  const SweepOptions& options;
  SweepResult& result;

  bool have_rtl(UnitKind kind) {
    try {
      unit_sources(kind, options.rtl_dir);
      return true;
    } catch (const ConfigError& e) {
      const std::string note = fmt::format("{} not synthesised: {}", unit_name(kind), e.what());
      if (std::find(result.notes.begin(), result.notes.end(), note) == result.notes.end()) result.notes.push_back(note);
      return false;
    }
  }

  Measurement run(const UnitSpec& spec, const CellLibrary& lib, double target_ps, const Calibration* cal,
                  std::string format, std::string aliases) {
    SynthJob job = make_unit_job(spec, lib, target_ps, options.rtl_dir);
    if (cal && !job.clock_port.empty()) {
      job.input_delay_ps = cal->clk_to_q_ps;
      job.output_delay_ps = cal->setup_ps;
    }
    Measurement m{lib.name,
                  spec.kind,
                  std::move(format),
                  std::move(aliases),
                  spec.kind == UnitKind::kMulti ? 0 : spec.format.width(),
                  spec.num_pipe_regs,
                  spec.retimed,
                  target_ps,
                  {}};
    m.result = run_synthesis(job, options.flow);
    ++result.runs;
    if (m.result.from_cache) ++result.cached_runs;
    if (options.progress)
      options.progress(fmt::format("[{:3}] {:<44} {:9.3f} um^2 {:5} cells  ABC {:7.1f} ps  STA {:7.1f} ps{}",
                                   result.runs, job.label, m.result.area_um2, m.result.cells, m.result.abc_delay_ps,
                                   m.result.sta_min_period_ps, m.result.from_cache ? "  (cached)" : ""));
    return m;
  }

  // `spec` with NumPipeRegs 0 gives the logic delay and the rule; for kPipe the retimed
  // search then measures the depth. kMulti (no registered variant) is estimated only.
  void depth_search(UnitSpec spec, const CellLibrary& lib, const Calibration& cal, const std::string& format,
                    const std::string& aliases) {
    for (const ClockTarget& target : kClockTargets) {
      const double period = target.period_ps();
      DepthResult d{lib.name, spec.kind, format, target, 0, std::nullopt, std::nullopt, std::nullopt, 0, std::nullopt};
      spec.num_pipe_regs = 0;
      spec.retimed = false;
      const Measurement comb = run(spec, lib, period, &cal, format, aliases);
      d.logic_ps =
          spec.kind == UnitKind::kPipe ? comb.result.sta_min_period_ps - cal.overhead_ps() : comb.result.sta_arrival_ps;
      const double budget = period - cal.overhead_ps();
      if (budget > 0) d.regs = std::max(1, static_cast<int>(std::ceil(d.logic_ps / budget - 1e-9))) - 1;
      if (spec.kind == UnitKind::kPipe && budget > 0) {
        auto meets = [&](const Measurement& m) { return m.result.sta_min_period_ps <= period; };
        if (meets(comb)) {
          d.measured_regs = 0;
          d.at = comb;
        }
        spec.retimed = true;
        for (int k = 1; !d.measured_regs && k <= options.max_pipe_regs; ++k) {
          spec.num_pipe_regs = k;
          try {
            d.at = run(spec, lib, period, &cal, format, aliases);
          } catch (const Error& e) {  // one depth's tool failure does not end the sweep
            result.notes.push_back(fmt::format("retimed depth {} not measured: {}", k, e.what()));
            continue;
          }
          d.deepest_tried = k;
          if (meets(*d.at)) d.measured_regs = k;
        }
        // The netlist a row gives as its answer must still be the RTL (a row whose deepest try
        // missed the period is left unchecked: its SAT problem is the largest and answers nothing).
        if (d.measured_regs && d.at && d.at->retimed) {
          SynthJob job = make_unit_job(UnitSpec{spec.kind, spec.format, d.at->pipe_regs, spec.decode, true}, lib,
                                       period, options.rtl_dir);
          try {
            d.equivalence = check_retimed_equivalence(job, d.at->result, options.flow);
          } catch (const Error& e) {
            result.notes.push_back(fmt::format("equivalence not checked: {}", e.what()));
          }
          if (d.equivalence && !d.equivalence->equivalent)
            result.notes.push_back(fmt::format("{}: the retimed netlist differs from the RTL; counterexample in {}",
                                               job.label, d.equivalence->log.string()));
        }
      }
      result.depths.push_back(d);
    }
  }
};

}  // namespace

std::vector<CellLibrary> selected_libraries(const SweepOptions& options) {
  std::vector<CellLibrary> out;
  for (const CellLibrary& lib : available_libraries(options.libraries))
    if (options.only_libraries.empty() || std::find(options.only_libraries.begin(), options.only_libraries.end(),
                                                    lib.name) != options.only_libraries.end())
      out.push_back(unpack_library(lib, options.flow.work_dir));
  if (out.empty()) throw ConfigError("no cell library found (check --osu-lib and --liberty-dir)");
  return out;
}

SweepResult run_sweep(const SweepOptions& options) {
  SweepResult result;
  result.yosys_version = yosys_version(options.flow);
  result.sta_version = sta_version(options.flow);
  result.git_revision = git_revision();
  result.timestamp = utc_timestamp();
  result.map_target_ps = map_target_ps();
  result.max_pipe_regs = options.max_pipe_regs;
  result.libraries = selected_libraries(options);
  for (const char* missing : {"nangate45", "asap7"})
    if (std::none_of(result.libraries.begin(), result.libraries.end(),
                     [&](const CellLibrary& l) { return l.name == missing; }))
      result.notes.push_back(fmt::format("library {} not available (Liberty files not found)", missing));

  Runner runner{options, result};
  std::vector<core::FpFormat> rep;
  for (const char* name : kRepresentative) rep.push_back(core::parse_format(name));
  const double target = map_target_ps();

  for (const CellLibrary& lib : result.libraries) {
    result.calibrations.push_back(calibrate(lib, options.flow));
    const Calibration& cal = result.calibrations.back();
    if (options.progress)
      options.progress(
          fmt::format("{}: flip-flop clock-to-Q {:.1f} ps + setup {:.1f} ps", lib.name, cal.clk_to_q_ps, cal.setup_ps));
    const bool full = lib.name == "asap7";
    for (UnitKind kind : {UnitKind::kEncode, UnitKind::kDecode}) {
      if (!runner.have_rtl(kind)) continue;
      if (full) {
        for (const auto& [f, aliases] : sweep_formats(kind))
          result.measurements.push_back(
              runner.run(UnitSpec{kind, f, 0, false}, lib, target, nullptr, core::format_name(f), aliases));
      } else {
        for (const core::FpFormat& f : rep)
          result.measurements.push_back(
              runner.run(UnitSpec{kind, f, 0, false}, lib, target, nullptr, core::format_name(f), ""));
      }
    }
    if (runner.have_rtl(UnitKind::kPipe))
      for (bool decode : {false, true}) {
        const auto add_depths = [&](const core::FpFormat& f, const std::string& aliases) {
          runner.depth_search(UnitSpec{UnitKind::kPipe, f, 0, decode}, lib, cal,
                              core::format_name(f) + (decode ? " FPn->FP32" : " FP32->FPn"), aliases);
        };
        if (full) {
          for (const auto& [f, aliases] : sweep_formats(decode ? UnitKind::kDecode : UnitKind::kEncode))
            add_depths(f, aliases);
        } else {
          for (const core::FpFormat& f : rep) add_depths(f, "");
        }
      }
    if (!full) continue;
    for (UnitKind kind : {UnitKind::kPack, UnitKind::kUnpack}) {
      if (!runner.have_rtl(kind)) continue;
      for (const core::FpFormat& f : rep)
        result.measurements.push_back(
            runner.run(UnitSpec{kind, f, 0, false}, lib, target, nullptr, core::format_name(f), ""));
    }
    if (runner.have_rtl(UnitKind::kMulti)) {
      const UnitSpec spec{UnitKind::kMulti, {}, 0, false};
      result.measurements.push_back(runner.run(spec, lib, target, nullptr, "all vapr_pkg::FORMATS", ""));
      runner.depth_search(spec, lib, cal, "all vapr_pkg::FORMATS", "");
    }
  }
  return result;
}

}  // namespace vapr::synth
