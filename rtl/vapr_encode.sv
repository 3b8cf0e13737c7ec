// vapr_encode: FP32 -> FPn converter for one fixed format (combinational).
//
// Bit-exact with vapr::core::fp32_to_fpn (core/include/vapr/core/convert.h), whose file
// comment defines every rule implemented here. Shaped like berkeley-hardfloat:
//   unpack   FP32 fields -> sign, 24-bit significand (hidden bit explicit), flags;
//   round    align the significand to the target quantum 2^q, q = max(lead, emin) - M, by a
//            right shift of u = max(0, emin - lead) beyond the fixed M-bit position, keeping
//            a 32-bit window below the kept LSB plus a sticky bit; round the kept bits
//            (nearest-even / toward zero / stochastic: carry out of window + rand_i);
//   pack     magnitude = (base exponent << M) + rounded significand (the rounding carry
//            walks into the exponent field), then overflow, subnormal flush (tested after
//            rounding) and the special inputs (NaN, Inf, zero) override it.
// An FP32 subnormal input needs no normalisation: FP32's emin (-126) is at or below every
// target's emin, so max(lead, emin) is the same with the unnormalised exponent -126.
//
// Parameters
//   ExpBits          E, 1..8
//   ManBits          M, 1..23
//   Specials         vapr_pkg::SPECIALS_IEEE / _NANONLY / _FINITE
//   Saturate         1: overflow (and Inf inputs) -> largest finite; 0: Inf (ieee) or NaN
//                    (nanonly); finite formats must saturate
//   Rounding         vapr_pkg::RND_RNE / _RTZ / _SR
//   FlushSubnormals  1: results that are subnormal after rounding become a signed zero
// Ports
//   fp32_i   FP32 bit pattern to convert
//   rand_i   random word for stochastic rounding (unused otherwise)
//   code_o   the FPn code: sign at bit E+M, exponent field, mantissa field
module vapr_encode #(
  parameter int unsigned ExpBits = 4,
  parameter int unsigned ManBits = 3,
  parameter int unsigned Specials = vapr_pkg::SPECIALS_NANONLY,
  parameter bit Saturate = 1'b1,
  parameter int unsigned Rounding = vapr_pkg::RND_RNE,
  parameter bit FlushSubnormals = 1'b0
) (
  input  logic [31:0]              fp32_i,
  input  logic [31:0]              rand_i,
  output logic [ExpBits+ManBits:0] code_o
);
  localparam int unsigned MAG_W = ExpBits + ManBits;  // code bits without the sign
  localparam int unsigned BIAS = (1 << (ExpBits - 1)) - 1;
  localparam int unsigned EXP_MAX = (1 << ExpBits) - 1;
  localparam int unsigned ALL_ONES = (1 << MAG_W) - 1;
  localparam int unsigned MAX_FINITE =
      (Specials == vapr_pkg::SPECIALS_IEEE) ? (EXP_MAX << ManBits) - 1 :
      (Specials == vapr_pkg::SPECIALS_NANONLY) ? ALL_ONES - 1 : ALL_ONES;
  // What overflow and Inf go to when not saturating: Inf (ieee) or the NaN (nanonly).
  localparam int unsigned SPECIAL_MAG =
      (Specials == vapr_pkg::SPECIALS_IEEE) ? (EXP_MAX << ManBits) : ALL_ONES;
  // Finite overflow goes to Inf/NaN only with !Saturate, not toward zero, and a special code.
  localparam bit OVF_TO_SPECIAL = !Saturate && (Rounding != vapr_pkg::RND_RTZ) &&
                                  (Specials != vapr_pkg::SPECIALS_FINITE);
  localparam bit INF_TO_SPECIAL = !Saturate && (Specials != vapr_pkg::SPECIALS_FINITE);
  localparam int unsigned XW = ManBits + 33;  // kept bits (M+1) + 32-bit window
  localparam int unsigned SW = ManBits + 10;  // magnitude before the overflow test

`ifndef SYNTHESIS
  initial begin
    if (ExpBits < 1 || ExpBits > 8 || ManBits < 1 || ManBits > 23)
      $fatal(1, "vapr_encode: need 1 <= ExpBits <= 8 and 1 <= ManBits <= 23");
    if (Specials > vapr_pkg::SPECIALS_FINITE || Rounding > vapr_pkg::RND_SR)
      $fatal(1, "vapr_encode: bad Specials or Rounding encoding");
    if (Specials == vapr_pkg::SPECIALS_FINITE && !Saturate)
      $fatal(1, "vapr_encode: a finite format has no Inf or NaN, it must saturate");
    if (ExpBits == 8 && Specials != vapr_pkg::SPECIALS_IEEE)
      $fatal(1, "vapr_encode: E = 8 needs ieee specials");
    if (Specials == vapr_pkg::SPECIALS_IEEE && ExpBits < 2)
      $fatal(1, "vapr_encode: ieee specials need E >= 2");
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

  // t = biased target exponent of the input's binade + 127 (subnormal inputs use -126).
  logic [8:0] t_plus;
  logic       normal_out;
  logic [8:0] base_exp;  // exponent field - 1 of the result's binade (0 when subnormal)
  logic [7:0] u;         // extra right shift below the normal-range position
  assign t_plus = {1'b0, exp_zero ? 8'd1 : exp_in} + 9'(BIAS);
  assign normal_out = t_plus >= 9'd128;
  assign base_exp = normal_out ? t_plus - 9'd128 : 9'd0;
  assign u = normal_out ? 8'd0 : 8'd128 - t_plus[7:0];

  // ---- round ----
  logic [XW-1:0] x, x_sh, lost_mask;
  logic          sticky;
  logic [ManBits:0] kept;
  logic [31:0]   window;
  assign x = {~exp_zero, frac, (ManBits + 9)'(0)};
  assign x_sh = x >> u;
  assign lost_mask = ~({XW{1'b1}} << u);
  assign sticky = |(x & lost_mask);
  assign kept = x_sh[XW-1:32];
  assign window = x_sh[31:0];

  logic round_up;
  generate
    if (Rounding == vapr_pkg::RND_RNE) begin : gen_rne
      assign round_up = window[31] && ((|window[30:0]) || sticky || kept[0]);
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

  logic [ManBits+1:0] sig;
  logic [SW-1:0]      mag;
  logic               is_sub, overflow;
  assign sig = {1'b0, kept} + (ManBits + 2)'(round_up);
  assign mag = {1'b0, base_exp, ManBits'(0)} + SW'(sig);
  assign is_sub = mag[SW-1:ManBits] == '0;
  assign overflow = mag > SW'(MAX_FINITE);

  // ---- pack ----
  logic [MAG_W-1:0] nan_mag, inf_mag, finite_mag, mag_out;
  logic             sign_out;
  generate
    if (Specials == vapr_pkg::SPECIALS_IEEE) begin : gen_nan_ieee
      // sign | all-ones exponent | quiet bit | top M-1 payload bits
      if (ManBits > 1) begin : gen_payload
        assign nan_mag = {ExpBits'(EXP_MAX), 1'b1, frac[21-:(ManBits-1)]};
      end else begin : gen_no_payload
        assign nan_mag = {ExpBits'(EXP_MAX), 1'b1};
      end
    end else begin : gen_nan_other
      assign nan_mag = (Specials == vapr_pkg::SPECIALS_NANONLY) ? MAG_W'(ALL_ONES) :
                                                                  MAG_W'(MAX_FINITE);
    end
  endgenerate
  assign inf_mag = INF_TO_SPECIAL ? MAG_W'(SPECIAL_MAG) : MAG_W'(MAX_FINITE);
  assign finite_mag = (FlushSubnormals && is_sub) ? '0 :
                      overflow ? (OVF_TO_SPECIAL ? MAG_W'(SPECIAL_MAG) : MAG_W'(MAX_FINITE)) :
                      mag[MAG_W-1:0];

  always_comb begin
    sign_out = sign;
    if (is_nan) begin
      mag_out = nan_mag;
      if (Specials == vapr_pkg::SPECIALS_FINITE) sign_out = 1'b0;  // +max (CUDA FP6/FP4)
    end else if (is_inf) begin
      mag_out = inf_mag;
    end else if (is_zero) begin
      mag_out = '0;
    end else begin
      mag_out = finite_mag;
    end
  end
  assign code_o = {sign_out, mag_out};

  // Bits some parameterisations do not use.
  // verilator lint_off UNUSED
  logic unused;
  assign unused = ^{rand_i, sticky, window, kept, frac, mag};
  // verilator lint_on UNUSED
endmodule
