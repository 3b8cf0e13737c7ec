// `vapr rtl-replay`: the GPU's emulation against the RTL on real planner data.
//
// Reads tensor dumps (vapr/planner/motion/tensor_dump.h: FP32 samples of the five tensors from a
// planner run and the GPU's fake-quant output for every catalog format), converts every
// sample through the Verilated RTL units (encode, then decode) — the fixed-format unit of
// the format where the RTL has one and the configurable unit — and compares the result
// bit for bit with what the GPU stored. Any mismatch exits non-zero; the report names the
// first inputs that differ.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "vapr/core/atomic_file.h"
#include "vapr/core/document.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/core/provenance.h"
#include "vapr/planner/motion/tensor_dump.h"
#include "vapr/rtl/models.h"

namespace vapr::cli {
namespace {

namespace fs = std::filesystem;

std::vector<uint32_t> read_words(const fs::path& path, uint64_t expected) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot open", path.string()));
  // The size first, so that a manifest's large "values" cannot ask for memory the file lacks.
  std::error_code ec;
  const uintmax_t bytes = fs::file_size(path, ec);
  if (ec || bytes != expected * 4)
    throw Error(fmt::format("{}: expected {} bytes ({} FP32 values, manifest \"values\"), found {}", path.string(),
                            expected * 4, expected, ec ? "no size" : std::to_string(bytes)));
  std::vector<uint32_t> words(expected);
  in.read(reinterpret_cast<char*>(words.data()), static_cast<std::streamsize>(expected * 4));
  if (static_cast<uint64_t>(in.gcount()) != expected * 4 || in.peek() != std::char_traits<char>::eof())
    throw Error(fmt::format("{}: expected {} bytes ({} FP32 values, manifest \"values\")", path.string(), expected * 4,
                            expected));
  return words;
}

struct UnitResult {
  uint64_t checked = 0, mismatches = 0;
  std::vector<std::array<uint32_t, 3>> first;  // input, rtl, gpu
};

struct FormatResult {
  std::string name, format;
  UnitResult fixed, multi;
  bool has_fixed = false, has_multi = false;
};

struct DumpResult {
  std::string dir, device;
  uint64_t values = 0;
  std::vector<std::string> segments;
  std::vector<FormatResult> formats;
};

void compare(UnitResult& r, const std::vector<uint32_t>& in, const std::vector<uint32_t>& rtl,
             const std::vector<uint32_t>& gpu) {
  for (size_t i = 0; i < in.size(); ++i) {
    ++r.checked;
    if (rtl[i] == gpu[i]) continue;
    ++r.mismatches;
    if (r.first.size() < 8) r.first.push_back({in[i], rtl[i], gpu[i]});
  }
}

DumpResult replay(const fs::path& dir, rtl::FixedModel& fixed, rtl::MultiModel& multi) {
  const fs::path manifest_path = dir / "manifest.json";
  if (!fs::exists(manifest_path))
    throw Error(fmt::format("{}: cannot open (a dump from vapr plan-bench --dump-tensors)", manifest_path.string()));
  const planner::motion::TensorDumpManifest m =
      planner::motion::parse_tensor_dump_manifest(vapr::read_json_file(manifest_path), manifest_path.string());
  DumpResult result;
  result.dir = dir.filename().string();
  result.device = m.device;
  result.values = m.values;
  for (const auto& s : m.segments)
    result.segments.push_back(fmt::format("{}/{} ({} values)", s.phase, s.tensor, s.count));
  const std::vector<uint32_t> inputs = read_words(dir / m.inputs, result.values);
  const size_t n = inputs.size();
  // One fixed-model encode converts every input into every slot at once; each format then
  // decodes its own slot's codes (decode takes one code array for all slots).
  const size_t slots = fixed.slots().size();
  std::vector<uint32_t> all_codes(slots * n), all_back(slots * n);
  fixed.encode(inputs.data(), nullptr, n, all_codes.data(), n);
  for (const auto& f : m.formats) {
    FormatResult fr;
    fr.name = f.name;
    fr.format = f.format;
    core::FpFormat format;
    try {
      format = core::parse_format(fr.format);
    } catch (const Error& e) {
      throw Error(fmt::format("{}: format {}: {}", manifest_path.string(), fr.name, e.what()));
    }
    const std::vector<uint32_t> gpu = read_words(dir / f.file, n);
    std::vector<uint32_t> codes(n), back(n);
    if (const int slot = fixed.slot_of(format); slot >= 0) {
      fr.has_fixed = true;
      std::copy_n(all_codes.begin() + static_cast<long>(slot * n), n, codes.begin());
      fixed.decode(codes.data(), n, all_back.data(), n);
      std::copy_n(all_back.begin() + static_cast<long>(slot * n), n, back.begin());
      compare(fr.fixed, inputs, back, gpu);
    }
    if (const auto select = multi.select_for(format)) {
      fr.has_multi = true;
      multi.encode(*select, inputs.data(), nullptr, codes.data(), n);
      multi.decode(*select, codes.data(), back.data(), n);
      compare(fr.multi, inputs, back, gpu);
    }
    if (!fr.has_fixed && !fr.has_multi)
      throw Error(fmt::format("{}: no RTL unit implements {} ({})", manifest_path.string(), fr.name, fr.format));
    result.formats.push_back(std::move(fr));
  }
  return result;
}

std::string unit_cell(bool has, const UnitResult& r) {
  if (!has) return "-";
  return r.mismatches == 0 ? fmt::format("{} ok", r.checked)
                           : fmt::format("**{} of {} differ**", r.mismatches, r.checked);
}

}  // namespace

void add_rtl_replay_command(CLI::App& app) {
  auto dirs = std::make_shared<std::vector<std::string>>();
  auto report = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "rtl-replay",
      "Replay planner tensor dumps (plan-bench --dump-tensors) through the Verilated RTL units and compare with the "
      "GPU's fake-quant outputs bit for bit; exits non-zero on any mismatch");
  cmd->add_option("dumps", *dirs, "dump folders (each with manifest.json), or folders holding them")->required();
  cmd->add_option("--report", *report, "write PREFIX.md and PREFIX.json (atomically)");
  cmd->callback([dirs, report] {
    std::vector<fs::path> dumps;
    for (const std::string& d : *dirs) {
      if (fs::exists(fs::path(d) / "manifest.json")) {
        dumps.emplace_back(d);
        continue;
      }
      if (!fs::is_directory(d)) throw Error(fmt::format("{}: not a dump folder (no manifest.json)", d));
      std::vector<fs::path> found;
      for (const auto& e : fs::directory_iterator(d))
        if (fs::exists(e.path() / "manifest.json")) found.push_back(e.path());
      if (found.empty()) throw Error(fmt::format("{}: holds no dump folder (none with manifest.json)", d));
      std::sort(found.begin(), found.end());
      dumps.insert(dumps.end(), found.begin(), found.end());
    }
    rtl::FixedModel fixed;
    rtl::MultiModel multi;
    std::vector<DumpResult> results;
    uint64_t checked = 0, mismatches = 0;
    for (const fs::path& d : dumps) {
      std::fprintf(stderr, "rtl-replay: %s\n", d.string().c_str());
      results.push_back(replay(d, fixed, multi));
      for (const FormatResult& f : results.back().formats) {
        checked += f.fixed.checked + f.multi.checked;
        mismatches += f.fixed.mismatches + f.multi.mismatches;
      }
    }
    std::string md = fmt::format(
        "# RTL replay of planner tensor dumps\n\n<!-- {} | {} | git {} | CPU {} -->\n\n"
        "Every FP32 sample went through the RTL (encode then decode) and was compared bit for bit with the GPU's "
        "fake-quant store of the same value. {} comparisons, {} mismatches.\n",
        command_line(), utc_timestamp(), git_revision(), cpu_description(), checked, mismatches);
    nlohmann::ordered_json j;
    j["schema"] = "vapr.rtl-replay/1";
    j["command"] = command_line();
    j["git_revision"] = git_revision();
    j["date"] = utc_timestamp();
    j["cpu"] = cpu_description();
    j["comparisons"] = checked;
    j["mismatches"] = mismatches;
    for (const DumpResult& r : results) {
      md += fmt::format(
          "\n## {} ({} values from {})\n\nSamples: {}\n\n| format | fixed unit | configurable unit |\n"
          "|---|---|---|\n",
          r.dir, r.values, r.device, fmt::join(r.segments, ", "));
      nlohmann::ordered_json jd = {
          {"dump", r.dir}, {"device", r.device}, {"values", r.values}, {"segments", r.segments}};
      for (const FormatResult& f : r.formats) {
        md +=
            fmt::format("| {} | {} | {} |\n", f.name, unit_cell(f.has_fixed, f.fixed), unit_cell(f.has_multi, f.multi));
        auto unit_json = [](bool has, const UnitResult& u) {
          nlohmann::ordered_json x = has ? nlohmann::ordered_json{{"checked", u.checked}, {"mismatches", u.mismatches}}
                                         : nlohmann::ordered_json(nullptr);
          if (has)
            for (const auto& m : u.first)
              x["first_mismatches"].push_back({{"input", fmt::format("0x{:08x}", m[0])},
                                               {"rtl", fmt::format("0x{:08x}", m[1])},
                                               {"gpu", fmt::format("0x{:08x}", m[2])}});
          return x;
        };
        jd["formats"].push_back({{"name", f.name},
                                 {"format", f.format},
                                 {"fixed", unit_json(f.has_fixed, f.fixed)},
                                 {"multi", unit_json(f.has_multi, f.multi)}});
      }
      j["dumps"].push_back(jd);
    }
    if (!report->empty()) {
      write_files_atomically({{*report + ".md", md}, {*report + ".json", j.dump(1) + "\n"}});
    }
    std::fputs(md.c_str(), stdout);
    if (mismatches > 0) throw Error(fmt::format("rtl-replay: {} of {} comparisons differ", mismatches, checked));
  });
}
VAPR_REGISTER_COMMAND(60, add_rtl_replay_command);

}  // namespace vapr::cli
