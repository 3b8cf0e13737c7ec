// vapr_fp32_div: FP32 division a / b, round to nearest even (combinational).
//
// IEEE 754 binary32 division as a C++ `float` division on an x86-64 host computes it
// (subnormal inputs and results, no flush to zero), for vapr_nvfp4_quant's scale, whose
// recipe (core/include/vapr/core/block_convert.h) divides twice in FP32. Both significands
// are normalised (vapr_fp32_normalise), so their quotient lies in (1/2, 2); a restoring
// divider takes 27 quotient bits of sig_a * 2^26 / sig_b, one per row (compare and subtract
// a 25-bit remainder), which leaves 24 kept bits, a guard bit and one more even when the
// quotient is below 1, and the final remainder is the sticky bit. vapr_fp32_round rounds.
// Specials: NaN (any NaN operand, 0/0, Inf/Inf) is the quiet NaN 0x7FC00000 (IEEE leaves
// the payload open; vapr's units write this one); x/0 and Inf/x are Inf and x/Inf is zero,
// signed by the XOR of the operands' signs.
//
// Ports
//   a_i, b_i   FP32 bit patterns, dividend and divisor
//   q_o        the FP32 quotient
module vapr_fp32_div (
  input  logic [31:0] a_i,
  input  logic [31:0] b_i,
  output logic [31:0] q_o
);
  logic               sign_a, sign_b, zero_a, zero_b, inf_a, inf_b, nan_a, nan_b;
  logic signed [11:0] exp_a, exp_b;
  logic [23:0]        sig_a, sig_b;
  vapr_fp32_normalise i_norm_a (
    .fp32_i(a_i), .sign_o(sign_a), .exp_o(exp_a), .sig_o(sig_a), .zero_o(zero_a), .inf_o(inf_a), .nan_o(nan_a));
  vapr_fp32_normalise i_norm_b (
    .fp32_i(b_i), .sign_o(sign_b), .exp_o(exp_b), .sig_o(sig_b), .zero_o(zero_b), .inf_o(inf_b), .nan_o(nan_b));

  // Restoring division: the partial remainder stays below 2 * sig_b < 2^25. Each row always
  // subtracts and keeps the difference when it did not borrow (a mux on values, not a
  // subtraction under a condition, which Yosys's resource sharing would search).
  logic [26:0] quot;
  logic [24:0] rem;
  always_comb begin
    rem = {1'b0, sig_a};
    for (int i = 26; i >= 0; i--) begin
      logic [25:0] diff;
      diff = {1'b0, rem} - {2'b0, sig_b};
      quot[i] = !diff[25];
      rem = quot[i] ? diff[24:0] : rem;
      if (i > 0) rem = rem << 1;
    end
  end

  // A quotient below 1 has its leading one at bit 25: one place up, one power of two down.
  logic               high;
  logic [26:0]        sig_q;
  logic signed [11:0] exp_q;
  logic               sign_q;
  logic [31:0]        rounded;
  assign high = quot[26];
  assign sig_q = high ? quot : {quot[25:0], 1'b0};
  assign exp_q = exp_a - exp_b - (high ? 12'sd0 : 12'sd1);
  assign sign_q = sign_a ^ sign_b;
  vapr_fp32_round #(.SigBits(27)) i_round (
    .sign_i(sign_q), .exp_i(exp_q), .sig_i(sig_q), .sticky_i(rem != 25'd0), .fp32_o(rounded));

  always_comb begin
    if (nan_a || nan_b || (zero_a && zero_b) || (inf_a && inf_b)) q_o = 32'h7FC00000;
    else if (inf_a || zero_b) q_o = {sign_q, 31'h7F800000};
    else if (zero_a || inf_b) q_o = {sign_q, 31'd0};
    else q_o = rounded;
  end
endmodule
