// ConverterUnit: schedules words onto Verilated slices with the valid/ready rules of
// rtl/vapr_pipe_stage (a transfer happens at an edge where valid and ready were both high).
#include "converter_unit.h"

#include <fmt/format.h>

#include <stdexcept>
#include <string>

namespace vapr::sim::detail {

ConverterUnit::ConverterUnit(sc_core::sc_module_name name, int slices, int pipe_regs, SliceFormat format,
                             sc_core::sc_clock& clock, sc_core::sc_signal<bool>& rst_n, size_t queue_depth,
                             size_t output_depth)
    : sc_core::sc_module(name), format_(format), queue_depth_(queue_depth), output_depth_(output_depth) {
  slices_.resize(static_cast<size_t>(slices));
  for (int i = 0; i < slices; ++i) {
    SliceState& s = slices_[static_cast<size_t>(i)];
    s.io = std::make_unique<SliceIo>();
    const std::string slice_name = fmt::format("slice{}", i);
    s.model = make_slice(slice_name.c_str(), pipe_regs, clock, rst_n, *s.io);
    if (!s.model) throw std::logic_error(fmt::format("no slice model with {} pipeline registers", pipe_regs));
    s.io->fmt_sel.write(format.fmt_sel);
    s.io->rnd_mode.write(format.rnd_mode);
    s.io->ftz.write(format.ftz);
  }
}

void ConverterUnit::trace(VerilatedFstSc& file, int levels) {
  for (SliceState& s : slices_) trace_slice(*s.model, file, levels);
}

bool ConverterUnit::idle() const {
  if (!queue_.empty()) return false;
  for (const SliceState& s : slices_)
    if (s.presenting || !s.in_flight.empty()) return false;
  return true;
}

void ConverterUnit::cycle(uint64_t edge) {
  bool busy = false;
  // Sample the cycle this edge ends (acceptance first: with no registers an operation
  // is accepted and finished at the same edge).
  for (SliceState& s : slices_) {
    SliceIo& io = *s.io;
    if (s.presenting) {
      if (io.in_ready.read()) {
        s.in_flight.push_back({s.presented.id, edge, io.tag_in.read()});
        s.presenting = false;
        if (accepted_++ == 0) first_accept_edge_ = edge;
        busy = true;
      } else {
        ++stall_cycles_;  // an operation waits at a stalled input
      }
    }
    if (io.out_valid.read() && io.out_ready.read()) {
      if (s.in_flight.empty()) throw std::logic_error("converter slice produced an unexpected result");
      const InFlight f = s.in_flight.front();
      s.in_flight.pop_front();
      if (io.tag_out.read() != f.tag) throw std::logic_error("converter slice returned results out of order");
      WordResult r;
      for (int i = 0; i < 8; ++i) r.lanes[static_cast<size_t>(i)] = io.out[static_cast<size_t>(i)].read();
      r.id = f.id;
      r.latency = static_cast<int>(edge - f.accept_edge);
      if (latency_min_ < 0 || r.latency < latency_min_) latency_min_ = r.latency;
      if (r.latency > latency_max_) latency_max_ = r.latency;
      last_result_edge_ = edge;
      results_.push_back(r);
      busy = true;
    } else if (io.out_valid.read()) {
      ++stall_cycles_;  // a result waits for the consumer
    }
    if (!s.in_flight.empty()) busy = true;
  }
  if (busy) ++busy_cycles_;
  // Drive the next cycle.
  size_t reserved = results_.size();
  for (SliceState& s : slices_) {
    SliceIo& io = *s.io;
    if (!s.presenting && !queue_.empty()) {
      s.presented = queue_.front();
      queue_.pop_front();
      s.presenting = true;
      io.op.write(s.presented.unpack);
      for (int i = 0; i < 8; ++i) io.in[static_cast<size_t>(i)].write(s.presented.lanes[static_cast<size_t>(i)]);
      io.tag_in.write(next_tag_);
      next_tag_ = (next_tag_ + 1) & 0xFFFFu;
    }
    io.in_valid.write(s.presenting);
    const bool room = reserved < output_depth_;
    io.out_ready.write(room);
    if (room) ++reserved;
  }
}

}  // namespace vapr::sim::detail
