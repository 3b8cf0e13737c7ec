// OpenSTA report_power with measured input activity; see vapr/synth/power.h.
#include "vapr/synth/power.h"

#include <fmt/format.h>

#include <bit>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>

#include "tool_io.h"
#include "vapr/core/atomic_file.h"
#include "vapr/core/block_convert.h"
#include "vapr/core/convert.h"
#include "vapr/core/document.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/core/provenance.h"
#include "vapr/synth/sweep.h"
#include "vapr/synth/unit.h"

namespace vapr::synth {
namespace fs = std::filesystem;
using namespace detail;

std::vector<BitActivity> bit_activity(const std::vector<uint32_t>& words, int bits) {
  if (bits < 1 || bits > 32) throw ConfigError(fmt::format("bit_activity: {} bits, expected 1..32", bits));
  if (words.size() < 2) throw ConfigError("bit_activity: a stimulus needs at least two values");
  std::vector<BitActivity> out(static_cast<size_t>(bits));
  for (int b = 0; b < bits; ++b) {
    uint64_t toggles = 0, ones = 0;
    for (size_t i = 0; i < words.size(); ++i) {
      const uint32_t bit = (words[i] >> b) & 1u;
      ones += bit;
      if (i > 0 && bit != ((words[i - 1] >> b) & 1u)) ++toggles;
    }
    out[static_cast<size_t>(b)] = {static_cast<double>(toggles) / static_cast<double>(words.size() - 1),
                                   static_cast<double>(ones) / static_cast<double>(words.size())};
  }
  return out;
}

std::vector<uint32_t> codes_of(const std::vector<uint32_t>& words, const core::FpFormat& format) {
  std::vector<uint32_t> out;
  out.reserve(words.size());
  for (const uint32_t w : words) out.push_back(core::encode(std::bit_cast<float>(w), format));
  return out;
}

std::vector<BitActivity> lane_activity(const std::vector<uint32_t>& words, int lanes, int bits) {
  if (lanes < 1 || bits < 1 || bits > 32)
    throw ConfigError(fmt::format("lane_activity: {} lanes of {} bits", lanes, bits));
  const size_t cycles = words.size() / static_cast<size_t>(lanes);
  if (cycles < 2)
    throw ConfigError(
        fmt::format("lane_activity: {} words fill fewer than two cycles of {} lanes", words.size(), lanes));
  std::vector<BitActivity> out;
  out.reserve(static_cast<size_t>(lanes) * bits);
  std::vector<uint32_t> lane_words(cycles);
  for (int lane = 0; lane < lanes; ++lane) {
    for (size_t c = 0; c < cycles; ++c) lane_words[c] = words[c * lanes + lane];
    const std::vector<BitActivity> a = bit_activity(lane_words, bits);
    out.insert(out.end(), a.begin(), a.end());
  }
  return out;
}

double UnitInput::mean_data_activity() const {
  double sum = 0;
  size_t n = 0;
  for (const PortActivity& p : ports)
    if (p.bus)
      for (const BitActivity& a : p.activity) sum += a.activity, ++n;
  return n ? sum / static_cast<double>(n) : 0.0;
}

UnitInput unit_input(UnitKind kind, const core::FpFormat& format, const std::vector<uint32_t>& words) {
  if (kind == UnitKind::kEncode) return {{{"fp32_i", bit_activity(words, 32)}}, 1};
  if (kind == UnitKind::kDecode) return {{{"code_i", bit_activity(codes_of(words, format), format.width())}}, 1};
  if (is_block_unit(kind)) {
    const std::vector<PortActivity> stream = {{"in_valid_i", {{0.0, 1.0}}, false},
                                              {"out_ready_i", {{0.0, 1.0}}, false},
                                              {"rst_ni", {{0.0, 1.0}}, false},
                                              {"flush_i", {{0.0, 0.0}}, false}};
    const int block = values_per_cycle(kind);
    UnitInput in{stream, block};
    if (kind == UnitKind::kNvfp4Quant || kind == UnitKind::kNvfp4Dequant) {
      // One tensor: its scale is a constant register for the whole stimulus.
      std::vector<float> values(words.size());
      for (size_t i = 0; i < words.size(); ++i) values[i] = std::bit_cast<float>(words[i]);
      const float tensor_scale = core::nvfp4_tensor_scale(values.data(), values.size());
      const std::vector<uint32_t> scale_words(words.size() / block, std::bit_cast<uint32_t>(tensor_scale));
      in.ports.push_back({"tensor_scale_i", lane_activity(scale_words, 1, 32)});
      if (kind == UnitKind::kNvfp4Quant) {
        in.ports.push_back({"values_i", lane_activity(words, block, 32)});
        return in;
      }
      const size_t blocks = words.size() / block;
      std::vector<uint32_t> codes(blocks * block), scales(blocks);
      for (size_t b = 0; b < blocks; ++b)
        scales[b] = core::nvfp4_encode_block(&values[b * block], block, tensor_scale, &codes[b * block]);
      in.ports.push_back({"codes_i", lane_activity(codes, block, 4)});
      in.ports.push_back({"scale_i", lane_activity(scales, 1, 8)});
      return in;
    }
    if (kind == UnitKind::kBlockQuant) {
      in.ports.push_back({"values_i", lane_activity(words, kSynthBlockSize, 32)});
      return in;
    }
    const size_t blocks = words.size() / kSynthBlockSize;
    std::vector<uint32_t> codes(blocks * kSynthBlockSize), scales(blocks);
    for (size_t b = 0; b < blocks; ++b) {
      float values[kSynthBlockSize];
      for (int i = 0; i < kSynthBlockSize; ++i) values[i] = std::bit_cast<float>(words[b * kSynthBlockSize + i]);
      scales[b] = core::mx_encode_block(values, kSynthBlockSize, format, &codes[b * kSynthBlockSize]);
    }
    in.ports.push_back({"codes_i", lane_activity(codes, kSynthBlockSize, format.width())});
    in.ports.push_back({"scale_i", lane_activity(scales, 1, 8)});
    return in;
  }
  throw ConfigError(fmt::format("power: unit '{}' has no measured stimulus mapping; use encode, decode or a block unit",
                                unit_name(kind)));
}

std::vector<uint32_t> read_stimulus(const fs::path& file) {
  const std::string bytes = vapr::read_text_file(file);
  if (bytes.empty() || bytes.size() % 4 != 0)
    throw ConfigError(
        fmt::format("{}: {} bytes is not a whole number of (non-zero) FP32 words", file.string(), bytes.size()));
  std::vector<uint32_t> words(bytes.size() / 4);
  for (size_t i = 0; i < words.size(); ++i)
    words[i] = static_cast<uint32_t>(static_cast<unsigned char>(bytes[4 * i])) |
               static_cast<uint32_t>(static_cast<unsigned char>(bytes[4 * i + 1])) << 8 |
               static_cast<uint32_t>(static_cast<unsigned char>(bytes[4 * i + 2])) << 16 |
               static_cast<uint32_t>(static_cast<unsigned char>(bytes[4 * i + 3])) << 24;
  return words;
}

std::vector<uint32_t> random_stimulus(size_t count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<uint32_t> words(count);
  for (uint32_t& w : words) w = static_cast<uint32_t>(rng());
  return words;
}

PowerResult parse_power_report(std::string_view text, std::string_view source) {
  static const std::regex total(R"(\nTotal\s+([0-9.eE+-]+)\s+([0-9.eE+-]+)\s+([0-9.eE+-]+)\s+([0-9.eE+-]+))");
  std::match_results<std::string_view::const_iterator> m;
  if (!std::regex_search(text.begin(), text.end(), m, total))
    throw Error(fmt::format("{}: no 'Total' row in OpenSTA's report_power", source));
  PowerResult r;
  r.internal_w = std::stod(m[1].str());
  r.switching_w = std::stod(m[2].str());
  r.leakage_w = std::stod(m[3].str());
  r.total_w = std::stod(m[4].str());
  return r;
}

PowerResult measure_power(const SynthResult& run, const SynthJob& job, const std::string& port,
                          const std::vector<BitActivity>& activity, double clock_ghz, const FlowSettings& settings) {
  return measure_power(run, job, UnitInput{{{port, activity}}, 1}, clock_ghz, settings);
}

PowerResult measure_power(const SynthResult& run, const SynthJob& job, const UnitInput& input, double clock_ghz,
                          const FlowSettings& settings) {
  if (!(clock_ghz > 0) || !std::isfinite(clock_ghz))
    throw ConfigError(fmt::format("power: clock {} GHz, expected a positive finite frequency", clock_ghz));
  const fs::path tcl_template = settings.script_dir / "power.tcl.in";
  std::string lines;
  for (const PortActivity& p : input.ports)
    for (size_t b = 0; b < p.activity.size(); ++b)
      lines += fmt::format("set_power_activity -input_ports [get_ports {}] -activity {} -duty {}\n",
                           p.bus ? fmt::format("{}_{}_", p.port, b) : p.port, num(p.activity[b].activity),
                           num(p.activity[b].duty));
  const CellLibrary& lib = job.library;
  std::string read_libs = "read_liberty " + lib.comb_lib.string();
  if (lib.seq_lib != lib.comb_lib) read_libs += "\nread_liberty " + lib.seq_lib.string();
  const std::string script = fill(read_text(tcl_template),
                                  {{"READ_LIBS", read_libs},
                                   {"TOP", job.top},
                                   {"PERIOD", num(1000.0 / clock_ghz / lib.time_unit_ps)},
                                   {"ACTIVITY", lines}},
                                  tcl_template);
  const std::string hash = fmt::format("{:016x}", fnv1a64(script + sta_version(settings) + run.hash));
  const fs::path cached = run.run_dir / ("power-" + hash + ".json");
  PowerResult r;
  r.clock_ghz = clock_ghz;
  r.values_per_cycle = input.values_per_cycle;
  if (fs::exists(cached)) {
    const nlohmann::json j = nlohmann::json::parse(read_text(cached));
    r.internal_w = j.at("internal_w");
    r.switching_w = j.at("switching_w");
    r.leakage_w = j.at("leakage_w");
    r.total_w = j.at("total_w");
    return r;
  }
  const std::string tcl = "power-" + hash + ".tcl", log = "power-" + hash + ".log";
  write_file_atomically(run.run_dir / tcl, script);
  const std::string cmd = fmt::format("cd {} && timeout {} {} -no_init -no_splash -exit {} > {} 2>&1",
                                      quote(run.run_dir), settings.timeout_s, quote(settings.sta), tcl, log);
  const std::string source = (run.run_dir / log).string();
  if (std::system(cmd.c_str()) != 0)
    throw Error(fmt::format("{}: OpenSTA report_power failed; see {}", job.label, source));
  const std::string text = read_text(run.run_dir / log);
  // A port name that is not in the netlist is only a warning to OpenSTA, and the bit would
  // silently keep activity 0.
  if (text.find("Error") != std::string::npos || text.find("not found") != std::string::npos)
    throw Error(fmt::format("{}: OpenSTA reported an error or an unknown port; see {}", job.label, source));
  const PowerResult parsed = parse_power_report(section(text, "power"), source);
  r.internal_w = parsed.internal_w;
  r.switching_w = parsed.switching_w;
  r.leakage_w = parsed.leakage_w;
  r.total_w = parsed.total_w;
  write_file_atomically(cached, nlohmann::json{{"internal_w", r.internal_w},
                                               {"switching_w", r.switching_w},
                                               {"leakage_w", r.leakage_w},
                                               {"total_w", r.total_w},
                                               {"clock_ghz", clock_ghz}}
                                        .dump(1) +
                                    "\n");
  return r;
}

PowerSweep run_power_sweep(const SweepOptions& options, const std::vector<Stimulus>& stimuli) {
  PowerSweep sweep;
  sweep.yosys_version = yosys_version(options.flow);
  sweep.sta_version = sta_version(options.flow);
  sweep.git_revision = git_revision();
  sweep.timestamp = utc_timestamp();
  sweep.map_target_ps = map_target_ps();
  for (const Stimulus& st : stimuli) sweep.stimuli.push_back({st.name, st.source, {}});
  const std::vector<CellLibrary> libraries = selected_libraries(options);
  for (const CellLibrary& lib : libraries)
    for (const char* name : kRepresentative)
      for (const UnitKind kind : {UnitKind::kEncode, UnitKind::kDecode}) {
        UnitSpec spec;
        spec.kind = kind;
        spec.format = core::parse_format(name);
        const SynthJob job = make_unit_job(spec, lib, sweep.map_target_ps, options.rtl_dir);
        const SynthResult run = run_synthesis(job, options.flow);
        for (const Stimulus& st : stimuli) {
          const UnitInput input = unit_input(kind, spec.format, st.words);
          const double mean = input.mean_data_activity();
          for (const ClockTarget& clock : kClockTargets) {
            PowerPoint p{lib.name,     std::string(unit_name(kind)), name, st.name, clock.ghz,
                         run.area_um2, run.sta_min_period_ps,        mean, {},      run.run_dir.string()};
            p.power = measure_power(run, job, input, clock.ghz, options.flow);
            if (options.progress)
              options.progress(fmt::format("{:<10} {:<7} {:<6} {:<8} {:5.3f} GHz  {:9.4g} W  {:8.4g} pJ/value",
                                           lib.name, p.unit, name, st.name, clock.ghz, p.power.total_w,
                                           p.power.pj_per_value()));
            sweep.points.push_back(std::move(p));
          }
        }
      }
  return sweep;
}

// Converters per SM in the GPU-scale rule: one per load/store lane, as the area table assumes.
constexpr int kLanesPerSm = 32;

namespace {

using json = nlohmann::ordered_json;

// The title, the method and the stimuli.
std::string power_header(const PowerSweep& s) {
  std::string md = fmt::format(
      "# Power and energy of the vapr converter units\n\n"
      "Generated by `{}` (revision {}, {}). Tools: {}; {}. Every figure is OpenSTA's `report_power` on a mapped "
      "netlist; nothing is typed in.\n\n"
      "- Netlists: the unpipelined encoder (FP32 -> code) and decoder (code -> FP32) of each representative format, "
      "mapped with ABC `-D {:.1f}` exactly as `vapr synth --all` maps them (the same cached runs).\n"
      "- Activity: Debian's OpenSTA reads no SAIF or VCD, so each input bit's toggle rate (transitions per clock "
      "period) and duty (share of time at 1) are measured on the stimulus fed one value a cycle and set with "
      "`set_power_activity -input_ports`; OpenSTA propagates them through the netlist (probabilistically: no "
      "glitches, no correlation between nets). Decoders get the stimulus's codes in their format. Inputs without "
      "a measured activity (the encoder's random-bit port, unused by round-to-nearest-even) are held at 0.\n"
      "- Energy per value = total power / clock (one conversion a cycle): its dynamic part does not depend on the "
      "clock in this model, only the leakage share does.\n",
      s.command, s.git_revision, s.timestamp, s.yosys_version, s.sta_version, s.map_target_ps);
  for (const Stimulus& st : s.stimuli) md += fmt::format("- Stimulus `{}`: {}\n", st.name, st.source);
  return md;
}

// Per library: each representative format's encoder and decoder at the fastest clock.
void write_library_tables(const PowerSweep& s, const std::vector<std::string>& libraries, std::string& md) {
  for (const std::string& lib : libraries) {
    md += fmt::format(
        "\n## {}\n\nEnergy per converted value in pJ at {} GHz (dynamic / leakage power in mW / uW "
        "at that clock); mean input toggle rate per bit in brackets.\n\n| unit | format | area um^2 |",
        lib, fmt::format("{}", kClockTargets.back().ghz));
    for (const Stimulus& st : s.stimuli) md += fmt::format(" {} pJ | {} dynamic mW / leakage uW |", st.name, st.name);
    md += "\n|---|---|---|";
    for (size_t i = 0; i < s.stimuli.size(); ++i) md += "---|---|";
    md += "\n";
    for (const char* name : kRepresentative)
      for (const char* unit : {"encode", "decode"}) {
        std::string row;
        for (const Stimulus& st : s.stimuli)
          for (const PowerPoint& p : s.points)
            if (p.library == lib && p.format == name && p.unit == unit && p.stimulus == st.name &&
                p.clock_ghz == kClockTargets.back().ghz) {
              if (row.empty()) row = fmt::format("| {} | {} | {:.3f} |", unit, name, p.area_um2);
              row += fmt::format(" {:.4g} [{:.3f}] | {:.4g} / {:.4g} |", p.power.pj_per_value(), p.mean_input_activity,
                                 p.power.dynamic_w() * 1e3, p.power.leakage_w * 1e6);
            }
        if (!row.empty()) md += row + "\n";
      }
  }
}

// The stated GPU-scale rule applied to the encoders (markdown and the JSON's gpu_scale).
void write_gpu_scale(const PowerSweep& s, const std::vector<std::string>& libraries, std::string& md, json& j) {
  // GPU scale: every load/store lane of an SM converting one value a cycle (the area table's
  // 32 converter pairs per SM), on the full die's SMs, at the die's own clock; tensors stimulus.
  auto clock_of = [](const GpuDie& d) {
    for (const ClockTarget& c : kClockTargets)
      if (std::string(d.chip).find(c.device) != std::string::npos) return c.ghz;
    return kClockTargets.back().ghz;
  };
  md += fmt::format(
      "\n## At GPU scale (a stated rule, not a measurement)\n\nRule: {} lanes per SM each convert one "
      "value a cycle, every value an encode (the dearer direction; tensors stimulus); per SM = lanes x "
      "the encoder's power at the die's clock; per die = per SM x the full die's SMs. The netlists are "
      "of the libraries here, not the dies' processes (ASAP7 is a 7 nm predictive kit; GH100 is TSMC "
      "4N, TU102 TSMC 12 nm): the figures are an order of magnitude, not a prediction of either chip.\n\n"
      "| library | format |",
      kLanesPerSm);
  for (const GpuDie& d : kGpuDies)
    md += fmt::format(" {} per SM W at {} GHz | {} x {} SMs W |", d.chip, clock_of(d), d.chip, d.sms);
  md += "\n|---|---|";
  for (size_t i = 0; i < kGpuDies.size(); ++i) md += "---|---|";
  md += "\n";
  json scale = json::array();
  for (const std::string& lib : libraries)
    for (const char* name : kRepresentative) {
      std::string row_md = fmt::format("| {} | {} |", lib, name);
      json row = {{"library", lib}, {"format", name}, {"dies", json::array()}};
      bool any = false;
      for (const GpuDie& d : kGpuDies)
        for (const PowerPoint& p : s.points)
          if (p.library == lib && p.format == name && p.unit == "encode" && p.stimulus == "tensors" &&
              p.clock_ghz == clock_of(d)) {
            const double per_sm = kLanesPerSm * p.power.total_w;
            row_md += fmt::format(" {:.4g} | {:.4g} |", per_sm, per_sm * d.sms);
            row["dies"].push_back({{"chip", d.chip},
                                   {"clock_ghz", p.clock_ghz},
                                   {"sms", d.sms},
                                   {"per_sm_w", per_sm},
                                   {"die_w", per_sm * d.sms}});
            any = true;
          }
      if (any) md += row_md + "\n", scale.push_back(row);
    }
  j["gpu_scale"] = {{"lanes_per_sm", kLanesPerSm}, {"rows", scale}};
  md += "\nEvery clock (1.3, 1.545, 1.98 GHz) and the internal / switching split: `power.csv`, `power.json`.\n";
}

// Every point, every clock: the CSV rows and the JSON's points.
void write_points(const PowerSweep& s, std::string& csv, json& j) {
  for (const PowerPoint& p : s.points) {
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{}\n", p.library, p.unit, p.format, p.stimulus, p.clock_ghz,
                       num(p.area_um2), num(p.min_period_ps), num(p.mean_input_activity), num(p.power.internal_w),
                       num(p.power.switching_w), num(p.power.leakage_w), num(p.power.total_w),
                       num(p.power.pj_per_value()));
    j["points"].push_back({{"library", p.library},
                           {"unit", p.unit},
                           {"format", p.format},
                           {"stimulus", p.stimulus},
                           {"clock_ghz", p.clock_ghz},
                           {"area_um2", p.area_um2},
                           {"min_period_ps", p.min_period_ps},
                           {"mean_input_activity", p.mean_input_activity},
                           {"internal_w", p.power.internal_w},
                           {"switching_w", p.power.switching_w},
                           {"leakage_w", p.power.leakage_w},
                           {"total_w", p.power.total_w},
                           {"pj_per_value", p.power.pj_per_value()}});
  }
}

}  // namespace

void write_power_report(const PowerSweep& s, const fs::path& dir) {
  fs::create_directories(dir);
  std::string csv =
      "library,unit,format,stimulus,clock_ghz,area_um2,min_period_ps,mean_input_activity,internal_w,"
      "switching_w,leakage_w,total_w,pj_per_value\n";
  nlohmann::ordered_json j;
  j["schema"] = "vapr.power/1";
  j["provenance"] = {{"command", s.command},
                     {"revision", s.git_revision},
                     {"time", s.timestamp},
                     {"yosys", s.yosys_version},
                     {"opensta", s.sta_version}};
  j["map_target_ps"] = s.map_target_ps;
  j["activity_model"] = "input-port activity measured on the stimulus (one value a cycle), propagated by OpenSTA";
  for (const Stimulus& st : s.stimuli) j["stimuli"].push_back({{"name", st.name}, {"source", st.source}});
  std::string md = power_header(s);
  std::vector<std::string> libraries;
  for (const PowerPoint& p : s.points)
    if (std::find(libraries.begin(), libraries.end(), p.library) == libraries.end()) libraries.push_back(p.library);
  write_library_tables(s, libraries, md);
  write_gpu_scale(s, libraries, md, j);
  write_points(s, csv, j);
  write_files_atomically({{dir / "power.md", md}, {dir / "power.csv", csv}, {dir / "power.json", j.dump(1) + "\n"}});
}

}  // namespace vapr::synth
