// vapr_decode_m0: EkM0 -> FP32 converter, a format with no mantissa bits (combinational, exact).
//
// Bit-exact with vapr::core::fpn_to_fp32 for M = 0: code 0 is a signed zero, code c >= 1 is
// 2^(c - bias), an FP32 power of two (exponent field c - bias + 127, mantissa zero); with
// nanonly specials the all-ones code is a quiet FP32 NaN of the same sign. The counterpart of
// vapr_encode_m0 (see there why M = 0 has units of its own).
//
// Parameters
//   ExpBits   E, 1..7
//   Specials  vapr_pkg::SPECIALS_NANONLY (E >= 2) / _FINITE
// Ports
//   code_i   the code (sign at bit E)
//   fp32_o   FP32 bit pattern of its value
module vapr_decode_m0 #(
  parameter int unsigned ExpBits = 4,
  parameter int unsigned Specials = vapr_pkg::SPECIALS_FINITE
) (
  input  logic [ExpBits:0] code_i,
  output logic [31:0]      fp32_o
);
  localparam int unsigned BIAS = (1 << (ExpBits - 1)) - 1;

`ifndef SYNTHESIS
  initial begin
    if (ExpBits < 1 || ExpBits > 7) $fatal(1, "vapr_decode_m0: need 1 <= ExpBits <= 7");
    if (Specials != vapr_pkg::SPECIALS_NANONLY && Specials != vapr_pkg::SPECIALS_FINITE)
      $fatal(1, "vapr_decode_m0: M = 0 has nanonly or finite specials only");
    if (Specials == vapr_pkg::SPECIALS_NANONLY && ExpBits < 2)
      $fatal(1, "vapr_decode_m0: nanonly specials need E >= 2");
  end
`endif

  logic               sign;
  logic [ExpBits-1:0] exp_f;
  assign {sign, exp_f} = code_i;

  logic is_nan;
  assign is_nan = (Specials == vapr_pkg::SPECIALS_NANONLY) && (&exp_f);

  logic [30:0] mag;
  always_comb begin
    if (is_nan) mag = {8'hFF, 23'h400000};
    else if (exp_f == '0) mag = 31'd0;
    else mag = {8'(exp_f) + 8'(127 - BIAS), 23'd0};
  end
  assign fp32_o = {sign, mag};
endmodule
