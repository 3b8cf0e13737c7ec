// Settings of the simulator: defaults from device profiles, validation with messages that
// name the setting, names of the enums, and the JSON forms of configurations and results.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "json_io.h"
#include "slice.h"
#include "vapr/core/catalog.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/rtl/models.h"

namespace vapr::sim {

PathParams from_device(const gpu_model::DeviceProfile& d, bool measured_bandwidth) {
  PathParams p;
  p.sm_clock_mhz = d.sm_clock_mhz.value;
  p.dram_bytes_per_cycle = d.dram_bytes_per_sm_cycle(measured_bandwidth);
  p.l2_bytes_per_cycle = d.l2_bytes_per_cycle_per_sm.value;
  p.l2_latency_cycles = static_cast<int>(std::lround(d.l2_hit_latency_cycles.value));
  p.dram_latency_cycles = static_cast<int>(std::lround(d.dram_latency_cycles()));
  p.lsu_lanes = static_cast<int>(std::lround(d.lsu_lanes_per_sm.value));
  p.issue_width = static_cast<int>(std::lround(d.warp_schedulers_per_sm.value));
  p.max_warps = static_cast<int>(std::lround(d.max_warps_per_sm.value));
  return p;
}

std::vector<int> available_pipe_regs() { return {detail::kSlicePipeRegs.begin(), detail::kSlicePipeRegs.end()}; }
std::vector<int> available_cast_pipe_regs() { return {detail::kCastPipeRegs.begin(), detail::kCastPipeRegs.end()}; }

std::string to_string(Placement placement) {
  switch (placement) {
    case Placement::kNone: return "none";
    case Placement::kLsu: return "lsu";
    case Placement::kSm: return "sm";
  }
  return "?";
}
std::string to_string(Direction direction) {
  switch (direction) {
    case Direction::kLoad: return "load";
    case Direction::kStore: return "store";
    case Direction::kStoreLoad: return "store-load";
  }
  return "?";
}
Placement parse_placement(const std::string& text) {
  for (Placement p : {Placement::kNone, Placement::kLsu, Placement::kSm})
    if (to_string(p) == text) return p;
  throw ConfigError(fmt::format("placement '{}': expected none, lsu or sm", text));
}
Direction parse_direction(const std::string& text) {
  for (Direction d : {Direction::kLoad, Direction::kStore, Direction::kStoreLoad})
    if (to_string(d) == text) return d;
  throw ConfigError(fmt::format("direction '{}': expected load, store or store-load", text));
}

namespace detail {

uint32_t rtl_format_index(const core::FpFormat& f) {
  // The index in the RTL's own runtime table (vapr_pkg::FORMATS), read from a Verilated
  // vapr_cast_multi by the harness, so the simulator cannot order the table differently.
  static const rtl::MultiModel unit;
  if (const std::optional<rtl::MultiModel::Select> select = unit.select_for(f))
    return static_cast<uint32_t>(select->fmt_sel);
  throw ConfigError(fmt::format("format '{}': the RTL's runtime format table (rtl/vapr_pkg.sv) does not hold it",
                                core::format_name(f)));
}

// Thread instructions per value when the SM converts in registers. Assumption, not a
// measurement: formats Hopper converts in hardware (FP16, BF16, E4M3, E5M2: F2FP converts a
// pair per instruction, plus a byte permute to pack or unpack) cost about 1; every other
// format is emulated with integer and shift instructions (unpack, round, clamp, pack), taken
// as 8. Override with PathParams::sm_ops_per_value (`vapr sim --sm-ops-per-value`).
double default_sm_ops_per_value(const core::FpFormat& f) {
  const bool native = (f.exp_bits == 5 && f.man_bits == 10) || (f.exp_bits == 8 && f.man_bits == 7) ||
                      (f.exp_bits == 4 && f.man_bits == 3 && f.specials == core::Specials::kNanOnly) ||
                      (f.exp_bits == 5 && f.man_bits == 2 && f.specials == core::Specials::kIeee);
  if (f.exp_bits == 8 && f.man_bits == 23) return 0;  // FP32: nothing to convert
  return native ? 1.0 : 8.0;
}

}  // namespace detail

void validate(const SimConfig& c) {
  const core::FpFormat f = core::parse_format(c.converter.format);
  detail::rtl_format_index(f);
  const auto regs = available_pipe_regs();
  if (std::find(regs.begin(), regs.end(), c.converter.pipe_regs) == regs.end()) {
    std::string list;
    for (int r : regs) list += (list.empty() ? "" : ", ") + std::to_string(r);
    throw ConfigError(
        fmt::format("pipe-regs {}: the slice is built with NumPipeRegs in {{{}}} "
                    "(VAPR_SIM_PIPE_REGS in sim/CMakeLists.txt)",
                    c.converter.pipe_regs, list));
  }
  auto positive = [](const char* what, double v, double max) {
    if (!(v > 0) || v > max) throw ConfigError(fmt::format("{} {}: expected 1..{}", what, v, max));
  };
  positive("lanes", c.converter.lanes_per_cycle, 256);
  positive("units", c.converter.units_per_sm, 64);
  positive("elements", double(c.stream.elements), double(uint64_t(1) << 30));
  positive("loads-in-flight", c.stream.loads_in_flight, 64);
  if (c.stream.warps < 0 || c.stream.warps > 1024)
    throw ConfigError(fmt::format("warps {}: expected 0 (device maximum) or 1..1024", c.stream.warps));
  positive("sm clock (MHz)", c.path.sm_clock_mhz, 1e5);
  positive("DRAM bytes per cycle", c.path.dram_bytes_per_cycle, 1e4);
  positive("L2 bytes per cycle", c.path.l2_bytes_per_cycle, 1e4);
  positive("LSU lanes", c.path.lsu_lanes, 1024);
  positive("issue width", c.path.issue_width, 64);
}

nlohmann::json to_json(const SimConfig& c) {
  const core::FpFormat f = core::parse_format(c.converter.format);
  return {
      {"device", c.device},
      {"placement", to_string(c.placement)},
      {"converter",
       {{"format", core::format_name(f)},
        {"lanes_per_cycle", c.converter.lanes_per_cycle},
        {"pipe_regs", c.converter.pipe_regs},
        {"units_per_sm", c.converter.units_per_sm}}},
      {"stream",
       {{"elements", c.stream.elements},
        {"direction", to_string(c.stream.direction)},
        {"pattern", "sequential"},
        {"warps", c.stream.warps},
        {"loads_in_flight", c.stream.loads_in_flight},
        {"seed", c.stream.seed}}},
      {"path",
       {{"sm_clock_mhz", c.path.sm_clock_mhz},
        {"dram_bytes_per_cycle", c.path.dram_bytes_per_cycle},
        {"l2_bytes_per_cycle", c.path.l2_bytes_per_cycle},
        {"l2_latency_cycles", c.path.l2_latency_cycles},
        {"dram_latency_cycles", c.path.dram_latency_cycles},
        {"lsu_lanes", c.path.lsu_lanes},
        {"issue_width", c.path.issue_width},
        {"max_warps", c.path.max_warps},
        {"lsu_queue_depth", c.path.lsu_queue_depth},
        {"max_outstanding_sectors", c.path.max_outstanding_sectors},
        {"l2_resident", c.path.l2_resident},
        {"sm_ops_per_value", c.path.sm_ops_per_value}}},
  };
}

nlohmann::json to_json(const UnitTiming& u) {
  return {{"values_per_word", u.values_per_word},
          {"slices", u.slices},
          {"lanes", u.lanes},
          {"latency_cycles", u.latency_cycles},
          {"values_per_cycle", u.values_per_cycle},
          {"words", u.words},
          {"cycles", u.cycles},
          {"stall_cycles", u.stall_cycles}};
}

UnitTiming unit_from_json(const nlohmann::json& j) {
  UnitTiming u;
  u.values_per_word = j.at("values_per_word");
  u.slices = j.at("slices");
  u.lanes = j.at("lanes");
  u.latency_cycles = j.at("latency_cycles");
  u.values_per_cycle = j.at("values_per_cycle");
  u.words = j.at("words");
  u.cycles = j.at("cycles");
  u.stall_cycles = j.at("stall_cycles");
  return u;
}

nlohmann::json to_json(const PhaseResult& p) {
  return {{"direction", p.direction},
          {"cycles", p.cycles},
          {"values_per_cycle", p.values_per_cycle},
          {"dram_bytes", p.dram_bytes},
          {"l2_bytes", p.l2_bytes},
          {"fp32_bytes", p.fp32_bytes},
          {"bytes_vs_fp32", p.bytes_vs_fp32},
          {"mem_instructions", p.mem_instructions},
          {"cvt_instructions", p.cvt_instructions},
          {"issue_stall_cycles", p.issue_stall_cycles},
          {"converter_stall_cycles", p.converter_stall_cycles},
          {"converter_busy_cycles", p.converter_busy_cycles},
          {"converter_latency_min", p.converter_latency_min},
          {"converter_latency_max", p.converter_latency_max},
          {"mean_load_latency_cycles", p.mean_load_latency_cycles}};
}

static PhaseResult phase_from_json(const nlohmann::json& j) {
  PhaseResult p;
  p.direction = j.at("direction");
  p.cycles = j.at("cycles");
  p.values_per_cycle = j.at("values_per_cycle");
  p.dram_bytes = j.at("dram_bytes");
  p.l2_bytes = j.at("l2_bytes");
  p.fp32_bytes = j.at("fp32_bytes");
  p.bytes_vs_fp32 = j.at("bytes_vs_fp32");
  p.mem_instructions = j.at("mem_instructions");
  p.cvt_instructions = j.at("cvt_instructions");
  p.issue_stall_cycles = j.at("issue_stall_cycles");
  p.converter_stall_cycles = j.at("converter_stall_cycles");
  p.converter_busy_cycles = j.at("converter_busy_cycles");
  p.converter_latency_min = j.at("converter_latency_min");
  p.converter_latency_max = j.at("converter_latency_max");
  p.mean_load_latency_cycles = j.at("mean_load_latency_cycles");
  return p;
}

nlohmann::json to_json(const SimResult& r) {
  nlohmann::json phases = nlohmann::json::array();
  for (const PhaseResult& p : r.phases) phases.push_back(to_json(p));
  return {{"config", to_json(r.config)},
          {"format", r.format_name},
          {"width_bits", r.width_bits},
          {"unit", to_json(r.unit)},
          {"phases", phases},
          {"values_checked", r.values_checked},
          {"mismatches", r.mismatches},
          {"simulated_cycles", r.simulated_cycles},
          {"wall_seconds", r.wall_seconds},
          {"cycles_per_second", r.cycles_per_second},
          {"values_per_second", r.values_per_second}};
}

std::string result_json(const SimResult& r) { return to_json(r).dump(1); }

SimResult result_from_json(const nlohmann::json& j, const SimConfig& config) {
  SimResult r;
  r.config = config;
  r.format_name = j.at("format");
  r.width_bits = j.at("width_bits");
  r.unit = unit_from_json(j.at("unit"));
  for (const auto& p : j.at("phases")) r.phases.push_back(phase_from_json(p));
  r.values_checked = j.at("values_checked");
  r.mismatches = j.at("mismatches");
  r.simulated_cycles = j.at("simulated_cycles");
  r.wall_seconds = j.at("wall_seconds");
  r.cycles_per_second = j.at("cycles_per_second");
  r.values_per_second = j.at("values_per_second");
  return r;
}

}  // namespace vapr::sim
