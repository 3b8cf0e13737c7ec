// The converter-cost share report (share_report.h): reads the committed power and area
// figures, multiplies them by the converters an SM needs, and sets them against each device's
// die and power budget. The rules are in share_report.h and printed in the report.
#include "vapr/synth/share_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>

#include "tool_io.h"
#include "vapr/core/atomic_file.h"
#include "vapr/core/converter_path.h"
#include "vapr/core/document.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/core/json_fields.h"
#include "vapr/core/plot.h"
#include "vapr/core/provenance.h"
#include "vapr/synth/sweep.h"

namespace vapr::synth {
namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

// The clock OpenSTA's power points were taken at for the dynamic energy per value (any of the
// three gives the same energy: the activity is per cycle, so dynamic power scales with it).
constexpr double kEnergyClockGhz = kClockTargets.back().ghz;
constexpr const char* kStimulus = "tensors";

const PowerPoint* find_point(const ShareInputs& in, const std::string& lib, const char* unit,
                             const std::string& format) {
  for (const PowerPoint& p : in.power)
    if (p.library == lib && p.unit == unit && p.format == format && p.stimulus == kStimulus &&
        p.clock_ghz == kEnergyClockGhz)
      return &p;
  return nullptr;
}

/// Dynamic energy per converted value, J (one value a cycle at the point's clock).
double dynamic_joules(const PowerPoint& p) { return p.power.dynamic_w() / (p.clock_ghz * 1e9); }

/// One row: a library's units for one format on one device.
struct Row {
  std::string device, library, format;
  int width = 0, lanes = 0;
  double area_sm_um2 = 0, store_w_sm = 0, load_w_sm = 0;
  std::optional<double> die_mm2, die_share, store_w_die, board_share;
  double load_w_die = 0;
  // The pipelined units at the device's clock, when the depth table has both directions.
  std::optional<int> encode_regs, decode_regs;
  std::optional<double> pipelined_sm_um2, pipelined_die_share;
};

std::string canonical(const std::string& format) { return core::format_name(core::parse_format(format)); }

// The cheapest netlist of `lib`'s `format` in one direction whose period fits `period_ps`.
const PipelinedNetlist* cheapest_pipelined(const ShareInputs& in, const std::string& lib, const std::string& format,
                                           bool decode, double period_ps) {
  const PipelinedNetlist* best = nullptr;
  const std::string name = canonical(format);
  for (const PipelinedNetlist& n : in.pipelined)
    if (n.library == lib && n.format == name && n.decode == decode && n.min_period_ps <= period_ps &&
        (!best || n.registers < best->registers || (n.registers == best->registers && n.area_um2 < best->area_um2)))
      best = &n;
  return best;
}

std::string opt(const std::optional<double>& v, const char* spec = "{:.3g}") {
  return v ? fmt::format(fmt::runtime(spec), *v) : std::string("-");
}
std::string pct(const std::optional<double>& v) { return v ? fmt::format("{:.3g}%", 100 * *v) : std::string("-"); }
json jopt(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

Row make_row(const ShareInputs& in, const ShareDevice& d, const ShareUnit& u, const std::string& lib,
             const PowerPoint& enc, const PowerPoint& dec) {
  Row r;
  r.device = d.name;
  r.library = lib;
  r.format = u.format;
  r.width = core::parse_format(u.format).width();
  r.lanes = u.lanes;
  const double hz = d.sm_clock_ghz * 1e9;
  const double leakage = u.lanes * (enc.power.leakage_w + dec.power.leakage_w);
  r.area_sm_um2 = u.lanes * (enc.area_um2 + dec.area_um2);
  r.store_w_sm = u.store_values_per_cycle * hz * dynamic_joules(enc) + leakage;
  r.load_w_sm = u.load_values_per_cycle * hz * dynamic_joules(dec) + leakage;
  if (d.die_sms) r.die_mm2 = r.area_sm_um2 * *d.die_sms * 1e-6;
  if (r.die_mm2 && d.die_area_mm2) r.die_share = *r.die_mm2 / *d.die_area_mm2;
  r.store_w_die = r.store_w_sm * d.sms;
  r.load_w_die = r.load_w_sm * d.sms;
  if (d.board_power_w) r.board_share = *r.store_w_die / *d.board_power_w;
  const double period_ps = 1000 / d.sm_clock_ghz;
  const PipelinedNetlist* pe = cheapest_pipelined(in, lib, u.format, false, period_ps);
  const PipelinedNetlist* pd = cheapest_pipelined(in, lib, u.format, true, period_ps);
  if (pe && pd) {
    r.encode_regs = pe->registers;
    r.decode_regs = pd->registers;
    r.pipelined_sm_um2 = u.lanes * (pe->area_um2 + pd->area_um2);
    if (d.die_sms && d.die_area_mm2) r.pipelined_die_share = *r.pipelined_sm_um2 * *d.die_sms * 1e-6 / *d.die_area_mm2;
  }
  return r;
}

// One device's block converters: enough quantiser/dequantiser pairs per SM for 32 values a
// cycle each way (one OCP MX pair, two NVFP4 pairs), beside 32 plain element converters.
struct BlockRow {
  std::string device;
  const BlockUnitCost* cost = nullptr;
  int pairs_per_sm = 1;
  double bits_per_value = 0;  ///< element bits + the 8-bit scale over the block (NVFP4's tensor scale left out)
  double area_sm_um2 = 0, plain_sm_um2 = 0;
  std::optional<double> store_w_sm, store_w_die, load_w_die;  ///< none where the energy was not measured
  std::optional<double> die_mm2, die_share, board_share;
};

BlockRow make_block_row(const ShareDevice& d, const BlockUnitCost& b) {
  BlockRow r;
  r.device = d.name;
  r.cost = &b;
  r.pairs_per_sm = core::kConverterValuesPerSmCycle / b.values_per_cycle;
  r.bits_per_value = core::parse_format(b.element).width() + 8.0 / b.values_per_cycle;
  r.area_sm_um2 = r.pairs_per_sm * (b.quant_um2 + b.dequant_um2);
  r.plain_sm_um2 = r.pairs_per_sm * (b.plain_encoders_um2 + b.plain_decoders_um2);
  const double values_per_s = core::kConverterValuesPerSmCycle * d.sm_clock_ghz * 1e9;
  if (b.quant_pj_per_value) {
    r.store_w_sm = values_per_s * *b.quant_pj_per_value * 1e-12;
    r.store_w_die = *r.store_w_sm * d.sms;
  }
  if (b.dequant_pj_per_value) r.load_w_die = values_per_s * *b.dequant_pj_per_value * 1e-12 * d.sms;
  if (d.die_sms) r.die_mm2 = r.area_sm_um2 * *d.die_sms * 1e-6;
  if (r.die_mm2 && d.die_area_mm2) r.die_share = *r.die_mm2 / *d.die_area_mm2;
  if (d.board_power_w && r.store_w_die) r.board_share = *r.store_w_die / *d.board_power_w;
  return r;
}

}  // namespace

std::vector<PowerPoint> read_power_points(const fs::path& file, std::string* provenance) {
  const nlohmann::json j = read_json_file(file);
  const JsonFields r(file.string());
  const std::string schema = r.string(j, "", "schema");
  if (schema != "vapr.power/1") r.fail("/schema", fmt::format("'{}' (expected 'vapr.power/1')", schema));
  if (provenance) {
    const nlohmann::json& p = r.member(j, "", "provenance");
    *provenance = fmt::format("`{}` (revision {}, {})", r.string(p, "/provenance", "command"),
                              r.string(p, "/provenance", "revision"), r.string(p, "/provenance", "time"));
  }
  const nlohmann::json& points = r.member(j, "", "points");
  if (!points.is_array()) r.fail("/points", "expected an array");
  std::vector<PowerPoint> out;
  for (size_t i = 0; i < points.size(); ++i) {
    const std::string at = fmt::format("/points/{}", i);
    const nlohmann::json& p = points[i];
    PowerPoint q;
    q.library = r.string(p, at, "library");
    q.unit = r.string(p, at, "unit");
    q.format = r.string(p, at, "format");
    q.stimulus = r.string(p, at, "stimulus");
    q.clock_ghz = r.number(p, at, "clock_ghz", 0);
    q.area_um2 = r.number(p, at, "area_um2", 0);
    q.power.internal_w = r.number(p, at, "internal_w", 0);
    q.power.switching_w = r.number(p, at, "switching_w", 0);
    q.power.leakage_w = r.number(p, at, "leakage_w", 0);
    q.power.total_w = r.number(p, at, "total_w", 0);
    q.power.clock_ghz = q.clock_ghz;
    if (q.clock_ghz <= 0) r.fail(at + "/clock_ghz", "expected a positive clock");
    out.push_back(std::move(q));
  }
  return out;
}

std::vector<PipelinedNetlist> read_pipelined_netlists(const fs::path& file) {
  const nlohmann::json j = read_json_file(file);
  const JsonFields r(file.string());
  std::vector<PipelinedNetlist> out;
  if (!j.contains("pipeline_depth")) return out;
  const nlohmann::json& rows = j.at("pipeline_depth");
  if (!rows.is_array()) r.fail("/pipeline_depth", "expected an array");
  for (size_t i = 0; i < rows.size(); ++i) {
    const std::string at = fmt::format("/pipeline_depth/{}", i);
    const nlohmann::json& row = rows[i];
    if (r.string(row, at, "unit") != "pipe" || !row.contains("measured_registers") ||
        row.at("measured_registers").is_null())
      continue;
    const nlohmann::json& netlist = r.member(row, at, "netlist");
    // "e4m3fn FP32->FPn" / "e4m3fn FPn->FP32"
    const std::string name = r.string(row, at, "format");
    const auto space = name.find(' ');
    const std::string direction = space == std::string::npos ? "" : name.substr(space + 1);
    if (direction != "FP32->FPn" && direction != "FPn->FP32")
      r.fail(at + "/format", fmt::format("'{}' (expected '<format> FP32->FPn' or '<format> FPn->FP32')", name));
    PipelinedNetlist n;
    n.library = r.string(row, at, "library");
    n.format = canonical(name.substr(0, space));
    n.decode = direction == "FPn->FP32";
    n.registers = static_cast<int>(r.number(netlist, at + "/netlist", "pipe_regs", 0));
    n.area_um2 = r.number(netlist, at + "/netlist", "area_um2", 0);
    n.min_period_ps = r.number(netlist, at + "/netlist", "sta_min_period_ps", 0);
    out.push_back(std::move(n));
  }
  return out;
}

std::vector<BlockUnitCost> read_block_unit_costs(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw ConfigError(fmt::format("{}: cannot be read", file.string()));
  const auto split = [](const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    return cells;
  };
  std::string line;
  if (!std::getline(in, line)) throw ConfigError(fmt::format("{}: empty, expected a header line", file.string()));
  const std::vector<std::string> header = split(line);
  const auto column = [&](const char* name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw ConfigError(fmt::format("{}: line 1: no column '{}'", file.string(), name));
    return static_cast<size_t>(it - header.begin());
  };
  const size_t c_format = column("format"), c_direction = column("direction"), c_area = column("block_area_um2"),
               c_sta = column("block_sta_ps"), c_element = column("element"), c_pj = column("block_pj_per_value"),
               c_plain = column("plain_area_um2"), c_values = column("values_per_cycle");
  std::vector<BlockUnitCost> out;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = split(line);
    if (cells.size() != header.size())
      throw ConfigError(fmt::format("{}: line {}: {} cells where the header has {}", file.string(), number,
                                    cells.size(), header.size()));
    const auto value = [&](size_t c) {
      char* end = nullptr;
      const double v = std::strtod(cells[c].c_str(), &end);
      if (cells[c].empty() || *end != '\0' || !std::isfinite(v) || v < 0)
        throw ConfigError(fmt::format("{}: line {}: column '{}': '{}' is not a non-negative number", file.string(),
                                      number, header[c], cells[c]));
      return v;
    };
    const std::string& direction = cells[c_direction];
    if (direction != "quant" && direction != "dequant")
      throw ConfigError(fmt::format("{}: line {}: column 'direction': '{}' (expected quant or dequant)", file.string(),
                                    number, direction));
    auto it = std::find_if(out.begin(), out.end(), [&](const BlockUnitCost& b) { return b.format == cells[c_format]; });
    const double values_per_cycle = value(c_values);
    if (values_per_cycle < 1 || values_per_cycle > core::kConverterValuesPerSmCycle ||
        core::kConverterValuesPerSmCycle % static_cast<int>(values_per_cycle) != 0 ||
        values_per_cycle != std::floor(values_per_cycle))
      throw ConfigError(fmt::format("{}: line {}: column 'values_per_cycle': {} does not divide {}", file.string(),
                                    number, cells[c_values], core::kConverterValuesPerSmCycle));
    if (it == out.end()) {
      out.push_back({});
      it = out.end() - 1;
      it->format = cells[c_format];
      it->element = cells[c_element];
      it->values_per_cycle = static_cast<int>(values_per_cycle);
    } else if (it->values_per_cycle != static_cast<int>(values_per_cycle)) {
      throw ConfigError(fmt::format("{}: line {}: {} converts {} values a cycle one way and {} the other",
                                    file.string(), number, it->format, it->values_per_cycle, cells[c_values]));
    }
    (direction == "quant" ? it->quant_um2 : it->dequant_um2) = value(c_area);
    (direction == "quant" ? it->quant_sta_ps : it->dequant_sta_ps) = value(c_sta);
    // An empty energy cell: not measured (block_units.sh says why in its Markdown).
    if (!cells[c_pj].empty()) (direction == "quant" ? it->quant_pj_per_value : it->dequant_pj_per_value) = value(c_pj);
    (direction == "quant" ? it->plain_encoders_um2 : it->plain_decoders_um2) = value(c_plain);
  }
  for (const BlockUnitCost& b : out)
    if (b.quant_um2 <= 0 || b.dequant_um2 <= 0)
      throw ConfigError(
          fmt::format("{}: {} lacks its {} row", file.string(), b.format, b.quant_um2 <= 0 ? "quant" : "dequant"));
  return out;
}

std::optional<double> read_configurable_area(const fs::path& file) {
  const nlohmann::json j = read_json_file(file);
  if (!j.contains("configurable_vs_fixed")) return std::nullopt;
  return JsonFields(file.string())
      .number(j.at("configurable_vs_fixed"), "/configurable_vs_fixed", "configurable_um2", 0);
}

void write_share_report(const ShareInputs& in, const fs::path& dir, const fs::path& plot_dir,
                        const std::string& gnuplot) {
  std::vector<std::string> libraries;
  for (const PowerPoint& p : in.power)
    if (std::find(libraries.begin(), libraries.end(), p.library) == libraries.end()) libraries.push_back(p.library);
  if (libraries.empty()) throw ConfigError(fmt::format("{}: no power points", in.power_file));

  std::vector<Row> rows;
  for (const ShareDevice& d : in.devices) {
    if (d.sm_clock_ghz <= 0 || d.sms <= 0) throw ConfigError(fmt::format("{}: no SM clock or SM count", d.file));
    for (const std::string& lib : libraries)
      for (const ShareUnit& u : in.units) {
        const PowerPoint* enc = find_point(in, lib, "encode", u.format);
        const PowerPoint* dec = find_point(in, lib, "decode", u.format);
        if (!enc || !dec)
          throw ConfigError(fmt::format("{}: no {} encode and decode power of {} at {} GHz ({} stimulus)",
                                        in.power_file, lib, u.format, kEnergyClockGhz, kStimulus));
        rows.push_back(make_row(in, d, u, lib, *enc, *dec));
      }
  }
  std::vector<BlockRow> block_rows;
  for (const ShareDevice& d : in.devices)
    for (const BlockUnitCost& b : in.blocks) block_rows.push_back(make_block_row(d, b));
  const int configurable_lanes =
      in.units.empty() ? 0
                       : std::max_element(in.units.begin(), in.units.end(), [](const ShareUnit& a, const ShareUnit& b) {
                           return a.lanes < b.lanes;
                         })->lanes;

  std::string md = fmt::format(
      "# What the converters cost an SM, a die and a power budget\n\n"
      "Generated by `{}` ({}, {}). Nothing is typed in: each figure below is arithmetic on\n\n"
      "- power and area of the unpipelined fixed encoders and decoders: `{}`, from {} (OpenSTA `report_power`, "
      "`{}` stimulus, dynamic energy per value taken at {} GHz);\n"
      "- the configurable unit's area (ASAP7): `{}`;\n"
      "- converters per SM and sustained values per cycle: the SystemC model's converter unit at the load/store "
      "path's 32 FP32 values a cycle, `{}` (the unit measured on its own, which does not depend on the device);\n"
      "- die area, SMs and power budget: the device profiles (`gpu_model/devices/*.yaml`, each with its source).\n\n"
      "Rules (stated, not measured):\n\n"
      "- converters per SM = the unit's lanes: one encoder (stores) and one decoder (loads) per lane;\n"
      "- power = sustained values/cycle x SM clock x dynamic energy per value + lanes x leakage; *store* is every "
      "value an encode (the dearer direction), *load* every value a decode; per die = per SM x the SMs in use, all "
      "converting at full rate, a worst case no kernel reaches;\n"
      "- per die area = per SM x the full die's SMs (disabled SMs carry the units too). No vendor publishes an SM's "
      "area; die area / SMs is an upper bound on it (the die also holds L2, memory controllers and I/O), so the "
      "converters' share of one SM is at least their share of the die;\n"
      "- the libraries are not the dies' processes: ASAP7 is a 7 nm predictive kit, Nangate45 a 45 nm open library, "
      "OSU 0.18 um a 180 nm one; each device's process is printed beside it. The shares are an order of magnitude, "
      "not a prediction of any chip;\n"
      "- *pipelined*: the same lanes built from the cheapest retimed `vapr_cast_pipe` netlists of the sweep's depth "
      "table (fewest registers, then least area) whose OpenSTA period fits the device's SM clock, flops and "
      "handshake included; *regs* are their pipeline registers (encoder / decoder). A netlist mapped for a faster "
      "clock than the device's is larger than one mapped for its own, so this is an upper bound; `-` where the table "
      "has no netlist fast enough. The other columns are of the unpipelined netlists.\n",
      in.command, git_revision(), utc_timestamp(), in.power_file, in.power_provenance, kStimulus, kEnergyClockGhz,
      in.area_file, in.timing_file);

  for (const ShareDevice& d : in.devices) {
    md += fmt::format(
        "\n## {} ({})\n\n{} SMs in use of {} on the die, {} GHz; die {}; power budget {}; process: {}.\n\n"
        "| library | format | bits | converters/SM | area/SM um^2 | per die mm^2 | of the die (<= of an SM) | "
        "store W/SM | store W die | of the power budget | load W die | pipelined area/SM um^2 | regs | "
        "pipelined of the die |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        d.description, d.name, d.sms, d.die_sms ? std::to_string(*d.die_sms) : "?", d.sm_clock_ghz,
        d.die_area_mm2 ? fmt::format("{} mm^2", *d.die_area_mm2) : "area not published",
        d.board_power_w ? fmt::format("{} W", *d.board_power_w) : "not given",
        d.process.empty() ? "not given" : d.process);
    for (const Row& r : rows)
      if (r.device == d.name)
        md += fmt::format(
            "| {} | {} | {} | {} | {:.4g} | {} | {} | {:.3g} | {:.3g} | {} | {:.3g} | {} | {} | {} |\n", r.library,
            r.format, r.width, r.lanes, r.area_sm_um2, opt(r.die_mm2), pct(r.die_share), r.store_w_sm, *r.store_w_die,
            pct(r.board_share), r.load_w_die, opt(r.pipelined_sm_um2, "{:.4g}"),
            r.encode_regs ? fmt::format("{} / {}", *r.encode_regs, *r.decode_regs) : "-", pct(r.pipelined_die_share));
    if (in.configurable_area_um2) {
      const double sm_um2 = configurable_lanes * *in.configurable_area_um2;
      std::optional<double> die_mm2, die_share;
      if (d.die_sms) die_mm2 = sm_um2 * *d.die_sms * 1e-6;
      if (die_mm2 && d.die_area_mm2) die_share = *die_mm2 / *d.die_area_mm2;
      md += fmt::format(
          "| asap7 | vapr_cast_multi (every format, one direction a cycle) | any | {} | {:.4g} | {} | {} | "
          "not measured | | | | | | |\n",
          configurable_lanes, sm_um2, opt(die_mm2), pct(die_share));
    }
    if (!in.blocks.empty()) {
      md += fmt::format(
          "\nBlock converters (ASAP7, unpipelined but for the NVFP4 quantiser's one register, `{}`): per SM, enough "
          "quantisers and dequantisers for 32 values "
          "a cycle each way (*pairs/SM*: one OCP MX pair of 32-value blocks, two NVFP4 pairs of 16-value blocks), "
          "beside the 32 plain element converters the same rate needs; power = 32 values/cycle x SM clock x energy "
          "per value, at full rate (*-*: energy not measured, `block_units.md` says why). *STA* against the {:.0f} "
          "ps period says how far each is from running at this clock (the NVFP4 quantiser's figure is its slower "
          "stage, the scale; no further pipelined block netlist has been built).\n\n"
          "| format | bits/value | pairs/SM | area/SM um^2 | 32 plain converters/SM um^2 | per die mm^2 | of the die | "
          "quant / dequant STA ps | store W/SM | store W die | of the power budget | load W die |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|\n",
          in.blocks_file, 1000 / d.sm_clock_ghz);
      for (const BlockRow& b : block_rows)
        if (b.device == d.name)
          md += fmt::format("| {} | {:.4g} | {} | {:.4g} | {:.4g} | {} | {} | {:.0f} / {:.0f} | {} | {} | {} | {} |\n",
                            b.cost->format, b.bits_per_value, b.pairs_per_sm, b.area_sm_um2, b.plain_sm_um2,
                            opt(b.die_mm2), pct(b.die_share), b.cost->quant_sta_ps, b.cost->dequant_sta_ps,
                            opt(b.store_w_sm), opt(b.store_w_die), pct(b.board_share), opt(b.load_w_die));
    }
  }

  // CSV and JSON carry every row; the plots show ASAP7, the library nearest the dies' nodes.
  std::string csv =
      "device,library,format,width_bits,converters_per_sm,area_per_sm_um2,area_per_die_mm2,"
      "share_of_die,store_w_per_sm,store_w_per_die,share_of_power_budget,"
      "load_w_per_sm,load_w_per_die,pipelined_area_per_sm_um2,encoder_registers,decoder_registers,"
      "pipelined_share_of_die\n";
  auto cnum = [](const std::optional<double>& v) { return v ? fmt::format("{:.6g}", *v) : std::string(); };
  json j;
  j["schema"] = "vapr.converter-share/1";
  j["provenance"] = {
      {"command", in.command}, {"revision", git_revision()}, {"time", utc_timestamp()}, {"machine", cpu_description()}};
  j["inputs"] = {{"power", in.power_file}, {"power_provenance", in.power_provenance},
                 {"area", in.area_file},   {"converter_timing", in.timing_file},
                 {"stimulus", kStimulus},  {"energy_clock_ghz", kEnergyClockGhz}};
  j["devices"] = json::array();
  for (const ShareDevice& d : in.devices)
    j["devices"].push_back({{"name", d.name},
                            {"description", d.description},
                            {"file", d.file},
                            {"sms", d.sms},
                            {"die_sms", d.die_sms ? json(*d.die_sms) : json(nullptr)},
                            {"sm_clock_ghz", d.sm_clock_ghz},
                            {"die_area_mm2", jopt(d.die_area_mm2)},
                            {"board_power_w", jopt(d.board_power_w)},
                            {"process", d.process}});
  j["units"] = json::array();
  for (const ShareUnit& u : in.units)
    j["units"].push_back({{"format", u.format},
                          {"lanes", u.lanes},
                          {"store_values_per_cycle", u.store_values_per_cycle},
                          {"load_values_per_cycle", u.load_values_per_cycle}});
  j["rows"] = json::array();
  for (const Row& r : rows) {
    auto cint = [](const std::optional<int>& v) { return v ? std::to_string(*v) : std::string(); };
    csv += fmt::format("{},{},{},{},{},{:.6g},{},{},{:.6g},{:.6g},{},{:.6g},{:.6g},{},{},{},{}\n", r.device, r.library,
                       r.format, r.width, r.lanes, r.area_sm_um2, cnum(r.die_mm2), cnum(r.die_share), r.store_w_sm,
                       *r.store_w_die, cnum(r.board_share), r.load_w_sm, r.load_w_die, cnum(r.pipelined_sm_um2),
                       cint(r.encode_regs), cint(r.decode_regs), cnum(r.pipelined_die_share));
    j["rows"].push_back({{"device", r.device},
                         {"library", r.library},
                         {"format", r.format},
                         {"width_bits", r.width},
                         {"converters_per_sm", r.lanes},
                         {"area_per_sm_um2", r.area_sm_um2},
                         {"area_per_die_mm2", jopt(r.die_mm2)},
                         {"share_of_die", jopt(r.die_share)},
                         {"store_w_per_sm", r.store_w_sm},
                         {"store_w_per_die", *r.store_w_die},
                         {"share_of_power_budget", jopt(r.board_share)},
                         {"load_w_per_sm", r.load_w_sm},
                         {"load_w_per_die", r.load_w_die},
                         {"pipelined_area_per_sm_um2", jopt(r.pipelined_sm_um2)},
                         {"encoder_registers", r.encode_regs ? json(*r.encode_regs) : json(nullptr)},
                         {"decoder_registers", r.decode_regs ? json(*r.decode_regs) : json(nullptr)},
                         {"pipelined_share_of_die", jopt(r.pipelined_die_share)}});
  }
  std::string blocks_csv =
      "device,format,element,bits_per_value,pairs_per_sm,area_per_sm_um2,plain_32_per_sm_um2,area_per_die_mm2,"
      "share_of_die,quant_sta_ps,dequant_sta_ps,store_w_per_sm,store_w_per_die,share_of_power_budget,load_w_per_die\n";
  if (!in.blocks.empty()) j["blocks"] = {{"file", in.blocks_file}, {"rows", json::array()}};
  for (const BlockRow& b : block_rows) {
    blocks_csv +=
        fmt::format("{},{},{},{:.6g},{},{:.6g},{:.6g},{},{},{:.6g},{:.6g},{},{},{},{}\n", b.device, b.cost->format,
                    b.cost->element, b.bits_per_value, b.pairs_per_sm, b.area_sm_um2, b.plain_sm_um2, cnum(b.die_mm2),
                    cnum(b.die_share), b.cost->quant_sta_ps, b.cost->dequant_sta_ps, cnum(b.store_w_sm),
                    cnum(b.store_w_die), cnum(b.board_share), cnum(b.load_w_die));
    j["blocks"]["rows"].push_back({{"device", b.device},
                                   {"format", b.cost->format},
                                   {"element", b.cost->element},
                                   {"bits_per_value", b.bits_per_value},
                                   {"pairs_per_sm", b.pairs_per_sm},
                                   {"area_per_sm_um2", b.area_sm_um2},
                                   {"plain_32_per_sm_um2", b.plain_sm_um2},
                                   {"area_per_die_mm2", jopt(b.die_mm2)},
                                   {"share_of_die", jopt(b.die_share)},
                                   {"quant_sta_ps", b.cost->quant_sta_ps},
                                   {"dequant_sta_ps", b.cost->dequant_sta_ps},
                                   {"store_w_per_sm", jopt(b.store_w_sm)},
                                   {"store_w_per_die", jopt(b.store_w_die)},
                                   {"share_of_power_budget", jopt(b.board_share)},
                                   {"load_w_per_die", jopt(b.load_w_die)}});
  }
  if (in.configurable_area_um2)
    j["configurable"] = {{"area_um2", *in.configurable_area_um2},
                         {"converters_per_sm", configurable_lanes},
                         {"area_per_sm_um2", configurable_lanes * *in.configurable_area_um2},
                         {"power", nullptr}};

  // Plots: share of the die (area) and of the power budget (store) against format width, ASAP7.
  fs::create_directories(plot_dir);
  std::vector<const ShareDevice*> with_die, with_budget;
  for (const ShareDevice& d : in.devices) {
    if (d.die_area_mm2 && d.die_sms) with_die.push_back(&d);
    if (d.board_power_w) with_budget.push_back(&d);
  }
  auto data = [&](const std::vector<const ShareDevice*>& devices, bool area) {
    std::string dat = "# format(bits)";
    for (const ShareDevice* d : devices) dat += " " + d->name;
    if (area && in.configurable_area_um2)
      for (const ShareDevice* d : devices) dat += " " + d->name + "_configurable";
    dat += "\n";
    for (const ShareUnit& u : in.units) {
      dat += fmt::format("\"{} ({})\"", u.format, core::parse_format(u.format).width());
      for (const ShareDevice* d : devices)
        for (const Row& r : rows)
          if (r.device == d->name && r.library == "asap7" && r.format == u.format)
            dat += fmt::format(" {:.6g}", 100 * (area ? *r.die_share : *r.board_share));
      if (area && in.configurable_area_um2)
        for (const ShareDevice* d : devices)
          dat += fmt::format(
              " {:.6g}", 100 * configurable_lanes * *in.configurable_area_um2 * *d->die_sms * 1e-6 / *d->die_area_mm2);
      dat += "\n";
    }
    return dat;
  };
  auto plot = [&](const std::string& name, const std::vector<const ShareDevice*>& devices, bool area,
                  const std::string& title, const std::string& ylabel) {
    if (devices.empty() ||
        std::none_of(libraries.begin(), libraries.end(), [](const std::string& l) { return l == "asap7"; }))
      return std::string();
    write_file_atomically(plot_dir / (name + ".dat"), data(devices, area));
    std::string script = fmt::format(
        "set terminal svg size 900,520 dynamic font 'sans,11'\n{3}set title '{1}'\n"
        "set termoption noenhanced\nset ylabel '{2}'\nset xlabel 'format (bits)'\nset logscale y\nset grid\nset key "
        "outside right\n"
        "set xtics rotate by -30\nplot ",
        name, title, ylabel, vapr::gnuplot_output(name + ".svg"));
    int column = 2;
    for (const ShareDevice* d : devices)
      script += fmt::format("'{}.dat' using 0:{}:xtic(1) with linespoints title '{}', ", name, column++, d->name);
    if (area && in.configurable_area_um2)
      for (const ShareDevice* d : devices)
        script +=
            fmt::format("'{}.dat' using 0:{} with lines dashtype 2 title '{} configurable', ", name, column++, d->name);
    script.resize(script.size() - 2);
    script += "\n";
    return detail::run_gnuplot(plot_dir, gnuplot, name, script) ? name + ".svg"
                                                                : name + ".svg (gnuplot failed, see its .gnuplot.log)";
  };
  const std::string area_svg =
      plot("share_area_vs_width", with_die, true, "ASAP7 converters (encoder + decoder per lane) as a share of the die",
           "% of die area");
  const std::string power_svg =
      plot("share_power_vs_width", with_budget, false,
           "ASAP7 encoders at full store rate as a share of the power budget", "% of board / module power");
  md += fmt::format(
      "\nPlots (ASAP7): {}, {} in `{}`. Every row, Nangate45 and OSU 0.18 um included: `share.csv`, "
      "`share.json`{}.\n",
      area_svg.empty() ? "-" : area_svg, power_svg.empty() ? "-" : power_svg, plot_dir.filename().string(),
      in.blocks.empty() ? "" : "; the block converters: `share_blocks.csv`");
  fs::create_directories(dir);
  std::vector<std::pair<fs::path, std::string>> files = {
      {dir / "share.md", md}, {dir / "share.csv", csv}, {dir / "share.json", j.dump(1) + "\n"}};
  if (!in.blocks.empty()) files.emplace_back(dir / "share_blocks.csv", blocks_csv);
  write_files_atomically(files);
}

}  // namespace vapr::synth
