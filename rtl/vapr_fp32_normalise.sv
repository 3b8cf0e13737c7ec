// vapr_fp32_normalise: FP32 bits -> sign, unbiased exponent and normalised 24-bit significand.
//
// The FP32 arithmetic units (vapr_fp32_mul, vapr_fp32_div) and the NVFP4 element encoder work
// on significands with their leading one at bit 23, so a subnormal input is normalised here:
// its leading one at bit `lead` of the fraction becomes the hidden bit and its exponent is
// lead - 149 (the value is frac * 2^-149). Zero gives sig_o = 0; Inf and NaN give exponent 128
// and the fraction behind a hidden one, and are flagged so that callers override them.
//
// Ports
//   fp32_i                  FP32 bit pattern
//   sign_o                  its sign bit
//   exp_o                   exponent of the leading one, two's complement (-149 .. 128)
//   sig_o                   significand, leading one at bit 23 (0 for a zero)
//   zero_o, inf_o, nan_o    the special classes
module vapr_fp32_normalise (
  input  logic [31:0]       fp32_i,
  output logic              sign_o,
  output logic signed [11:0] exp_o,
  output logic [23:0]       sig_o,
  output logic              zero_o,
  output logic              inf_o,
  output logic              nan_o
);
  logic [7:0]  exp_field;
  logic [22:0] frac;
  assign {sign_o, exp_field, frac} = fp32_i;

  logic [4:0] lead;  // leading one of a subnormal's fraction
  always_comb begin
    lead = 5'd0;
    for (int b = 0; b < 23; b++)
      if (frac[b]) lead = 5'(b);
  end

  assign zero_o = exp_field == 8'd0 && frac == 23'd0;
  assign inf_o = exp_field == 8'hFF && frac == 23'd0;
  assign nan_o = exp_field == 8'hFF && frac != 23'd0;
  assign exp_o = (exp_field != 8'd0) ? 12'(exp_field) - 12'sd127 : 12'(lead) - 12'sd149;
  assign sig_o = (exp_field != 8'd0) ? {1'b1, frac} : ({1'b0, frac} << (5'd23 - lead));
endmodule
