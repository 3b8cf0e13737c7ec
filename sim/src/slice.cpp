// Binds the Verilated SystemC models of sim/rtl/vapr_sim_slice.sv and rtl/vapr_cast_pipe.sv
// (one class per NumPipeRegs variant) to the signal bundles of slice.h.
#include "slice.h"

#include <verilated_fst_sc.h>

#include <stdexcept>

#include "Vvapr_cast_pipe_p0.h"
#include "Vvapr_cast_pipe_p1.h"
#include "Vvapr_cast_pipe_p3.h"
#include "Vvapr_sim_slice_p0.h"
#include "Vvapr_sim_slice_p1.h"
#include "Vvapr_sim_slice_p2.h"
#include "Vvapr_sim_slice_p4.h"

namespace vapr::sim::detail {
namespace {

template <class V>
std::unique_ptr<sc_core::sc_module> bind_slice(const char* name, sc_core::sc_clock& clock,
                                               sc_core::sc_signal<bool>& rst_n, SliceIo& io) {
  auto v = std::make_unique<V>(name);
  v->clk_i(clock);
  v->rst_ni(rst_n);
  v->flush_i(io.flush);
  v->fmt_sel_i(io.fmt_sel);
  v->rnd_mode_i(io.rnd_mode);
  v->ftz_i(io.ftz);
  v->op_i(io.op);
  v->in0_i(io.in[0]);
  v->in1_i(io.in[1]);
  v->in2_i(io.in[2]);
  v->in3_i(io.in[3]);
  v->in4_i(io.in[4]);
  v->in5_i(io.in[5]);
  v->in6_i(io.in[6]);
  v->in7_i(io.in[7]);
  v->rand0_i(io.rand[0]);
  v->rand1_i(io.rand[1]);
  v->rand2_i(io.rand[2]);
  v->rand3_i(io.rand[3]);
  v->rand4_i(io.rand[4]);
  v->rand5_i(io.rand[5]);
  v->rand6_i(io.rand[6]);
  v->rand7_i(io.rand[7]);
  v->tag_i(io.tag_in);
  v->in_valid_i(io.in_valid);
  v->in_ready_o(io.in_ready);
  v->out0_o(io.out[0]);
  v->out1_o(io.out[1]);
  v->out2_o(io.out[2]);
  v->out3_o(io.out[3]);
  v->out4_o(io.out[4]);
  v->out5_o(io.out[5]);
  v->out6_o(io.out[6]);
  v->out7_o(io.out[7]);
  v->tag_o(io.tag_out);
  v->out_valid_o(io.out_valid);
  v->out_ready_i(io.out_ready);
  v->busy_o(io.busy);
  return v;
}

template <class V>
std::unique_ptr<sc_core::sc_module> bind_cast_pipe(const char* name, sc_core::sc_clock& clock,
                                                   sc_core::sc_signal<bool>& rst_n, CastPipeIo& io) {
  auto v = std::make_unique<V>(name);
  v->clk_i(clock);
  v->rst_ni(rst_n);
  v->flush_i(io.flush);
  v->operand_i(io.operand);
  v->rand_i(io.rand);
  v->tag_i(io.tag_in);
  v->in_valid_i(io.in_valid);
  v->in_ready_o(io.in_ready);
  v->result_o(io.result);
  v->tag_o(io.tag_out);
  v->out_valid_o(io.out_valid);
  v->out_ready_i(io.out_ready);
  v->busy_o(io.busy);
  return v;
}

}  // namespace

std::unique_ptr<sc_core::sc_module> make_slice(const char* name, int pipe_regs, sc_core::sc_clock& clock,
                                               sc_core::sc_signal<bool>& rst_n, SliceIo& io) {
  switch (pipe_regs) {
    case 0: return bind_slice<Vvapr_sim_slice_p0>(name, clock, rst_n, io);
    case 1: return bind_slice<Vvapr_sim_slice_p1>(name, clock, rst_n, io);
    case 2: return bind_slice<Vvapr_sim_slice_p2>(name, clock, rst_n, io);
    case 4: return bind_slice<Vvapr_sim_slice_p4>(name, clock, rst_n, io);
    default: return nullptr;
  }
}

template <class V>
bool trace_if(sc_core::sc_module& slice, VerilatedFstSc& file, int levels) {
  auto* v = dynamic_cast<V*>(&slice);
  if (v) v->trace(&file, levels);
  return v != nullptr;
}

void trace_slice(sc_core::sc_module& slice, VerilatedFstSc& file, int levels) {
  if (!(trace_if<Vvapr_sim_slice_p0>(slice, file, levels) || trace_if<Vvapr_sim_slice_p1>(slice, file, levels) ||
        trace_if<Vvapr_sim_slice_p2>(slice, file, levels) || trace_if<Vvapr_sim_slice_p4>(slice, file, levels)))
    throw std::logic_error("trace_slice: not a model made by make_slice");
}

std::unique_ptr<sc_core::sc_module> make_cast_pipe(const char* name, int pipe_regs, sc_core::sc_clock& clock,
                                                   sc_core::sc_signal<bool>& rst_n, CastPipeIo& io) {
  switch (pipe_regs) {
    case 0: return bind_cast_pipe<Vvapr_cast_pipe_p0>(name, clock, rst_n, io);
    case 1: return bind_cast_pipe<Vvapr_cast_pipe_p1>(name, clock, rst_n, io);
    case 3: return bind_cast_pipe<Vvapr_cast_pipe_p3>(name, clock, rst_n, io);
    default: return nullptr;
  }
}

}  // namespace vapr::sim::detail
