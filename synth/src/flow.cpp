// Runs Yosys + ABC and OpenSTA for one job, parses their reports, and caches the result.
//
// A run works in <work>/runs/<label>-<hash>.partial-<pid>-<n> and is renamed to its final folder only
// when both tools succeeded and result.json is written, so an interrupted sweep never leaves a
// result that looks complete. The hash covers every input that changes the figures.
#include "vapr/synth/flow.h"

#include "tool_io.h"

#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>

#include <unistd.h>

#include "vapr/core/atomic_file.h"
#include "vapr/core/error.h"
#include "vapr/core/plot.h"

#ifndef VAPR_YOSYS_PROGRAM
#define VAPR_YOSYS_PROGRAM "yosys"
#endif
#ifndef VAPR_STA_PROGRAM
#define VAPR_STA_PROGRAM "sta"
#endif
#ifndef VAPR_SYNTH_SCRIPT_DIR
#define VAPR_SYNTH_SCRIPT_DIR ""
#endif
#ifndef VAPR_SYNTH_WORK_DIR
#define VAPR_SYNTH_WORK_DIR "synth-work"
#endif

namespace vapr::synth {
namespace fs = std::filesystem;
using nlohmann::json;

FlowSettings default_flow_settings() {
  FlowSettings s;
  s.yosys = VAPR_YOSYS_PROGRAM;
  s.sta = VAPR_STA_PROGRAM;
  s.script_dir = VAPR_SYNTH_SCRIPT_DIR;
  s.work_dir = VAPR_SYNTH_WORK_DIR;
  return s;
}

// Shared with power.cpp through tool_io.h.
namespace detail {

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("cannot read {}", path.string()));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Hash of a file's contents, memoised by path, size and modification time (Liberty files are
// megabytes and every job hashes them).
std::string content_hash(const fs::path& path) {
  static std::mutex mutex;
  static std::map<std::string, std::string> memo;
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) throw Error(fmt::format("cannot read {}: {}", path.string(), ec.message()));
  const auto stamp = fs::last_write_time(path).time_since_epoch().count();
  const std::string key = fmt::format("{}|{}|{}", path.string(), size, stamp);
  std::lock_guard lock(mutex);
  if (auto it = memo.find(key); it != memo.end()) return it->second;
  std::string h = fmt::format("{:016x}", fnv1a64(read_text(path)));
  memo.emplace(key, h);
  return h;
}

std::string fill(std::string text, const std::map<std::string, std::string>& fields, const fs::path& source) {
  for (const auto& [key, value] : fields) {
    const std::string tag = "{{" + key + "}}";
    for (size_t pos = text.find(tag); pos != std::string::npos; pos = text.find(tag, pos + value.size()))
      text.replace(pos, tag.size(), value);
  }
  static const std::regex unfilled(R"(\{\{[A-Z_]+\}\})");
  std::smatch m;
  std::string rest = text;
  // The NAME placeholder in each template's header comment is documentation, not a field.
  for (size_t pos = rest.find("{{NAME}}"); pos != std::string::npos; pos = rest.find("{{NAME}}")) rest.erase(pos, 8);
  if (std::regex_search(rest, m, unfilled))
    throw Error(fmt::format("{}: unfilled template field {}", source.string(), m.str()));
  return text;
}

// First line a command prints; memoised, since every job asks for the same tool versions.
std::string first_line_of(const std::string& command) {
  static std::mutex mutex;
  static std::map<std::string, std::string> memo;
  std::lock_guard lock(mutex);
  if (auto it = memo.find(command); it != memo.end()) return it->second;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return "unknown";
  char buf[512];
  std::string line;
  if (fgets(buf, sizeof buf, pipe)) line = buf;
  pclose(pipe);
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
  if (line.empty()) line = "unknown";
  memo.emplace(command, line);
  return line;
}

std::string quote(const fs::path& p) {
  std::string s = "'";
  for (char c : p.string()) s += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return s + "'";
}

std::string num(double v) { return fmt::format("{:.6g}", v); }

std::optional<double> opt_from(const json& j) {
  if (j.is_null()) return std::nullopt;
  return j.get<double>();
}

SynthResult result_from_json(const json& j) {
  SynthResult r;
  r.hash = j.at("hash");
  r.area_um2 = j.at("area_um2");
  r.cells = j.at("cells");
  r.flops = j.at("flops");
  r.abc_delay_ps = j.at("abc_delay_ps");
  r.sta_arrival_ps = j.at("sta_arrival_ps");
  r.sta_slack_ps = j.at("sta_slack_ps");
  r.sta_min_period_ps = j.at("sta_min_period_ps");
  r.sta_reg2reg_ps = opt_from(j.at("sta_reg2reg_ps"));
  r.sta_reg2reg_arrival_ps = opt_from(j.at("sta_reg2reg_arrival_ps"));
  r.sta_startpoint = j.at("sta_startpoint");
  r.sta_endpoint = j.at("sta_endpoint");
  r.seconds = j.at("seconds");
  r.retime_mode = j.value("retime_mode", 0);
  return r;
}

json result_to_json(const SynthResult& r, const SynthJob& job) {
  json params = json::object();
  for (const auto& [k, v] : job.parameters) params[k] = v;
  return json{{"hash", r.hash},
              {"label", job.label},
              {"top", job.top},
              {"parameters", params},
              {"library", job.library.name},
              {"target_ps", job.target_ps},
              {"area_um2", r.area_um2},
              {"cells", r.cells},
              {"flops", r.flops},
              {"abc_delay_ps", r.abc_delay_ps},
              {"sta_arrival_ps", r.sta_arrival_ps},
              {"sta_slack_ps", r.sta_slack_ps},
              {"sta_min_period_ps", r.sta_min_period_ps},
              {"sta_reg2reg_ps", r.sta_reg2reg_ps ? json(*r.sta_reg2reg_ps) : json(nullptr)},
              {"sta_reg2reg_arrival_ps", r.sta_reg2reg_arrival_ps ? json(*r.sta_reg2reg_arrival_ps) : json(nullptr)},
              {"sta_startpoint", r.sta_startpoint},
              {"sta_endpoint", r.sta_endpoint},
              {"seconds", r.seconds},
              {"retime_mode", r.retime_mode}};
}

std::string section(const std::string& log, const std::string& name) {
  const std::string open = "VAPR_SECTION " + name + "\n";
  const auto begin = log.find(open);
  if (begin == std::string::npos) return {};
  const auto from = begin + open.size();
  const auto end = log.find("VAPR_SECTION ", from);
  return log.substr(from, end == std::string::npos ? std::string::npos : end - from);
}

bool run_gnuplot(const fs::path& dir, const std::string& gnuplot, const std::string& name, const std::string& script) {
  write_file_atomically(dir / (name + ".gp"), script);
  return vapr::run_gnuplot(dir, gnuplot, name, "svg");
}

}  // namespace detail
using namespace detail;

std::string yosys_version(const FlowSettings& settings) { return first_line_of(quote(settings.yosys) + " -V 2>&1"); }

std::string sta_version(const FlowSettings& settings) {
  const std::string line = first_line_of(quote(settings.sta) + " -version 2>&1");
  return line.rfind("OpenSTA", 0) == 0 ? line : "OpenSTA " + line;
}

std::pair<double, int> parse_yosys_stat(std::string_view text, std::string_view source) {
  static const std::regex area_re(R"(Chip area for module '[^']*': ([0-9.eE+-]+))");
  static const std::regex cells_re(R"(Number of cells:\s+([0-9]+))");
  const std::string s(text);
  std::optional<double> area;
  std::optional<int> cells;
  for (auto it = std::sregex_iterator(s.begin(), s.end(), area_re); it != std::sregex_iterator(); ++it)
    area = std::stod((*it)[1]);
  for (auto it = std::sregex_iterator(s.begin(), s.end(), cells_re); it != std::sregex_iterator(); ++it)
    cells = std::stoi((*it)[1]);
  if (!area) throw Error(fmt::format("{}: no \"Chip area for module\" line (stat -liberty)", source));
  if (!cells) throw Error(fmt::format("{}: no \"Number of cells\" line", source));
  return {*area, *cells};
}

double parse_abc_delay(std::string_view text, std::string_view source) {
  static const std::regex delay_re(R"(Delay =\s*([0-9.eE+-]+) ps)");
  const std::string s(text);
  std::optional<double> delay;
  for (auto it = std::sregex_iterator(s.begin(), s.end(), delay_re); it != std::sregex_iterator(); ++it)
    delay = std::stod((*it)[1]);
  if (!delay) throw Error(fmt::format("{}: no ABC \"Delay = ... ps\" line", source));
  return *delay;
}

std::optional<StaPath> parse_sta_path(std::string_view text, std::string_view source) {
  const std::string s(text);
  if (s.find("No paths found.") != std::string::npos) return std::nullopt;
  static const std::regex start_re(R"(Startpoint: (\S+))");
  static const std::regex end_re(R"(Endpoint: (\S+))");
  static const std::regex arrival_re(R"((-?[0-9.]+)\s+data arrival time)");
  static const std::regex required_re(R"((-?[0-9.]+)\s+data required time)");
  static const std::regex slack_re(R"((-?[0-9.]+)\s+slack \((MET|VIOLATED)\))");
  std::smatch m;
  StaPath p;
  auto need = [&](const std::regex& re, const char* what) {
    if (!std::regex_search(s, m, re)) throw Error(fmt::format("{}: OpenSTA report has no {}", source, what));
    return m[1].str();
  };
  p.startpoint = need(start_re, "Startpoint");
  p.endpoint = need(end_re, "Endpoint");
  p.arrival = std::stod(need(arrival_re, "data arrival time"));
  p.required = std::stod(need(required_re, "data required time"));
  p.slack = std::stod(need(slack_re, "slack"));
  return p;
}

std::vector<std::string> sequential_cells(const fs::path& liberty) {
  static const std::regex cell_re(R"(^\s*cell\s*\(\s*\"?([A-Za-z0-9_]+)\"?\s*\))");
  static const std::regex state_re(R"(^\s*(ff|latch|ff_bank|latch_bank)\s*\()");
  std::ifstream in(liberty);
  if (!in) throw Error(fmt::format("cannot read Liberty file {}", liberty.string()));
  std::vector<std::string> out;
  std::string line, cell;
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_search(line, m, cell_re)) {
      cell = m[1];
    } else if (!cell.empty() && std::regex_search(line, m, state_re)) {
      out.push_back(cell);
      cell.clear();
    }
  }
  return out;
}

namespace {

std::vector<std::string> concat_items(std::string_view text) {
  std::string s(text);
  const auto l = s.find('{'), r = s.rfind('}');
  if (l != std::string::npos && r != std::string::npos && r > l) s = s.substr(l + 1, r - l - 1);
  std::vector<std::string> bits;
  std::stringstream ss(s);
  std::string item;
  static const std::regex constant_re(R"(^\s*([0-9]+)'b([01xz]+)\s*$)");
  while (std::getline(ss, item, ',')) {
    std::smatch m;
    if (std::regex_match(item, m, constant_re)) {
      const size_t width = std::stoul(m[1]);
      std::string digits = m[2];
      digits.insert(0, width > digits.size() ? width - digits.size() : 0, '0');
      for (char c : digits) bits.push_back(std::string("1'b") + c);
    } else {
      const auto b = item.find_first_not_of(' '), e = item.find_last_not_of(' ');
      if (b != std::string::npos) bits.push_back(item.substr(b, e - b + 1));
    }
  }
  return bits;
}

}  // namespace

std::string split_concat_assigns(std::string_view netlist, std::string_view source) {
  std::istringstream in{std::string(netlist)};
  std::string out, line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto first = line.find_first_not_of(' ');
    if (first == std::string::npos || line.compare(first, 7, "assign ") != 0 || line.find('{') == std::string::npos) {
      out += line + "\n";
      continue;
    }
    const auto eq = line.find(" = ");
    const auto semi = line.rfind(';');
    if (eq == std::string::npos || semi == std::string::npos)
      throw Error(fmt::format("{}:{}: cannot parse assign", source, line_no));
    const auto lhs = concat_items(std::string_view(line).substr(first + 7, eq - first - 7));
    const auto rhs = concat_items(std::string_view(line).substr(eq + 3, semi - eq - 3));
    if (lhs.size() != rhs.size())
      throw Error(fmt::format("{}:{}: assign of {} bits from {} bits", source, line_no, lhs.size(), rhs.size()));
    for (size_t i = 0; i < lhs.size(); ++i) out += fmt::format("  assign {} = {};\n", lhs[i], rhs[i]);
  }
  return out;
}

namespace {

// Everything that can change a figure of `job`, for its cache key.
std::string cache_key(const SynthJob& job, const FlowSettings& settings, const std::vector<fs::path>& templates) {
  const CellLibrary& lib = job.library;
  std::string key = yosys_version(settings) + "\n" + sta_version(settings) + "\n";
  for (const fs::path& t : templates) key += content_hash(t) + "\n";
  for (const fs::path& src : job.sources) key += content_hash(src) + " " + src.filename().string() + "\n";
  key += "top " + job.top + "\n";
  for (const auto& [k, v] : job.parameters) key += "param " + k + "=" + v + "\n";
  key += fmt::format("lib {} {} {} {} {} {}\n", lib.name, content_hash(lib.comb_lib), content_hash(lib.seq_lib),
                     lib.driving_cell, num(lib.output_load), num(lib.time_unit_ps));
  key += fmt::format("timing {} {} {} {}\n", num(job.target_ps), job.clock_port, num(job.input_delay_ps),
                     num(job.output_delay_ps));
  return key;
}

// The flip-flops of the mapped netlist in `dir` (cells of the library's sequential set).
int count_flops(const CellLibrary& lib, const fs::path& dir) {
  static std::mutex mutex;
  static std::map<std::string, std::set<std::string>> seq_memo;
  std::set<std::string>* seq = nullptr;
  {
    std::lock_guard lock(mutex);
    auto& entry = seq_memo[lib.seq_lib.string()];
    if (entry.empty())
      for (auto& c : sequential_cells(lib.seq_lib)) entry.insert(c);
    seq = &entry;
  }
  int flops = 0;
  const json stat = json::parse(read_text(dir / "stat.json"));
  const json& by_type = stat.at("design").at("num_cells_by_type");
  for (auto it = by_type.begin(); it != by_type.end(); ++it)
    if (seq->count(it.key())) flops += it.value().get<int>();
  return flops;
}

// Yosys + ABC in `dir`: the mapped netlist, its area, cells, flops and ABC's delay into `r`.
void run_yosys_step(const SynthJob& job, const FlowSettings& settings, const fs::path& dir, const fs::path& ys_template,
                    const fs::path& constr_template, SynthResult& r) {
  const CellLibrary& lib = job.library;
  std::string read_sources, chparams;
  for (const fs::path& src : job.sources) read_sources += "read_verilog -sv " + fs::absolute(src).string() + "\n";
  for (const auto& [k, v] : job.parameters) chparams += " -chparam " + k + " " + v;
  std::string stat_libs = "-liberty " + lib.comb_lib.string();
  if (lib.seq_lib != lib.comb_lib) stat_libs += " -liberty " + lib.seq_lib.string();
  const std::string load = num(lib.output_load);
  write_file_atomically(
      dir / "abc.constr",
      fill(read_text(constr_template), {{"DRIVING_CELL", lib.driving_cell}, {"OUTPUT_LOAD", load}}, constr_template));
  const auto run_yosys = [&](int retime_mode) {
    write_file_atomically(dir / "synth.ys",
                          fill(read_text(ys_template),
                               {{"READ_SOURCES", read_sources},
                                {"TOP", job.top},
                                {"CHPARAMS", chparams},
                                {"SEQ_LIB", lib.seq_lib.string()},
                                {"COMB_LIB", lib.comb_lib.string()},
                                {"CONSTR", "abc.constr"},
                                {"DELAY_PS", num(job.target_ps)},
                                {"STAT_LIBS", stat_libs},
                                {"CLOCK_DOMAIN", job.clock_port + "," + job.retime_enable.value_or("")},
                                {"RETIME_MODE", std::to_string(retime_mode)}},
                               ys_template));
    const std::string yosys_cmd = fmt::format("cd {} && timeout {} {} -q -l yosys.log -s synth.ys > yosys.stdout 2>&1",
                                              quote(dir), settings.timeout_s, quote(settings.yosys));
    return std::system(yosys_cmd.c_str()) == 0;
  };
  // ABC's retiming mode 5 (min-area, then min-delay) leaves, for a few units, a network ABC
  // then aborts on writing (an assertion in Abc_ObjAddFanin); mode 4 (min-delay only) is the
  // fallback, recorded in the result.
  r.retime_mode = job.retime_enable ? 5 : 0;
  bool ok = run_yosys(r.retime_mode);
  if (!ok && job.retime_enable &&
      read_text(dir / "yosys.log").find("Abc_ObjAddFanin: Assertion") != std::string::npos) {
    fs::rename(dir / "yosys.log", dir / "yosys_retime_mode5.log");
    r.retime_mode = 4;
    ok = run_yosys(r.retime_mode);
  }
  if (!ok) throw Error(fmt::format("{}: Yosys failed; see {}", job.label, (dir / "yosys.log").string()));

  const auto [area, cells] = parse_yosys_stat(read_text(dir / "stat.txt"), (dir / "stat.txt").string());
  r.area_um2 = area;
  r.cells = cells;
  r.flops = count_flops(lib, dir);

  {
    // A design with no logic between its ports and flops gives ABC nothing to map.
    // A retimed run maps twice; its datapath delay is the first mapping's (the second maps
    // only the enable multiplexers and inverters dfflibmap adds).
    const std::string log = read_text(dir / "yosys.log");
    const auto datapath_end = job.retime_enable ? log.find("Executing DFFLIBMAP pass") : std::string::npos;
    r.abc_delay_ps =
        r.cells == r.flops ? 0 : parse_abc_delay(log.substr(0, datapath_end), (dir / "yosys.log").string());
  }
}

// OpenSTA on the netlist in `dir`: worst arrival, slack, period and the register-to-register path into `r`.
void run_sta_step(const SynthJob& job, const FlowSettings& settings, const fs::path& dir, const fs::path& sta_template,
                  SynthResult& r) {
  const CellLibrary& lib = job.library;
  const std::string load = num(lib.output_load);
  write_file_atomically(dir / "netlist_sta.v",
                        split_concat_assigns(read_text(dir / "netlist.v"), (dir / "netlist.v").string()));
  const double unit = lib.time_unit_ps;
  std::string read_libs = "read_liberty " + lib.comb_lib.string();
  if (lib.seq_lib != lib.comb_lib) read_libs += "\nread_liberty " + lib.seq_lib.string();
  const std::string period = num(job.target_ps / unit);
  const std::string clock =
      job.clock_port.empty() ? fmt::format("create_clock -name clk -period {}", period)
                             : fmt::format("create_clock -name clk -period {} [get_ports {}]", period, job.clock_port);
  const std::string remove_clock =
      job.clock_port.empty()
          ? std::string()
          : fmt::format("set data_inputs [delete_from_list $data_inputs [get_ports {}]]", job.clock_port);
  write_file_atomically(dir / "sta.tcl", fill(read_text(sta_template),
                                              {{"READ_LIBS", read_libs},
                                               {"TOP", job.top},
                                               {"CLOCK", clock},
                                               {"REMOVE_CLOCK_INPUT", remove_clock},
                                               {"INPUT_DELAY", num(job.input_delay_ps / unit)},
                                               {"OUTPUT_DELAY", num(job.output_delay_ps / unit)},
                                               {"DRIVING_CELL", lib.driving_cell},
                                               {"DRIVING_PIN", lib.driving_pin},
                                               {"OUTPUT_LOAD", load}},
                                              sta_template));
  const std::string sta_cmd = fmt::format("cd {} && timeout {} {} -no_init -no_splash -exit sta.tcl > sta.log 2>&1",
                                          quote(dir), settings.timeout_s, quote(settings.sta));
  if (std::system(sta_cmd.c_str()) != 0)
    throw Error(fmt::format("{}: OpenSTA failed; see {}", job.label, (dir / "sta.log").string()));
  const std::string sta_log = read_text(dir / "sta.log");
  const std::string sta_source = (dir / "sta.log").string();
  if (sta_log.find("VAPR_SECTION end") == std::string::npos || sta_log.find("Error") != std::string::npos)
    throw Error(fmt::format("{}: OpenSTA reported an error; see {}", job.label, sta_source));
  const auto worst = parse_sta_path(section(sta_log, "worst"), sta_source);
  if (!worst) throw Error(fmt::format("{}: OpenSTA found no constrained path; see {}", job.label, sta_source));
  r.sta_arrival_ps = worst->arrival * unit;
  r.sta_slack_ps = worst->slack * unit;
  r.sta_min_period_ps = job.target_ps - r.sta_slack_ps;
  r.sta_startpoint = worst->startpoint;
  r.sta_endpoint = worst->endpoint;
  if (const auto reg = parse_sta_path(section(sta_log, "reg2reg"), sta_source)) {
    r.sta_reg2reg_ps = job.target_ps - reg->slack * unit;
    r.sta_reg2reg_arrival_ps = reg->arrival * unit;
  }
}

}  // namespace

SynthResult run_synthesis(const SynthJob& job, const FlowSettings& settings) {
  const fs::path ys_template = settings.script_dir / (job.retime_enable ? "synth_retime.ys.in" : "synth.ys.in");
  const fs::path constr_template = settings.script_dir / "abc.constr.in";
  const fs::path sta_template = settings.script_dir / "sta.tcl.in";

  const std::string key = cache_key(job, settings, {ys_template, constr_template, sta_template});
  SynthResult r;
  r.hash = fmt::format("{:016x}", fnv1a64(key));
  const fs::path final_dir = settings.work_dir / "runs" / (job.label + "-" + r.hash);
  r.run_dir = final_dir;
  const auto cached = [&] {
    SynthResult c = result_from_json(json::parse(read_text(final_dir / "result.json")));
    c.run_dir = final_dir;
    c.from_cache = true;
    return c;
  };
  if (fs::exists(final_dir / "result.json")) return cached();

  // Each run works in a folder of its own process and call, so that two runs of one job (two
  // tests, two sweeps sharing a work folder) never write into each other's; the first to finish
  // provides the result.
  static std::atomic<unsigned> serial{0};
  const fs::path dir = fmt::format("{}.partial-{}-{}", final_dir.string(), static_cast<long>(::getpid()), serial++);
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto started = std::chrono::steady_clock::now();

  run_yosys_step(job, settings, dir, ys_template, constr_template, r);
  run_sta_step(job, settings, dir, sta_template, r);

  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  write_file_atomically(dir / "result.json", result_to_json(r, job).dump(2) + "\n");
  std::error_code ec;
  fs::rename(dir, final_dir, ec);
  if (ec) {
    if (fs::exists(final_dir / "result.json")) {  // another run of this job finished first
      fs::remove_all(dir);
      return cached();
    }
    fs::remove_all(final_dir);  // a folder left without a result
    fs::rename(dir, final_dir);
  }
  return r;
}

}  // namespace vapr::synth
