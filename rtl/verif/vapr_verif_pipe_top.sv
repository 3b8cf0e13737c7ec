// vapr_verif_pipe_top: five vapr_cast_pipe units for the handshake tests (Verilated with
// FST tracing; small, so tracing costs the large models nothing). Instance i uses the bits
// [32*i +: 32] / [16*i +: 16] / [i] of the flattened ports:
//   0: encode fp16      NumPipeRegs 0 (combinational)
//   1: encode e4m3fn    NumPipeRegs 1, AFTER
//   2: encode e2m1fn:sr NumPipeRegs 2, BEFORE (the random word travels with its operand)
//   3: decode e5m2      NumPipeRegs 3, DISTRIBUTED
//   4: encode e5m2      NumPipeRegs 3, RETIMED (one shift register, one enable)
// Simulation only.
module vapr_verif_pipe_top (
  input  logic         clk_i,
  input  logic         rst_ni,
  input  logic         flush_i,
  input  logic [159:0] operand_i,
  input  logic [159:0] rand_i,
  input  logic [79:0]  tag_i,
  input  logic [4:0]   in_valid_i,
  output logic [4:0]   in_ready_o,
  output logic [159:0] result_o,
  output logic [79:0]  tag_o,
  output logic [4:0]   out_valid_o,
  input  logic [4:0]   out_ready_i,
  output logic [4:0]   busy_o
);
  // {E, M, specials, saturate, rounding, direction, regs, config}
  localparam int unsigned E[5] = '{5, 4, 2, 5, 5};
  localparam int unsigned M[5] = '{10, 3, 1, 2, 2};
  localparam int unsigned SPEC[5] = '{0, 1, 2, 0, 0};
  localparam bit SAT[5] = '{1'b0, 1'b1, 1'b1, 1'b1, 1'b1};
  localparam int unsigned RND[5] = '{0, 0, 2, 0, 0};
  localparam bit DIR[5] = '{1'b0, 1'b0, 1'b0, 1'b1, 1'b0};
  localparam int unsigned REGS[5] = '{0, 1, 2, 3, 3};
  localparam int unsigned CFG[5] = '{0, 1, 0, 2, 3};
  for (genvar i = 0; i < 5; i++) begin : gen_unit
    vapr_cast_pipe #(
      .ExpBits(E[i]), .ManBits(M[i]), .Specials(SPEC[i]), .Saturate(SAT[i]), .Rounding(RND[i]),
      .FlushSubnormals(1'b0), .Direction(DIR[i]), .NumPipeRegs(REGS[i]), .PipeConfig(CFG[i]),
      .TagWidth(16)
    ) i_cast (
      .clk_i, .rst_ni, .flush_i,
      .operand_i(operand_i[32*i +: 32]), .rand_i(rand_i[32*i +: 32]), .tag_i(tag_i[16*i +: 16]),
      .in_valid_i(in_valid_i[i]), .in_ready_o(in_ready_o[i]),
      .result_o(result_o[32*i +: 32]), .tag_o(tag_o[16*i +: 16]),
      .out_valid_o(out_valid_o[i]), .out_ready_i(out_ready_i[i]), .busy_o(busy_o[i]));
  end
endmodule
