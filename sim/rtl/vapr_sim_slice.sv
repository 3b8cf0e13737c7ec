// vapr_sim_slice: one word-wide converter slice for the SystemC memory-path model (sim/).
//
// A slice converts one 32-bit packed word per cycle between its k = floor(32 / width) FPn
// codes and k FP32 values, for any format of vapr_pkg::FORMATS chosen per operation (the
// rtl/ unit vapr_cast_multi, one per lane; this file adds only the lane glue and the
// pipeline). It is the simulator's wrapper, not a unit of rtl/: the converters are the
// real RTL, the registers are rtl/'s vapr_pipe_stage, placed before the datapath as
// vapr_cast_pipe's PipeConfig BEFORE does, so the latency is NumPipeRegs cycles.
//
//   op_i = 0 (pack, the store path):   lane i of in*_i is an FP32 value; out0_o is the packed
//                                       word (lane 0 in the low bits, unused high bits zero,
//                                       core/include/vapr/core/pack.h); out1..7_o are zero.
//   op_i = 1 (unpack, the load path):  in0_i is a packed word; out*_o are the k FP32 values
//                                       (lanes k..7 are zero).
// Lanes beyond k are ignored on input. Rounding is the format's own (rnd_mode_i, ftz_i);
// stochastic rounding takes its random word from rand*_i, one per lane.
//
// Parameters
//   NumPipeRegs  pipeline registers (0 = combinational)
// Ports
//   clk_i, rst_ni, flush_i      clock, asynchronous active-low reset, synchronous flush
//   fmt_sel_i, rnd_mode_i, ftz_i, op_i   per-operation format select (vapr_pkg::FMT_*)
//   in0_i..in7_i, rand0_i..rand7_i       operands and random words
//   tag_i/tag_o                 caller tag, leaves with its result
//   in_valid_i/in_ready_o, out_valid_o/out_ready_i   handshakes (vapr_pipe_stage rules)
//   busy_o                      some register holds an operation
module vapr_sim_slice #(
  parameter int unsigned NumPipeRegs = 1
) (
  input  logic        clk_i,
  input  logic        rst_ni,
  input  logic        flush_i,
  input  logic [4:0]  fmt_sel_i,
  input  logic [1:0]  rnd_mode_i,
  input  logic        ftz_i,
  input  logic        op_i,
  input  logic [31:0] in0_i, in1_i, in2_i, in3_i, in4_i, in5_i, in6_i, in7_i,
  input  logic [31:0] rand0_i, rand1_i, rand2_i, rand3_i, rand4_i, rand5_i, rand6_i, rand7_i,
  input  logic [15:0] tag_i,
  input  logic        in_valid_i,
  output logic        in_ready_o,
  output logic [31:0] out0_o, out1_o, out2_o, out3_o, out4_o, out5_o, out6_o, out7_o,
  output logic [15:0] tag_o,
  output logic        out_valid_o,
  input  logic        out_ready_i,
  output logic        busy_o
);
  localparam int unsigned LANES = 8;  // the most codes a word holds (width 4)
  localparam int unsigned IW = 5 + 2 + 1 + 1 + 16 + 2 * 32 * LANES;

  // Input registers: stage i drives stg_*[i+1]; stg_*[0] is the slice's input.
  logic [NumPipeRegs:0]        stg_valid, stg_ready;
  logic [(NumPipeRegs+1)*IW-1:0] stg_data;
  assign stg_valid[0] = in_valid_i;
  assign in_ready_o = stg_ready[0];
  assign stg_data[IW-1:0] = {fmt_sel_i, rnd_mode_i, ftz_i, op_i, tag_i,
                             rand7_i, rand6_i, rand5_i, rand4_i, rand3_i, rand2_i, rand1_i, rand0_i,
                             in7_i, in6_i, in5_i, in4_i, in3_i, in2_i, in1_i, in0_i};
  for (genvar i = 0; i < NumPipeRegs; i++) begin : gen_regs
    vapr_pipe_stage #(.Width(IW)) i_stage (
      .clk_i, .rst_ni, .flush_i,
      .in_valid_i(stg_valid[i]), .in_ready_o(stg_ready[i]), .in_data_i(stg_data[IW*i +: IW]),
      .out_valid_o(stg_valid[i+1]), .out_ready_i(stg_ready[i+1]),
      .out_data_o(stg_data[IW*(i+1) +: IW])
    );
  end
  assign out_valid_o = stg_valid[NumPipeRegs];
  assign stg_ready[NumPipeRegs] = out_ready_i;

  logic [4:0]          sel;
  logic [1:0]          rnd;
  logic                ftz, op;
  logic [32*LANES-1:0] rands, ins;
  assign {sel, rnd, ftz, op, tag_o, rands, ins} = stg_data[IW*NumPipeRegs +: IW];

  // Code width of the selected format (vapr_pkg format entry: {E, M, specials, saturate}).
  logic [vapr_pkg::FMT_ENTRY_W-1:0] entry;
  logic [5:0] width;
  logic [31:0] mask;
  assign entry = 32'(sel) < vapr_pkg::NUM_FORMATS
      ? vapr_pkg::FORMATS[vapr_pkg::FMT_ENTRY_W*sel +: vapr_pkg::FMT_ENTRY_W] : '0;
  assign width = 6'd1 + 6'(entry[11:8]) + 6'(entry[7:3]);
  assign mask = 32'((33'd1 << width) - 33'd1);

  // One vapr_cast_multi per lane; lane i is active when (i + 1) * width <= 32.
  logic [32*LANES-1:0] results;
  logic [LANES-1:0]    active;
  for (genvar i = 0; i < LANES; i++) begin : gen_lane
    logic [31:0] operand;
    assign active[i] = 32'(i + 1) * 32'(width) <= 32;
    assign operand = op ? ((ins[31:0] >> (32'(i) * 32'(width))) & mask) : ins[32*i +: 32];
    vapr_cast_multi i_cast (
      .fmt_sel_i(sel), .rnd_mode_i(rnd), .ftz_i(ftz), .op_i(op), .operand_i(operand),
      .rand_i(rands[32*i +: 32]), .result_o(results[32*i +: 32])
    );
  end

  logic [31:0] packed_word;
  always_comb begin
    packed_word = '0;
    for (int i = 0; i < LANES; i++)
      if (active[i]) packed_word = packed_word | (results[32*i +: 32] << (32'(i) * 32'(width)));
  end
  logic [32*LANES-1:0] outs;
  always_comb begin
    outs = '0;
    if (op) begin
      for (int i = 0; i < LANES; i++) if (active[i]) outs[32*i +: 32] = results[32*i +: 32];
    end else begin
      outs[31:0] = packed_word;
    end
  end
  assign {out7_o, out6_o, out5_o, out4_o, out3_o, out2_o, out1_o, out0_o} = outs;

  always_comb begin
    busy_o = 1'b0;
    for (int i = 1; i <= NumPipeRegs; i++) busy_o = busy_o || stg_valid[i];
  end

  // verilator lint_off UNUSED
  logic unused;
  assign unused = ^{entry[2:0], clk_i, rst_ni, flush_i};
  // verilator lint_on UNUSED
endmodule
