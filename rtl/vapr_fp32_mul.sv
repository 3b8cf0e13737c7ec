// vapr_fp32_mul: FP32 multiplication a * b, round to nearest even (combinational).
//
// IEEE 754 binary32 multiplication as a C++ `float` product on an x86-64 host computes it
// (subnormal inputs and results, no flush to zero), for the NVFP4 units' decode scale and
// decoded values (core/include/vapr/core/block_convert.h). The normalised significands
// (vapr_fp32_normalise) multiply to a 48-bit product in [2^46, 2^48); vapr_fp32_round rounds
// it. Specials: NaN (any NaN operand, 0 * Inf) is the quiet NaN 0x7FC00000; otherwise Inf
// and zero operands give Inf and zero, signed by the XOR of the operands' signs.
//
// Ports
//   a_i, b_i   FP32 bit patterns
//   p_o        the FP32 product
module vapr_fp32_mul (
  input  logic [31:0] a_i,
  input  logic [31:0] b_i,
  output logic [31:0] p_o
);
  logic               sign_a, sign_b, zero_a, zero_b, inf_a, inf_b, nan_a, nan_b;
  logic signed [11:0] exp_a, exp_b;
  logic [23:0]        sig_a, sig_b;
  vapr_fp32_normalise i_norm_a (
    .fp32_i(a_i), .sign_o(sign_a), .exp_o(exp_a), .sig_o(sig_a), .zero_o(zero_a), .inf_o(inf_a), .nan_o(nan_a));
  vapr_fp32_normalise i_norm_b (
    .fp32_i(b_i), .sign_o(sign_b), .exp_o(exp_b), .sig_o(sig_b), .zero_o(zero_b), .inf_o(inf_b), .nan_o(nan_b));

  logic [47:0]        product, sig_p;
  logic               high;
  logic signed [11:0] exp_p;
  logic               sign_p;
  logic [31:0]        rounded;
  assign product = 48'(sig_a) * 48'(sig_b);
  assign high = product[47];
  assign sig_p = high ? product : {product[46:0], 1'b0};
  assign exp_p = exp_a + exp_b + (high ? 12'sd1 : 12'sd0);
  assign sign_p = sign_a ^ sign_b;
  vapr_fp32_round #(.SigBits(48)) i_round (
    .sign_i(sign_p), .exp_i(exp_p), .sig_i(sig_p), .sticky_i(1'b0), .fp32_o(rounded));

  always_comb begin
    if (nan_a || nan_b || (inf_a && zero_b) || (zero_a && inf_b)) p_o = 32'h7FC00000;
    else if (inf_a || inf_b) p_o = {sign_p, 31'h7F800000};
    else if (zero_a || zero_b) p_o = {sign_p, 31'd0};
    else p_o = rounded;
  end
endmodule
