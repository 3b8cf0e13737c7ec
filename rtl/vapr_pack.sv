// vapr_pack: encodes k = floor(32 / width) FP32 lanes and packs their codes into one word.
//
// Lane i's code occupies word bits [i*W, (i+1)*W), W = 1 + E + M, so lane 0 sits in the
// least significant bits; the 32 - k*W high bits are zero (core/include/vapr/core/pack.h).
// Built from k vapr_encode units.
//
// Parameters: as vapr_encode (ExpBits, ManBits, Specials, Saturate, Rounding, FlushSubnormals).
// Ports
//   fp32_i   k FP32 values, lane i at [32*i +: 32]
//   rand_i   k random words for stochastic rounding, lane i at [32*i +: 32]
//   word_o   the packed word
module vapr_pack #(
  parameter int unsigned ExpBits = 4,
  parameter int unsigned ManBits = 3,
  parameter int unsigned Specials = vapr_pkg::SPECIALS_NANONLY,
  parameter bit Saturate = 1'b1,
  parameter int unsigned Rounding = vapr_pkg::RND_RNE,
  parameter bit FlushSubnormals = 1'b0
) (
  input  logic [32*(32/(1+ExpBits+ManBits))-1:0] fp32_i,
  input  logic [32*(32/(1+ExpBits+ManBits))-1:0] rand_i,
  output logic [31:0]                            word_o
);
  localparam int unsigned W = 1 + ExpBits + ManBits;
  localparam int unsigned LANES = 32 / W;

  logic [LANES*W-1:0] codes;
  for (genvar lane = 0; lane < LANES; lane++) begin : gen_lane
    vapr_encode #(
      .ExpBits(ExpBits), .ManBits(ManBits), .Specials(Specials), .Saturate(Saturate),
      .Rounding(Rounding), .FlushSubnormals(FlushSubnormals)
    ) i_encode (
      .fp32_i(fp32_i[32*lane +: 32]),
      .rand_i(rand_i[32*lane +: 32]),
      .code_o(codes[W*lane +: W])
    );
  end
  assign word_o = 32'(codes);
endmodule
