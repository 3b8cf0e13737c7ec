// vapr_unpack: splits one packed word into k = floor(32 / width) codes and decodes each.
//
// Lane i's code is word bits [i*W, (i+1)*W), W = 1 + E + M (lane 0 in the least significant
// bits); the unused high bits are ignored (core/include/vapr/core/pack.h). Built from k
// vapr_decode units.
//
// Parameters: as vapr_decode (ExpBits, ManBits, Specials).
// Ports
//   word_i   the packed word
//   fp32_o   k FP32 values, lane i at [32*i +: 32]
module vapr_unpack #(
  parameter int unsigned ExpBits = 4,
  parameter int unsigned ManBits = 3,
  parameter int unsigned Specials = vapr_pkg::SPECIALS_NANONLY
) (
  input  logic [31:0]                            word_i,
  output logic [32*(32/(1+ExpBits+ManBits))-1:0] fp32_o
);
  localparam int unsigned W = 1 + ExpBits + ManBits;
  localparam int unsigned LANES = 32 / W;

  for (genvar lane = 0; lane < LANES; lane++) begin : gen_lane
    vapr_decode #(.ExpBits(ExpBits), .ManBits(ManBits), .Specials(Specials)) i_decode (
      .code_i(word_i[W*lane +: W]),
      .fp32_o(fp32_o[32*lane +: 32])
    );
  end

  // verilator lint_off UNUSED
  logic unused;
  assign unused = ^word_i;  // high bits beyond k*W carry no lane
  // verilator lint_on UNUSED
endmodule
