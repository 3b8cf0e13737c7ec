// SystemC bindings of the Verilated RTL: one word slice (sim/rtl/vapr_sim_slice.sv: rtl/'s
// vapr_cast_multi lanes behind vapr_pipe_stage registers) with its clock, reset and
// valid/ready signals, created for a NumPipeRegs value chosen at run time.
//
// Verilator fixes parameters at build time, so sim/CMakeLists.txt Verilates one model per
// NumPipeRegs in VAPR_SIM_PIPE_REGS; make_slice() picks the matching class. SystemC-only.
#pragma once

#include <systemc>

#include <array>
#include <cstdint>
#include <memory>

class VerilatedFstSc;

namespace vapr::sim::detail {

/// The signals around one slice; the caller drives inputs and samples outputs at the
/// rising clock edge (values read there are those of the cycle that edge ends).
struct SliceIo {
  sc_core::sc_signal<bool> flush{"flush"}, ftz{"ftz"}, op{"op"};
  sc_core::sc_signal<bool> in_valid{"in_valid"}, in_ready{"in_ready"};
  sc_core::sc_signal<bool> out_valid{"out_valid"}, out_ready{"out_ready"}, busy{"busy"};
  sc_core::sc_signal<uint32_t> fmt_sel{"fmt_sel"}, rnd_mode{"rnd_mode"};
  sc_core::sc_signal<uint32_t> tag_in{"tag_in"}, tag_out{"tag_out"};
  std::array<sc_core::sc_signal<uint32_t>, 8> in, rand, out;
};

/// NumPipeRegs values with a Verilated slice model.
inline constexpr std::array<int, 4> kSlicePipeRegs = {0, 1, 2, 4};

/// Creates the Verilated slice for `pipe_regs` and binds it to `io`; nullptr when that
/// variant was not built.
std::unique_ptr<sc_core::sc_module> make_slice(const char* name, int pipe_regs, sc_core::sc_clock& clock,
                                               sc_core::sc_signal<bool>& rst_n, SliceIo& io);

/// Adds a model made by make_slice() to `file` (every signal, `levels` scopes deep). Call after
/// elaboration and before the file is opened.
void trace_slice(sc_core::sc_module& slice, VerilatedFstSc& file, int levels);

/// The signals around rtl/vapr_cast_pipe (TagWidth 16).
struct CastPipeIo {
  sc_core::sc_signal<bool> flush{"flush"}, in_valid{"in_valid"}, in_ready{"in_ready"};
  sc_core::sc_signal<bool> out_valid{"out_valid"}, out_ready{"out_ready"}, busy{"busy"};
  sc_core::sc_signal<uint32_t> operand{"operand"}, rand{"rand"}, tag_in{"tag_in"};
  sc_core::sc_signal<uint32_t> result{"result"}, tag_out{"tag_out"};
};

/// NumPipeRegs values with a Verilated vapr_cast_pipe model.
inline constexpr std::array<int, 3> kCastPipeRegs = {0, 1, 3};

std::unique_ptr<sc_core::sc_module> make_cast_pipe(const char* name, int pipe_regs, sc_core::sc_clock& clock,
                                                   sc_core::sc_signal<bool>& rst_n, CastPipeIo& io);

}  // namespace vapr::sim::detail
