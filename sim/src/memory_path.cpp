// One SM's memory path at cycle level (see memory_path.h). Timing parameters come from the
// device profile through PathParams; every cycle count reported is counted here, edge by
// edge, never computed from a formula.
#include "memory_path.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <memory>
#include <numeric>
#include <stdexcept>

#include <verilated_fst_sc.h>

#include "converter_unit.h"
#include "vapr/core/convert.h"
#include "vapr/core/pack.h"

namespace vapr::sim::detail {
namespace {

constexpr uint64_t kSectorBytes = 32;
constexpr uint64_t kWordsPerSector = kSectorBytes / 4;
constexpr int kResetEdges = 2;

uint64_t splitmix(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// A request for one 32 B sector of the stored tensor.
struct Sector {
  uint64_t sector = 0;
  uint64_t instr = 0;
  bool write = false;
  bool miss = false;
  uint64_t ready = 0;  ///< edge at which it leaves the stage
};

/// A stage that moves `rate` bytes per cycle (fractional rates accumulate) and delays each
/// sector by `latency` cycles; bounded by `capacity` sectors waiting.
class BandwidthStage {
 public:
  BandwidthStage(double rate, int latency, size_t capacity) : rate_(rate), latency_(latency), capacity_(capacity) {}
  bool can_accept() const { return waiting_.size() < capacity_; }
  void push(const Sector& s) { waiting_.push_back(s); }
  /// Advances one cycle; sectors whose latency has elapsed are appended to `done`.
  void step(uint64_t edge, std::vector<Sector>& done) {
    if (!waiting_.empty()) {
      credit_ = std::min(credit_ + rate_, rate_ + double(kSectorBytes));
      while (!waiting_.empty() && credit_ >= double(kSectorBytes)) {
        Sector s = waiting_.front();
        waiting_.pop_front();
        credit_ -= double(kSectorBytes);
        s.ready = edge + static_cast<uint64_t>(latency_);
        flight_.push_back(s);
        bytes_ += kSectorBytes;
      }
    } else {
      credit_ = std::min(credit_ + rate_, double(kSectorBytes));  // an idle link holds no burst
    }
    while (!flight_.empty() && flight_.front().ready <= edge) {
      done.push_back(flight_.front());
      flight_.pop_front();
    }
  }
  bool idle() const { return waiting_.empty() && flight_.empty(); }
  uint64_t bytes() const { return bytes_; }
  void reset_bytes() { bytes_ = 0; }

 private:
  double rate_, credit_ = 0;
  int latency_;
  size_t capacity_;
  std::deque<Sector> waiting_, flight_;
  uint64_t bytes_ = 0;
};

enum class InstrKind { kLoad, kStore };

struct Instr {
  InstrKind kind = InstrKind::kLoad;
  int warp = 0;
  uint64_t first = 0, count = 0;  ///< elements (kLsu/kNone) or stored words (kSm)
  int sectors_left = 0;
  int words_left = 0;  ///< converter jobs outstanding
  uint64_t issue_edge = 0;
};

struct Warp {
  uint64_t next_group = 0, end_group = 0;
  int batch = 0;        ///< loads of the current batch issued
  int outstanding = 0;  ///< loads not yet in registers
  int cvt_left = 0;
  bool waiting = false;  ///< waiting for the batch's loads
  bool done() const { return next_group >= end_group && outstanding == 0 && cvt_left == 0 && !waiting; }
};

class PathTop : public sc_core::sc_module {
 public:
  SC_HAS_PROCESS(PathTop);

  PathTop(sc_core::sc_module_name name, const SimConfig& config, const core::FpFormat& format, uint32_t fmt_sel)
      : sc_core::sc_module(name),
        clock_("clock", sc_core::sc_time(1e3 / config.path.sm_clock_mhz, sc_core::SC_NS)),
        rst_n_("rst_n"),
        cfg_(config),
        p_(config.path),
        format_(format),
        l2_(p_.l2_bytes_per_cycle, p_.l2_latency_cycles, 64),
        dram_(p_.dram_bytes_per_cycle, p_.dram_latency_cycles, 64) {
    const bool lsu = cfg_.placement == Placement::kLsu;
    k_ = cfg_.placement == Placement::kNone ? 1 : format_.values_per_word();
    n_ = cfg_.stream.elements;
    words_ = cfg_.placement == Placement::kNone ? n_ : core::packed_word_count(n_, format_);
    sectors_ = (words_ + kWordsPerSector - 1) / kWordsPerSector;
    out_.input = synthetic_tensor(n_, cfg_.stream.seed);
    if (lsu) {
      const int slices = std::max(1, cfg_.converter.lanes_per_cycle / k_);
      const SliceFormat sf{fmt_sel, static_cast<uint32_t>(format_.rounding),
                           format_.subnormals == core::Subnormals::kFlush};
      for (int u = 0; u < cfg_.converter.units_per_sm; ++u)
        units_.push_back(std::make_unique<ConverterUnit>(
            fmt::format("unit{}", u).c_str(), slices, cfg_.converter.pipe_regs, sf, clock_, rst_n_,
            static_cast<size_t>(2 * slices), static_cast<size_t>(4 * slices)));
    }
    // kSm: thread instructions per value (assumption, see sim_config.cpp), k values per thread.
    cvt_per_group_ = cfg_.placement == Placement::kSm ? static_cast<int>(std::ceil(p_.sm_ops_per_value * k_)) : 0;
    group_elems_ = cfg_.placement == Placement::kSm ? uint64_t(32) * k_ : 32;
    switch (cfg_.stream.direction) {
      case Direction::kLoad: phases_ = {InstrKind::kLoad}; break;
      case Direction::kStore: phases_ = {InstrKind::kStore}; break;
      case Direction::kStoreLoad: phases_ = {InstrKind::kStore, InstrKind::kLoad}; break;
    }
    out_.memory.assign(words_, 0);
    if (phases_.front() == InstrKind::kLoad) {  // the stored tensor exists before the kernel
      if (cfg_.placement == Placement::kNone) {
        out_.memory = out_.input;
      } else {
        std::vector<float> values(n_);
        std::memcpy(values.data(), out_.input.data(), n_ * 4);
        core::encode_packed(values.data(), n_, format_, nullptr, out_.memory.data());
      }
    }
    out_.loaded.assign(n_, 0);
    rst_n_.write(false);
    SC_METHOD(tick);
    sensitive << clock_.posedge_event();
    dont_initialize();
  }

  PathOutput take() { return std::move(out_); }
  bool has_converters() const { return !units_.empty(); }
  void trace(VerilatedFstSc& file, int levels) {
    for (auto& unit : units_) unit->trace(file, levels);
  }
  sc_core::sc_time clock_period() const { return clock_.period(); }

 private:
  // ---- phase control ----
  void start_phase() {
    const InstrKind kind = phases_[phase_];
    const int warps = cfg_.stream.warps > 0 ? cfg_.stream.warps : p_.max_warps;
    // Groups are handed out in blocks whose elements fill whole words, so no stored word is
    // shared by two warps.
    const uint64_t block =
        cfg_.placement == Placement::kLsu ? static_cast<uint64_t>(k_) / std::gcd<uint64_t>(32, k_) : 1;
    const uint64_t total_groups = cfg_.placement == Placement::kSm ? (words_ + 31) / 32 : (n_ + 31) / 32;
    const uint64_t blocks = (total_groups + block - 1) / block;
    warps_.assign(static_cast<size_t>(warps), Warp{});
    for (int w = 0; w < warps; ++w) {
      Warp& wp = warps_[size_t(w)];
      const uint64_t b0 = blocks * uint64_t(w) / uint64_t(warps);
      const uint64_t b1 = blocks * uint64_t(w + 1) / uint64_t(warps);
      wp.next_group = std::min(b0 * block, total_groups);
      wp.end_group = std::min(b1 * block, total_groups);
      if (kind == InstrKind::kStore && wp.next_group < wp.end_group) wp.cvt_left = cvt_per_group_;
    }
    touched_.assign(sectors_, 0);
    written_words_.assign(sectors_, 0);
    available_.assign(words_, 0);
    rr_.assign(static_cast<size_t>(p_.issue_width), 0);
    cur_ = PhaseResult{};
    cur_.direction = kind == InstrKind::kLoad ? "load" : "store";
    cur_.fp32_bytes = 4 * n_;
    l2_.reset_bytes();
    dram_.reset_bytes();
    unit_stall0_ = unit_busy0_ = 0;
    for (auto& u : units_) {
      unit_stall0_ += u->stall_cycles();
      unit_busy0_ += u->busy_cycles();
    }
    load_latency_sum_ = 0;
    loads_done_ = 0;
    sectors_to_write_ = kind == InstrKind::kStore ? sectors_ : 0;
    sectors_written_ = 0;
    phase_start_ = edge_;
  }

  bool phase_done() const {
    for (const Warp& w : warps_)
      if (!w.done()) return false;
    if (!issue_q_.empty() || !port_q_.empty() || !unpack_q_.empty() || !pack_q_.empty()) return false;
    for (const auto& u : units_)
      if (!u->idle()) return false;
    if (!l2_.idle() || !dram_.idle() || !to_dram_.empty()) return false;
    return sectors_written_ == sectors_to_write_;
  }

  void finish_phase() {
    cur_.cycles = edge_ - phase_start_;
    cur_.values_per_cycle = double(n_) / double(cur_.cycles);
    cur_.l2_bytes = l2_.bytes();
    cur_.dram_bytes = dram_.bytes();
    cur_.bytes_vs_fp32 = double(p_.l2_resident ? cur_.l2_bytes : cur_.dram_bytes) / double(cur_.fp32_bytes);
    uint64_t stall = 0, busy = 0;
    for (auto& u : units_) {
      stall += u->stall_cycles();
      busy += u->busy_cycles();
      if (u->latency_min() >= 0)
        cur_.converter_latency_min =
            cur_.converter_latency_min < 0 ? u->latency_min() : std::min(cur_.converter_latency_min, u->latency_min());
      cur_.converter_latency_max = std::max(cur_.converter_latency_max, u->latency_max());
    }
    cur_.converter_stall_cycles = stall - unit_stall0_;
    cur_.converter_busy_cycles = busy - unit_busy0_;
    cur_.mean_load_latency_cycles = loads_done_ ? double(load_latency_sum_) / double(loads_done_) : 0;
    out_.phases.push_back(cur_);
  }

  // ---- the clocked process ----
  void tick() {
    ++edge_;
    if (edge_ <= kResetEdges) {
      if (edge_ == kResetEdges) {
        rst_n_.write(true);
        start_phase();
      }
      return;
    }
    for (auto& u : units_) u->cycle(edge_);
    step_memory();
    step_lsu();
    step_issue();
    if (phase_done()) {
      finish_phase();
      if (++phase_ == phases_.size()) {
        out_.edges = edge_;
        sc_core::sc_stop();
        return;
      }
      start_phase();
    }
    if (edge_ - phase_start_ > watchdog_) throw std::runtime_error("memory path made no progress (watchdog)");
  }

  void step_memory() {
    done_.clear();
    dram_.step(edge_, done_);
    for (const Sector& s : done_) {
      if (s.write)
        ++sectors_written_;
      else
        sector_arrived(s);
    }
    done_.clear();
    l2_.step(edge_, done_);
    for (const Sector& s : done_) {
      if (s.miss)
        to_dram_.push_back(s);
      else if (s.write)
        ++sectors_written_;
      else
        sector_arrived(s);
    }
    while (!to_dram_.empty() && dram_.can_accept()) {
      dram_.push(to_dram_.front());
      to_dram_.pop_front();
    }
  }

  void sector_arrived(const Sector& s) {
    --outstanding_sectors_;
    Instr& in = instrs_[s.instr];
    if (--in.sectors_left == 0) {
      if (cfg_.placement == Placement::kLsu)
        unpack_q_.push_back(s.instr);
      else
        port_q_.push_back(s.instr);
    }
  }

  // Words of the stored tensor that instruction `in` touches.
  std::pair<uint64_t, uint64_t> word_range(const Instr& in) const {
    if (cfg_.placement == Placement::kLsu) return {in.first / k_, (in.first + in.count - 1) / k_ + 1};
    return {in.first, in.first + in.count};  // kSm: words; kNone: FP32 words = elements
  }

  void step_lsu() {
    // Converter results.
    for (auto& u : units_) {
      auto& results = u->results();
      while (!results.empty()) {
        const WordResult r = results.front();
        results.pop_front();
        if (r.id & kStoreJobBit) {
          const uint64_t word = r.id & ~kStoreJobBit;
          out_.memory[word] = r.lanes[0];
          word_stored(word);
        } else {
          Instr& in = instrs_[r.id >> 20];
          const uint64_t word = r.id & ((uint64_t(1) << 20) - 1);
          const uint64_t w = word_range(in).first + word;
          for (int lane = 0; lane < k_; ++lane) {
            const uint64_t e = w * uint64_t(k_) + uint64_t(lane);
            if (e >= in.first && e < in.first + in.count) out_.loaded[e] = r.lanes[size_t(lane)];
          }
          if (--in.words_left == 0) port_q_.push_back(r.id >> 20);
        }
      }
    }
    // Loads whose sectors arrived: unpack jobs to the converter units, round robin.
    while (!unpack_q_.empty()) {
      Instr& in = instrs_[unpack_q_.front()];
      const auto [w0, w1] = word_range(in);
      bool stalled = false;
      while (unpack_next_ < w1 - w0) {
        ConverterUnit& u = *units_[next_unit_];
        if (!u.can_accept()) {
          stalled = true;
          break;
        }
        WordJob job;
        job.unpack = true;
        job.lanes[0] = out_.memory[w0 + unpack_next_];
        job.id = (unpack_q_.front() << 20) | unpack_next_;
        u.push(job);
        ++in.words_left;
        ++unpack_next_;
        next_unit_ = (next_unit_ + 1) % units_.size();
      }
      if (stalled) break;
      unpack_q_.pop_front();
      unpack_next_ = 0;
    }
    // Store words ready to pack.
    while (!pack_q_.empty()) {
      ConverterUnit& u = *units_[next_unit_];
      if (!u.can_accept()) break;
      const uint64_t word = pack_q_.front();
      pack_q_.pop_front();
      WordJob job;
      job.unpack = false;
      for (int lane = 0; lane < k_; ++lane) {
        const uint64_t e = word * uint64_t(k_) + uint64_t(lane);
        job.lanes[size_t(lane)] = e < n_ ? out_.input[e] : 0u;
      }
      job.id = word | kStoreJobBit;
      u.push(job);
      next_unit_ = (next_unit_ + 1) % units_.size();
    }
    // Register port: lsu_lanes 32-bit values per cycle, loads (write-back) and stores (read).
    int budget = p_.lsu_lanes;
    while (budget > 0 && !port_q_.empty()) {
      if (pack_q_.size() > 64) break;  // the converter input is full: the port waits
      Instr& in = instrs_[port_q_.front()];
      const int values =
          in.kind == InstrKind::kLoad || cfg_.placement != Placement::kLsu ? 32 : static_cast<int>(in.count);
      const int take = std::min(budget, values - port_done_);
      budget -= take;
      port_done_ += take;
      if (port_done_ < values) break;
      port_done_ = 0;
      const uint64_t id = port_q_.front();
      port_q_.pop_front();
      if (in.kind == InstrKind::kLoad) {
        if (cfg_.placement != Placement::kLsu) deliver_words(in);
        load_latency_sum_ += edge_ - in.issue_edge;
        ++loads_done_;
        --warps_[size_t(in.warp)].outstanding;
      } else {
        store_read(in);
      }
      (void)id;
    }
    // Address stage: one instruction per cycle to the L2.
    if (!issue_q_.empty()) {
      Instr& in = instrs_[issue_q_.front()];
      if (in.kind == InstrKind::kStore) {
        port_q_.push_back(issue_q_.front());
        issue_q_.pop_front();
      } else {
        const auto [w0, w1] = word_range(in);
        const uint64_t s0 = w0 / kWordsPerSector, s1 = (w1 - 1) / kWordsPerSector + 1;
        if (outstanding_sectors_ + (s1 - s0) <= uint64_t(p_.max_outstanding_sectors)) {
          bool all = true;
          for (uint64_t s = s0 + addr_next_; s < s1; ++s) {
            if (!l2_.can_accept()) {
              all = false;
              break;
            }
            Sector sec;
            sec.sector = s;
            sec.instr = issue_q_.front();
            sec.miss = !p_.l2_resident && !touched_[s];
            touched_[s] = 1;
            l2_.push(sec);
            ++outstanding_sectors_;
            ++addr_next_;
          }
          if (all) {
            in.sectors_left = static_cast<int>(s1 - s0);
            issue_q_.pop_front();
            addr_next_ = 0;
          }
        }
      }
    }
    // Store sectors complete in words: write them to the L2.
    while (!write_q_.empty() && l2_.can_accept()) {
      Sector sec;
      sec.sector = write_q_.front();
      sec.write = true;
      sec.miss = !p_.l2_resident;  // a streamed tensor is written back to DRAM
      write_q_.pop_front();
      l2_.push(sec);
    }
  }

  // A load's values reach registers without the converter (kNone: FP32; kSm: packed words
  // the SM decodes itself, with the library, as its instructions would).
  void deliver_words(const Instr& in) {
    for (uint64_t w = in.first; w < in.first + in.count; ++w) {
      if (cfg_.placement == Placement::kNone) {
        out_.loaded[w] = out_.memory[w];
      } else {
        for (int lane = 0; lane < k_; ++lane) {
          const uint64_t e = w * uint64_t(k_) + uint64_t(lane);
          if (e >= n_) break;
          const float v = core::decode(core::unpack_lane(out_.memory[w], lane, format_), format_);
          std::memcpy(&out_.loaded[e], &v, 4);
        }
      }
    }
  }

  // A store's registers were read: kLsu hands complete words to the converter; kNone/kSm
  // write their (already converted) words.
  void store_read(const Instr& in) {
    if (cfg_.placement == Placement::kLsu) {
      for (uint64_t e = in.first; e < in.first + in.count; ++e) {
        const uint64_t word = e / k_;
        const uint64_t in_word = std::min<uint64_t>(k_, n_ - word * k_);
        if (++available_[word] == in_word) pack_q_.push_back(word);
      }
      return;
    }
    for (uint64_t w = in.first; w < in.first + in.count; ++w) {
      if (cfg_.placement == Placement::kNone) {
        out_.memory[w] = out_.input[w];
      } else {
        uint32_t codes[8] = {};
        int lanes = 0;
        for (int lane = 0; lane < k_ && w * uint64_t(k_) + uint64_t(lane) < n_; ++lane, ++lanes) {
          float v;
          std::memcpy(&v, &out_.input[w * uint64_t(k_) + uint64_t(lane)], 4);
          codes[lane] = core::encode(v, format_, 0);
        }
        out_.memory[w] = core::pack_word(codes, lanes, format_);
      }
      word_stored(w);
    }
  }

  void word_stored(uint64_t word) {
    const uint64_t s = word / kWordsPerSector;
    const uint64_t in_sector = std::min<uint64_t>(kWordsPerSector, words_ - s * kWordsPerSector);
    if (++written_words_[s] == in_sector) write_q_.push_back(s);
  }

  void step_issue() {
    const InstrKind kind = phases_[phase_];
    const int schedulers = p_.issue_width;
    const int warps = static_cast<int>(warps_.size());
    for (int sch = 0; sch < schedulers; ++sch) {
      bool blocked = false, issued = false;
      const int mine = (warps - sch + schedulers - 1) / schedulers;  // warps sch, sch+S, ...
      for (int t = 0; t < mine && !issued; ++t) {
        const int idx = (rr_[size_t(sch)] + t) % mine;
        const int w = sch + idx * schedulers;
        Warp& wp = warps_[size_t(w)];
        if (wp.done()) continue;
        if (wp.cvt_left > 0 && (kind == InstrKind::kStore || !wp.waiting)) {
          --wp.cvt_left;
          ++cur_.cvt_instructions;
          issued = true;
        } else if (kind == InstrKind::kLoad && wp.waiting) {
          if (wp.outstanding == 0) {
            wp.waiting = false;
            wp.cvt_left = cvt_per_group_ * wp.batch;
            wp.batch = 0;
            if (wp.cvt_left > 0) {
              --wp.cvt_left;
              ++cur_.cvt_instructions;
              issued = true;
            }
          }
        } else if (wp.next_group < wp.end_group) {
          if (issue_q_.size() >= size_t(p_.lsu_queue_depth)) {
            blocked = true;
            continue;
          }
          Instr in;
          in.kind = kind;
          in.warp = w;
          in.issue_edge = edge_;
          in.first = wp.next_group * group_elems_;
          if (cfg_.placement == Placement::kSm) {
            in.first = wp.next_group * 32;
            in.count = std::min<uint64_t>(32, words_ - in.first);
          } else {
            in.count = std::min<uint64_t>(32, n_ - in.first);
          }
          ++wp.next_group;
          instrs_.push_back(in);
          issue_q_.push_back(instrs_.size() - 1);
          ++cur_.mem_instructions;
          issued = true;
          if (kind == InstrKind::kStore) {
            if (wp.next_group < wp.end_group) wp.cvt_left = cvt_per_group_;
          } else {
            ++wp.outstanding;
            ++wp.batch;
            if (wp.batch >= cfg_.stream.loads_in_flight || wp.next_group >= wp.end_group) wp.waiting = true;
          }
        }
        if (issued) rr_[size_t(sch)] = (idx + 1) % mine;
      }
      if (!issued && blocked) ++cur_.issue_stall_cycles;
    }
  }

  static constexpr uint64_t kStoreJobBit = uint64_t(1) << 63;

  sc_core::sc_clock clock_;
  sc_core::sc_signal<bool> rst_n_;
  SimConfig cfg_;
  PathParams p_;
  core::FpFormat format_;
  int k_ = 1;
  uint64_t n_ = 0, words_ = 0, sectors_ = 0, group_elems_ = 32;
  int cvt_per_group_ = 0;
  std::vector<std::unique_ptr<ConverterUnit>> units_;
  BandwidthStage l2_, dram_;
  std::vector<InstrKind> phases_;
  size_t phase_ = 0;
  uint64_t edge_ = 0, phase_start_ = 0, watchdog_ = 200'000'000;
  std::vector<Warp> warps_;
  std::vector<Instr> instrs_;
  std::deque<uint64_t> issue_q_, port_q_, unpack_q_, pack_q_, write_q_;
  std::deque<Sector> to_dram_;
  std::vector<Sector> done_;
  std::vector<uint8_t> touched_, written_words_, available_;
  std::vector<int> rr_;
  uint64_t unpack_next_ = 0, addr_next_ = 0;
  size_t next_unit_ = 0;
  int port_done_ = 0;
  uint64_t outstanding_sectors_ = 0, sectors_to_write_ = 0, sectors_written_ = 0;
  uint64_t load_latency_sum_ = 0, loads_done_ = 0, unit_stall0_ = 0, unit_busy0_ = 0;
  PhaseResult cur_;
  PathOutput out_;
};

}  // namespace

std::vector<uint32_t> synthetic_tensor(uint64_t count, uint64_t seed) {
  std::vector<uint32_t> bits(count);
  uint64_t state = seed * 0x2545F4914F6CDD1Dull + 1;
  for (uint64_t i = 0; i < count; ++i) {
    const uint64_t r = splitmix(state);
    const uint32_t sign = static_cast<uint32_t>(r >> 63) << 31;
    const uint32_t frac = static_cast<uint32_t>(r) & 0x7FFFFFu;
    const int kind = static_cast<int>((r >> 32) % 100);
    uint32_t exp;
    if (kind < 70)
      exp = 127 - 20 + static_cast<uint32_t>((r >> 40) % 41);  // 2^-20..2^20
    else if (kind < 82)
      exp = 127 - 40 + static_cast<uint32_t>((r >> 40) % 40);  // tiny
    else if (kind < 88)
      exp = 127 + 20 + static_cast<uint32_t>((r >> 40) % 108);  // huge
    else if (kind < 92)
      exp = 0;  // FP32 subnormal
    else if (kind < 96) {
      bits[i] = sign;
      continue;
    }  // +-0
    else if (kind < 98) {
      bits[i] = sign | 0x7F800000u;
      continue;
    }  // +-Inf
    else {
      bits[i] = sign | 0x7F800000u | (frac | 1u);
      continue;
    }  // NaN
    bits[i] = sign | (exp << 23) | frac;
  }
  return bits;
}

PathOutput run_path(const SimConfig& config, const core::FpFormat& format, uint32_t fmt_sel, const WaveRequest& wave) {
  // Verilated models decide at construction whether they can ever trace.
  if (!wave.path.empty()) Verilated::traceEverOn(true);
  PathTop top("path", config, format, fmt_sel);
  if (wave.path.empty()) {
    sc_core::sc_start();
    return top.take();
  }
  if (!top.has_converters()) throw std::logic_error("run_path: a waveform needs converter units");
  sc_core::sc_start(sc_core::SC_ZERO_TIME);  // elaboration, which VerilatedFstSc::open needs
  // The kernel keeps calling a registered trace file until the simulation ends, so it lives
  // as long as the run; once closed it records nothing more.
  VerilatedFstSc file;
  top.trace(file, 99);
  file.open(wave.path.c_str());
  if (!file.isOpen()) throw std::runtime_error("cannot write the waveform " + wave.path);
  sc_core::sc_start(top.clock_period() * static_cast<double>(wave.cycles));
  file.close();
  // The run goes on untraced unless it ended inside the traced window.
  if (sc_core::sc_get_status() == sc_core::SC_PAUSED) sc_core::sc_start();
  return top.take();
}

}  // namespace vapr::sim::detail
