// Converter timing sweeps and their JSON (vapr.converter-timing/1) and Markdown forms.
#include "vapr/sim/converter_timing.h"

#include <fmt/format.h>

#include <map>

#include "json_io.h"
#include "vapr/core/format_name.h"
#include "vapr/core/provenance.h"

namespace vapr::sim {
namespace {

SimResult run_one(const TimingSweep& s, const PathParams& path, Placement placement, const ConverterConfig& conv,
                  Direction dir) {
  SimConfig c;
  c.device = s.device;
  c.placement = placement;
  c.converter = conv;
  c.stream = s.stream;
  c.stream.direction = dir;
  c.path = path;
  return simulate(c);
}

nlohmann::json path_json(const SimResult& r, const SimResult& fp32) {
  const PhaseResult& p = r.phases.at(0);
  nlohmann::json j = to_json(p);
  j["speedup_vs_fp32"] = double(fp32.phases.at(0).cycles) / double(p.cycles);
  j["sm_ops_per_value"] = r.config.path.sm_ops_per_value;
  return j;
}

}  // namespace

TimingTable run_timing_sweep(const TimingSweep& s, void (*progress)(const TimingRecord&, void*), void* user) {
  TimingTable t;
  t.sweep = s;
  t.path = from_device(gpu_model::find_device_profile(s.device), s.measured_bandwidth);
  ConverterConfig fp32;
  fp32.format = "fp32";
  t.fp32_load = run_one(s, t.path, Placement::kNone, fp32, Direction::kLoad);
  t.fp32_store = run_one(s, t.path, Placement::kNone, fp32, Direction::kStore);
  std::map<std::string, std::pair<SimResult, SimResult>> sm_cache;
  for (const std::string& format : s.formats) {
    for (int lanes : s.lanes_per_cycle)
      for (int regs : s.pipe_regs)
        for (int units : s.units_per_sm) {
          TimingRecord rec;
          rec.converter = {format, lanes, regs, units};
          rec.pack = measure_unit(rec.converter, false);
          rec.unpack = measure_unit(rec.converter, true);
          rec.lsu_load = run_one(s, t.path, Placement::kLsu, rec.converter, Direction::kLoad);
          rec.lsu_store = run_one(s, t.path, Placement::kLsu, rec.converter, Direction::kStore);
          auto it = sm_cache.find(format);
          if (it == sm_cache.end()) {
            it = sm_cache
                     .emplace(format,
                              std::make_pair(run_one(s, t.path, Placement::kSm, rec.converter, Direction::kLoad),
                                             run_one(s, t.path, Placement::kSm, rec.converter, Direction::kStore)))
                     .first;
          }
          rec.sm_load = it->second.first;
          rec.sm_store = it->second.second;
          t.records.push_back(rec);
          if (progress) progress(t.records.back(), user);
        }
  }
  return t;
}

std::string timing_json(const TimingTable& t, const std::string& command) {
  nlohmann::json records = nlohmann::json::array();
  for (const TimingRecord& r : t.records) {
    const core::FpFormat f = core::parse_format(r.converter.format);
    records.push_back({
        {"format", core::format_name(f)},
        {"width_bits", f.width()},
        {"values_per_word", f.values_per_word()},
        {"lanes_per_cycle", r.converter.lanes_per_cycle},
        {"pipe_regs", r.converter.pipe_regs},
        {"units_per_sm", r.converter.units_per_sm},
        {"unit", {{"pack", to_json(r.pack)}, {"unpack", to_json(r.unpack)}}},
        {"lsu", {{"load", path_json(r.lsu_load, t.fp32_load)}, {"store", path_json(r.lsu_store, t.fp32_store)}}},
        {"sm", {{"load", path_json(r.sm_load, t.fp32_load)}, {"store", path_json(r.sm_store, t.fp32_store)}}},
    });
  }
  SimConfig stream_cfg;
  stream_cfg.stream = t.sweep.stream;
  stream_cfg.path = t.path;
  stream_cfg.device = t.sweep.device;
  const nlohmann::json cfg = to_json(stream_cfg);
  nlohmann::json j = {
      {"schema", kConverterTimingSchema},
      {"device", t.sweep.device},
      {"units", {{"cycles", "SM clock cycles"}, {"bytes", "bytes"}, {"values", "FP32 elements"}}},
      {"stream", cfg["stream"]},
      {"path", cfg["path"]},
      {"fp32_baseline",
       {{"load", path_json(t.fp32_load, t.fp32_load)}, {"store", path_json(t.fp32_store, t.fp32_store)}}},
      {"records", records},
      {"provenance",
       {{"machine", cpu_description()}, {"revision", git_revision()}, {"time", utc_timestamp()}, {"command", command}}},
  };
  j["stream"].erase("direction");
  return j.dump(1) + "\n";
}

std::string timing_markdown(const TimingTable& t, const std::string& command) {
  std::string out = fmt::format(
      "# Converter timing, {} (SystemC + Verilated RTL)\n\n"
      "Machine: {}; revision {}; {}.\nCommand: `{}`\n\n"
      "One SM; {} elements streamed sequentially; cycles are SM cycles. `unit`: the converter on "
      "its own (latency in cycles, sustained values/cycle). `lsu`: converters in the load/store "
      "path; `sm`: conversion by SM instructions ({} ops/value assumed where not native). "
      "Speedup is over the FP32 stream (load {} cycles, store {} cycles).\n\n"
      "| format | bits | lanes | regs | units | pack lat | unpack lat | unpack val/cyc | "
      "lsu load cyc | lsu load x | lsu load stall | lsu store x | sm load x | sm store x | bytes/FP32 |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
      t.sweep.device, cpu_description(), git_revision(), utc_timestamp(), command, t.sweep.stream.elements,
      "8 (1 native)", t.fp32_load.phases.at(0).cycles, t.fp32_store.phases.at(0).cycles);
  for (const TimingRecord& r : t.records) {
    const auto& ll = r.lsu_load.phases.at(0);
    const auto& ls = r.lsu_store.phases.at(0);
    const double fl = double(t.fp32_load.phases.at(0).cycles);
    const double fs = double(t.fp32_store.phases.at(0).cycles);
    out += fmt::format(
        "| {} | {} | {} | {} | {} | {} | {} | {:.2f} | {} | {:.2f} | {} | {:.2f} | {:.2f} | {:.2f} | {:.3f} |\n",
        core::format_name(core::parse_format(r.converter.format)), r.lsu_load.width_bits, r.converter.lanes_per_cycle,
        r.converter.pipe_regs, r.converter.units_per_sm, r.pack.latency_cycles, r.unpack.latency_cycles,
        r.unpack.values_per_cycle, ll.cycles, fl / double(ll.cycles), ll.converter_stall_cycles, fs / double(ls.cycles),
        fl / double(r.sm_load.phases.at(0).cycles), fs / double(r.sm_store.phases.at(0).cycles), ll.bytes_vs_fp32);
  }
  return out;
}

}  // namespace vapr::sim
