// ConverterUnit: one converter unit of the proposed load/store-path design, as a SystemC
// module holding `slices` Verilated word slices (slice.h) that share one input queue.
//
// The owner calls cycle() once per rising clock edge (from its own clocked process, so the
// order against the rest of the memory path is fixed): it samples the handshakes of the
// cycle that edge ends, moves accepted jobs and finished results, then drives the next
// cycle's inputs. Every conversion is done by the RTL; this class only schedules words.
// SystemC-only.
#pragma once

#include <systemc>

#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <vector>

#include "slice.h"

namespace vapr::sim::detail {

/// One word's worth of work: pack k FP32 lanes into a word, or unpack a word into k lanes.
struct WordJob {
  bool unpack = false;
  std::array<uint32_t, 8> lanes{};  ///< pack: FP32 bits; unpack: lanes[0] is the word
  uint64_t id = 0;                  ///< caller's identifier, returned with the result
};

/// A finished job.
struct WordResult {
  std::array<uint32_t, 8> lanes{};  ///< pack: lanes[0] is the word; unpack: FP32 bits
  uint64_t id = 0;
  int latency = 0;  ///< cycles from the accepting edge to the result edge
};

/// Format select of a job, fixed for the unit (vapr_pkg::FORMATS index and options).
struct SliceFormat {
  uint32_t fmt_sel = 0;
  uint32_t rnd_mode = 0;
  bool ftz = false;
};

class ConverterUnit : public sc_core::sc_module {
 public:
  /// `pipe_regs` must be one of kSlicePipeRegs; `queue_depth` bounds the input queue.
  ConverterUnit(sc_core::sc_module_name name, int slices, int pipe_regs, SliceFormat format, sc_core::sc_clock& clock,
                sc_core::sc_signal<bool>& rst_n, size_t queue_depth, size_t output_depth);

  /// Room for `n` more jobs?
  bool can_accept(size_t n = 1) const { return queue_.size() + n <= queue_depth_; }
  void push(const WordJob& job) { queue_.push_back(job); }
  /// Finished results, in completion order; the owner pops them.
  std::deque<WordResult>& results() { return results_; }
  /// Called at each rising edge; `edge` counts edges from 1.
  void cycle(uint64_t edge);
  bool idle() const;
  /// Adds every slice's Verilated model to `file` (slice.h's trace_slice).
  void trace(VerilatedFstSc& file, int levels);

  uint64_t stall_cycles() const { return stall_cycles_; }
  uint64_t busy_cycles() const { return busy_cycles_; }
  int latency_min() const { return latency_min_; }
  int latency_max() const { return latency_max_; }
  uint64_t accepted() const { return accepted_; }
  uint64_t first_accept_edge() const { return first_accept_edge_; }
  uint64_t last_result_edge() const { return last_result_edge_; }

 private:
  struct InFlight {
    uint64_t id;
    uint64_t accept_edge;
    uint32_t tag;
  };
  struct SliceState {
    std::unique_ptr<SliceIo> io;
    std::unique_ptr<sc_core::sc_module> model;
    bool presenting = false;
    WordJob presented;
    std::deque<InFlight> in_flight;
  };
  std::vector<SliceState> slices_;
  SliceFormat format_;
  size_t queue_depth_, output_depth_;
  std::deque<WordJob> queue_;
  std::deque<WordResult> results_;
  uint32_t next_tag_ = 0;
  uint64_t stall_cycles_ = 0, busy_cycles_ = 0, accepted_ = 0;
  uint64_t first_accept_edge_ = 0, last_result_edge_ = 0;
  int latency_min_ = -1, latency_max_ = -1;
};

}  // namespace vapr::sim::detail
