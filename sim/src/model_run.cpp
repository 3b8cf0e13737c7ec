// Runs SystemC models in child processes and returns their results to the caller.
//
// SystemC elaborates once per process and cannot be torn down, so each run forks: the child
// builds a fresh model, simulates it, writes its results as JSON to a pipe and exits; the
// parent (which never touches the SystemC kernel) reads them. The child's stdout is closed
// so SystemC's banner and reports never mix into the caller's output.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <systemc>

#include "converter_unit.h"
#include "isolated_run.h"
#include "json_io.h"
#include "memory_path.h"
#include "slice.h"
#include "vapr/core/convert.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/core/pack.h"

// libsystemc's main() needs an sc_main; vapr never enters SystemC through it.
int sc_main(int, char*[]) { return 1; }

namespace vapr::sim {

nlohmann::json detail::run_isolated(const std::function<nlohmann::json()>& body) {
  int fds[2];
  if (pipe(fds) != 0) throw Error("sim: cannot create a pipe for the simulation process");
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid < 0) throw Error("sim: cannot fork the simulation process");
  if (pid == 0) {
    close(fds[0]);
    setenv("SYSTEMC_DISABLE_COPYRIGHT_MESSAGE", "1", 1);
    const int devnull = open("/dev/null", O_WRONLY);
    if (devnull >= 0) dup2(devnull, STDOUT_FILENO);
    std::string text;
    try {
      text = body().dump();
    } catch (const std::exception& e) {
      text = nlohmann::json{{"error", e.what()}}.dump();
    }
    size_t off = 0;
    while (off < text.size()) {
      const ssize_t n = write(fds[1], text.data() + off, text.size() - off);
      if (n <= 0) break;
      off += size_t(n);
    }
    close(fds[1]);
    _exit(0);
  }
  close(fds[1]);
  std::string text;
  char buf[65536];
  for (;;) {
    const ssize_t n = read(fds[0], buf, sizeof buf);
    if (n <= 0) break;
    text.append(buf, size_t(n));
  }
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFSIGNALED(status)) throw Error(fmt::format("sim: the simulation process died (signal {})", WTERMSIG(status)));
  if (text.empty()) throw Error("sim: the simulation process returned nothing");
  nlohmann::json j = nlohmann::json::parse(text);
  if (j.contains("error")) throw Error(fmt::format("sim: {}", j["error"].get<std::string>()));
  return j;
}

namespace {

using Clock = std::chrono::steady_clock;
using detail::run_isolated;

/// One converter unit fed every cycle, its output always drained.
class UnitTop : public sc_core::sc_module {
 public:
  SC_HAS_PROCESS(UnitTop);
  UnitTop(sc_core::sc_module_name name, const ConverterConfig& c, const core::FpFormat& f, bool unpack, uint64_t words)
      : sc_core::sc_module(name),
        clock_("clock", sc_core::sc_time(1, sc_core::SC_NS)),
        rst_n_("rst_n"),
        unpack_(unpack),
        words_(words),
        k_(f.values_per_word()) {
    slices_ = std::max(1, c.lanes_per_cycle / k_);
    unit_ =
        std::make_unique<detail::ConverterUnit>("unit", slices_, c.pipe_regs,
                                                detail::SliceFormat{detail::rtl_format_index(f), uint32_t(f.rounding),
                                                                    f.subnormals == core::Subnormals::kFlush},
                                                clock_, rst_n_, size_t(2 * slices_), size_t(1) << 20);
    input_ = detail::synthetic_tensor(words * uint64_t(k_), 7);
    rst_n_.write(false);
    SC_METHOD(tick);
    sensitive << clock_.posedge_event();
    dont_initialize();
  }
  UnitTiming timing() const {
    UnitTiming t;
    t.values_per_word = k_;
    t.slices = slices_;
    t.lanes = slices_ * k_;
    t.latency_cycles = unit_->latency_max();
    t.words = words_;
    t.cycles = unit_->last_result_edge() - unit_->first_accept_edge() + 1;
    // Sustained rate: words accepted per cycle of the accepting span (the pipeline fill is
    // the latency, reported apart).
    const double span = double(t.cycles) - double(unit_->latency_max());
    t.values_per_cycle = double(words_) * k_ / span;
    t.stall_cycles = unit_->stall_cycles();
    return t;
  }
  uint64_t edges() const { return edge_; }

 private:
  void tick() {
    ++edge_;
    if (edge_ <= 2) {
      if (edge_ == 2) rst_n_.write(true);
      return;
    }
    unit_->cycle(edge_);
    unit_->results().clear();
    while (fed_ < words_ && unit_->can_accept()) {
      detail::WordJob job;
      job.unpack = unpack_;
      for (int i = 0; i < k_; ++i) job.lanes[size_t(i)] = input_[fed_ * uint64_t(k_) + uint64_t(i)];
      if (unpack_) job.lanes[0] &= 0xFFFFFFFFu;  // any word is a valid packed word
      job.id = fed_++;
      unit_->push(job);
    }
    if (fed_ == words_ && unit_->idle()) sc_core::sc_stop();
  }
  sc_core::sc_clock clock_;
  sc_core::sc_signal<bool> rst_n_;
  bool unpack_;
  uint64_t words_, fed_ = 0, edge_ = 0;
  int k_, slices_ = 1;
  std::unique_ptr<detail::ConverterUnit> unit_;
  std::vector<uint32_t> input_;
};

/// rtl/vapr_cast_pipe fed back to back, optionally with its output stalled every other cycle.
class CastPipeTop : public sc_core::sc_module {
 public:
  SC_HAS_PROCESS(CastPipeTop);
  CastPipeTop(sc_core::sc_module_name name, int regs, const std::vector<uint32_t>& inputs, bool stalls)
      : sc_core::sc_module(name),
        clock_("clock", sc_core::sc_time(1, sc_core::SC_NS)),
        rst_n_("rst_n"),
        inputs_(inputs),
        stalls_(stalls) {
    model_ = detail::make_cast_pipe("cast_pipe", regs, clock_, rst_n_, io_);
    if (!model_) throw ConfigError(fmt::format("no vapr_cast_pipe model with NumPipeRegs {}", regs));
    rst_n_.write(false);
    SC_METHOD(tick);
    sensitive << clock_.posedge_event();
    dont_initialize();
  }
  CastPipeRun run;

 private:
  void tick() {
    ++edge_;
    if (edge_ <= 2) {
      if (edge_ == 2) rst_n_.write(true);
      return;
    }
    if (io_.in_valid.read() && io_.in_ready.read()) {
      accept_edge_.push_back(edge_);
      if (first_accept_ == 0) first_accept_ = edge_;
      ++next_;
    }
    if (io_.out_valid.read() && io_.out_ready.read()) {
      run.results.push_back(io_.result.read());
      const uint32_t tag = io_.tag_out.read();
      run.latencies.push_back(int(edge_ - accept_edge_.at(tag)));
      run.cycles = edge_ - first_accept_ + 1;
    }
    io_.in_valid.write(next_ < inputs_.size());
    if (next_ < inputs_.size()) {
      io_.operand.write(inputs_[next_]);
      io_.rand.write(0);
      io_.tag_in.write(uint32_t(next_));
    }
    io_.out_ready.write(!stalls_ || edge_ % 2 == 0);
    if (run.results.size() == inputs_.size()) sc_core::sc_stop();
  }
  sc_core::sc_clock clock_;
  sc_core::sc_signal<bool> rst_n_;
  detail::CastPipeIo io_;
  std::unique_ptr<sc_core::sc_module> model_;
  std::vector<uint32_t> inputs_;
  bool stalls_;
  size_t next_ = 0;
  uint64_t edge_ = 0, first_accept_ = 0;
  std::vector<uint64_t> accept_edge_;
};

/// One run of the memory path, in the simulation process: its result as JSON.
nlohmann::json run_in_child(const SimConfig& config, const core::FpFormat& format, uint32_t fmt_sel,
                            const WaveRequest& wave) {
  SimResult r;
  r.config = config;
  r.format_name = core::format_name(format);
  r.width_bits = format.width();
  const auto t0 = Clock::now();
  detail::PathOutput out = detail::run_path(config, format, fmt_sel, wave);
  r.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  r.phases = out.phases;
  r.simulated_cycles = out.edges;
  r.cycles_per_second = double(out.edges) / r.wall_seconds;
  r.values_per_second = double(config.stream.elements * out.phases.size()) / r.wall_seconds;
  if (config.stream.direction == Direction::kStoreLoad && config.placement == Placement::kLsu) {
    for (uint64_t i = 0; i < config.stream.elements; ++i) {
      float v;
      std::memcpy(&v, &out.input[i], 4);
      const float expect = core::round_trip(v, format, 0);
      uint32_t bits;
      std::memcpy(&bits, &expect, 4);
      ++r.values_checked;
      if (bits != out.loaded[i]) ++r.mismatches;
    }
    // The stored words must be the library's packing too.
    std::vector<float> values(config.stream.elements);
    std::memcpy(values.data(), out.input.data(), values.size() * 4);
    std::vector<uint32_t> words(core::packed_word_count(values.size(), format));
    core::encode_packed(values.data(), values.size(), format, nullptr, words.data());
    for (size_t w = 0; w < words.size(); ++w) r.mismatches += words[w] != out.memory[w];
    r.values_checked += words.size();
  }
  return to_json(r);
}

}  // namespace

UnitTiming measure_unit(const ConverterConfig& converter, bool unpack, uint64_t words) {
  SimConfig check;
  check.converter = converter;
  check.path.sm_clock_mhz = check.path.dram_bytes_per_cycle = check.path.l2_bytes_per_cycle = 1;
  validate(check);
  const core::FpFormat f = core::parse_format(converter.format);
  return unit_from_json(run_isolated([&] {
    UnitTop top("unit_top", converter, f, unpack, words);
    sc_core::sc_start();
    return to_json(top.timing());
  }));
}

CastPipeRun run_cast_pipe(int num_pipe_regs, const std::vector<uint32_t>& inputs, bool stalls) {
  if (inputs.empty() || inputs.size() > 65536) throw ConfigError("run_cast_pipe: 1..65536 inputs");
  const nlohmann::json j = run_isolated([&] {
    CastPipeTop top("cast_pipe_top", num_pipe_regs, inputs, stalls);
    sc_core::sc_start();
    return nlohmann::json{{"latencies", top.run.latencies}, {"results", top.run.results}, {"cycles", top.run.cycles}};
  });
  CastPipeRun run;
  run.inputs = inputs;
  run.latencies = j.at("latencies").get<std::vector<int>>();
  run.results = j.at("results").get<std::vector<uint32_t>>();
  run.cycles = j.at("cycles");
  return run;
}

SimResult simulate(const SimConfig& input, const WaveRequest& wave) {
  SimConfig config = input;
  if (config.placement == Placement::kNone) config.converter.format = "fp32";
  validate(config);
  const std::string wave_tmp = wave.path.empty() ? "" : wave.path + ".tmp";
  if (!wave.path.empty()) {
    if (config.placement != Placement::kLsu)
      throw ConfigError("sim --wave: only --placement lsu has converter slices to trace");
    if (wave.cycles < 1 || wave.cycles > 100'000'000)
      throw ConfigError(fmt::format("sim --wave-cycles: {} is outside [1, 100000000]", wave.cycles));
  }
  const core::FpFormat format = core::parse_format(config.converter.format);
  if (config.path.sm_ops_per_value < 0) config.path.sm_ops_per_value = detail::default_sm_ops_per_value(format);
  const uint32_t fmt_sel = detail::rtl_format_index(format);
  nlohmann::json j;
  try {
    j = run_isolated([&] { return run_in_child(config, format, fmt_sel, WaveRequest{wave_tmp, wave.cycles}); });
  } catch (...) {
    if (!wave_tmp.empty()) std::filesystem::remove(wave_tmp);
    throw;
  }
  if (!wave_tmp.empty()) std::filesystem::rename(wave_tmp, wave.path);
  SimResult r = result_from_json(j, config);
  if (config.placement == Placement::kLsu) r.unit = measure_unit(config.converter, true);
  return r;
}

}  // namespace vapr::sim
