// vapr_encode_m0: FP32 -> EkM0 converter, a format with no mantissa bits (combinational).
//
// Bit-exact with vapr::core::fp32_to_fpn for M = 0. Such a format holds only signed zero and
// the powers of two 2^(c - bias) for codes c = 1..max, so the converter is an exponent
// datapath with a one-bit rounding decision, not vapr_encode with its mantissa removed:
//   unpack   FP32 fields -> sign, exponent, 23-bit fraction, flags;
//   round    code c = the input's biased target exponent t (or 0 below the smallest power,
//            where the input is shifted u = 1 - t places into a 32-bit window below the
//            smallest power's position, plus a sticky bit); up by one as nearest-even /
//            toward zero / stochastic decide. The tie parity is that of the code below,
//            i.e. of the exponent field: with M = 0 the lowest kept bit is the hidden bit,
//            which is 1 for every nonzero code, so it cannot break ties (the bug this unit's
//            separate rounder exists to avoid);
//   pack     overflow past the largest code, then the special inputs (NaN, Inf, zero).
// There are no subnormal codes (exponent field 0 is zero alone), so a flush never changes a
// result; FlushSubnormals is accepted for a uniform parameter set. The M >= 1 formats keep
// vapr_encode, whose exhaustive verification and synthesis results this unit leaves alone.
//
// Parameters
//   ExpBits          E, 1..7 (E8M0 is the OCP MX scale, unsigned: vapr_block_quant's job)
//   Specials         vapr_pkg::SPECIALS_NANONLY (E >= 2: all-ones is NaN) / _FINITE; IEEE
//                    specials need a mantissa for NaN, so M = 0 has none
//   Saturate         1: overflow (and Inf inputs) -> largest finite; 0: NaN (nanonly only)
//   Rounding         vapr_pkg::RND_RNE / _RTZ / _SR
//   FlushSubnormals  accepted, no effect (see above)
// Ports
//   fp32_i   FP32 bit pattern to convert
//   rand_i   random word for stochastic rounding (unused otherwise)
//   code_o   the code: sign at bit E, exponent field below it
module vapr_encode_m0 #(
  parameter int unsigned ExpBits = 4,
  parameter int unsigned Specials = vapr_pkg::SPECIALS_FINITE,
  parameter bit Saturate = 1'b1,
  parameter int unsigned Rounding = vapr_pkg::RND_RNE,
  parameter bit FlushSubnormals = 1'b0
) (
  input  logic [31:0]      fp32_i,
  input  logic [31:0]      rand_i,
  output logic [ExpBits:0] code_o
);
  localparam int unsigned BIAS = (1 << (ExpBits - 1)) - 1;
  localparam int unsigned ALL_ONES = (1 << ExpBits) - 1;
  localparam int unsigned MAX_FINITE = (Specials == vapr_pkg::SPECIALS_NANONLY) ? ALL_ONES - 1 : ALL_ONES;
  // Finite overflow goes to NaN only with !Saturate, not toward zero, and a NaN code.
  localparam bit OVF_TO_NAN = !Saturate && (Rounding != vapr_pkg::RND_RTZ) &&
                              (Specials == vapr_pkg::SPECIALS_NANONLY);
  localparam bit INF_TO_NAN = !Saturate && (Specials == vapr_pkg::SPECIALS_NANONLY);

`ifndef SYNTHESIS
  initial begin
    if (ExpBits < 1 || ExpBits > 7) $fatal(1, "vapr_encode_m0: need 1 <= ExpBits <= 7");
    if (Specials != vapr_pkg::SPECIALS_NANONLY && Specials != vapr_pkg::SPECIALS_FINITE)
      $fatal(1, "vapr_encode_m0: M = 0 has nanonly or finite specials only");
    if (Specials == vapr_pkg::SPECIALS_NANONLY && ExpBits < 2)
      $fatal(1, "vapr_encode_m0: nanonly specials need E >= 2");
    if (Specials == vapr_pkg::SPECIALS_FINITE && !Saturate)
      $fatal(1, "vapr_encode_m0: a finite format has no NaN, it must saturate");
    if (Rounding > vapr_pkg::RND_SR) $fatal(1, "vapr_encode_m0: bad Rounding encoding");
  end
`endif

  // ---- unpack ----
  logic        sign;
  logic [7:0]  exp_in;
  logic [22:0] frac;
  assign {sign, exp_in, frac} = fp32_i;
  logic exp_zero, exp_ones, frac_zero, is_nan, is_inf, is_zero;
  assign exp_zero = exp_in == 8'd0;
  assign exp_ones = &exp_in;
  assign frac_zero = frac == 23'd0;
  assign is_nan = exp_ones && !frac_zero;
  assign is_inf = exp_ones && frac_zero;
  assign is_zero = exp_zero && frac_zero;

  // t + 127, t = the biased target exponent of the input's binade (FP32 subnormals use -126).
  logic [8:0] t_plus;
  logic       at_least_one;  // t >= 1: the code below the input is t itself
  logic [8:0] code_below;
  logic [7:0] u;             // t <= 0: places below the smallest power's position, 1 - t
  assign t_plus = {1'b0, exp_zero ? 8'd1 : exp_in} + 9'(BIAS);
  assign at_least_one = t_plus >= 9'd128;
  assign code_below = at_least_one ? t_plus - 9'd127 : 9'd0;
  assign u = at_least_one ? 8'd0 : 8'd128 - t_plus[7:0];

  // ---- round ----
  // The significand with the code-below position at bit 32 and a 32-bit window under it.
  logic [32:0] x, x_sh, lost_mask;
  logic        sticky;
  logic [31:0] window;
  assign x = {~exp_zero, frac, 9'd0};
  assign x_sh = x >> u;  // zero once u > 32
  assign lost_mask = ~({33{1'b1}} << u);
  assign sticky = |(x & lost_mask);
  assign window = x_sh[31:0];

  logic round_up;
  generate
    if (Rounding == vapr_pkg::RND_RNE) begin : gen_rne
      // A tie goes to the even code: up only from an odd exponent field.
      assign round_up = window[31] && ((|window[30:0]) || sticky || code_below[0]);
    end else if (Rounding == vapr_pkg::RND_SR) begin : gen_sr
      logic [32:0] sum;
      assign sum = {1'b0, window} + {1'b0, rand_i};
      assign round_up = sum[32];
      // verilator lint_off UNUSED
      logic unused_sum;
      assign unused_sum = ^sum[31:0];
      // verilator lint_on UNUSED
    end else begin : gen_rtz
      assign round_up = 1'b0;
    end
  endgenerate

  logic [8:0] mag;
  logic       overflow;
  assign mag = code_below + 9'(round_up);
  assign overflow = mag > 9'(MAX_FINITE);

  // ---- pack ----
  logic [ExpBits-1:0] mag_out;
  logic               sign_out;
  always_comb begin
    sign_out = sign;
    if (is_nan) begin
      if (Specials == vapr_pkg::SPECIALS_NANONLY) begin
        mag_out = ExpBits'(ALL_ONES);
      end else begin
        mag_out = ExpBits'(MAX_FINITE);
        sign_out = 1'b0;  // +max, as the finite formats of core do
      end
    end else if (is_inf) begin
      mag_out = INF_TO_NAN ? ExpBits'(ALL_ONES) : ExpBits'(MAX_FINITE);
    end else if (is_zero) begin
      mag_out = '0;
    end else if (overflow) begin
      mag_out = OVF_TO_NAN ? ExpBits'(ALL_ONES) : ExpBits'(MAX_FINITE);
    end else begin
      mag_out = mag[ExpBits-1:0];
    end
  end
  assign code_o = {sign_out, mag_out};

  // Bits some parameterisations do not use.
  // verilator lint_off UNUSED
  logic unused;
  assign unused = ^{rand_i, sticky, window, x_sh[32], mag, FlushSubnormals};
  // verilator lint_on UNUSED
endmodule
