// vapr_decode: FPn -> FP32 converter for one fixed format (combinational, exact).
//
// Bit-exact with vapr::core::fpn_to_fp32: every FPn value is an FP32 value. Subnormal codes
// are normalised (leading-one search) except for E = 8, whose subnormals are FP32
// subnormals; an Inf code gives FP32 Inf; a NaN code gives a quiet FP32 NaN with the same
// sign and the code's mantissa at the top of the FP32 mantissa (nanonly: no payload).
//
// Parameters
//   ExpBits   E, 1..8
//   ManBits   M, 1..23
//   Specials  vapr_pkg::SPECIALS_IEEE / _NANONLY / _FINITE
// Ports
//   code_i   FPn code (sign at bit E+M)
//   fp32_o   FP32 bit pattern of its value
module vapr_decode #(
  parameter int unsigned ExpBits = 4,
  parameter int unsigned ManBits = 3,
  parameter int unsigned Specials = vapr_pkg::SPECIALS_NANONLY
) (
  input  logic [ExpBits+ManBits:0] code_i,
  output logic [31:0]              fp32_o
);
  localparam int unsigned MAG_W = ExpBits + ManBits;
  localparam int unsigned BIAS = (1 << (ExpBits - 1)) - 1;

`ifndef SYNTHESIS
  initial begin
    if (ExpBits < 1 || ExpBits > 8 || ManBits < 1 || ManBits > 23)
      $fatal(1, "vapr_decode: need 1 <= ExpBits <= 8 and 1 <= ManBits <= 23");
    if (Specials > vapr_pkg::SPECIALS_FINITE) $fatal(1, "vapr_decode: bad Specials encoding");
  end
`endif

  logic               sign;
  logic [ExpBits-1:0] exp_f;
  logic [ManBits-1:0] man;
  logic [22:0]        man23;  // the mantissa at the top of an FP32 mantissa
  assign {sign, exp_f, man} = code_i;
  assign man23 = 23'(man) << (23 - ManBits);

  logic exp_zero, exp_ones, man_zero;
  assign exp_zero = exp_f == '0;
  assign exp_ones = &exp_f;
  assign man_zero = man == '0;

  // Subnormal code: value = man * 2^(emin - M); normalise so its leading one is hidden.
  logic [30:0] sub_mag;
  generate
    if (ExpBits == 8) begin : gen_sub_fp32
      assign sub_mag = {8'd0, man23};
    end else begin : gen_sub_norm
      logic [4:0] lead;  // index of the leading one of man
      always_comb begin
        lead = '0;
        for (int i = 0; i < ManBits; i++)
          if (man[i]) lead = 5'(i);
      end
      logic [7:0]  sub_exp;
      logic [22:0] sub_frac;
      assign sub_exp = 8'(128 - BIAS - ManBits) + 8'(lead);
      assign sub_frac = man23 << (5'(ManBits) - lead);
      assign sub_mag = {sub_exp, sub_frac};
    end
  endgenerate

  logic is_nan, is_inf;
  generate
    if (Specials == vapr_pkg::SPECIALS_IEEE) begin : gen_ieee
      assign is_inf = exp_ones && man_zero;
      assign is_nan = exp_ones && !man_zero;
    end else if (Specials == vapr_pkg::SPECIALS_NANONLY) begin : gen_nanonly
      assign is_inf = 1'b0;
      assign is_nan = code_i[MAG_W-1:0] == '1;
    end else begin : gen_finite
      assign is_inf = 1'b0;
      assign is_nan = 1'b0;
    end
  endgenerate

  logic [30:0] mag;
  always_comb begin
    if (is_nan) begin
      mag = (Specials == vapr_pkg::SPECIALS_IEEE) ? {8'hFF, man23 | 23'h400000} :
                                                     {8'hFF, 23'h400000};
    end else if (is_inf) begin
      mag = {8'hFF, 23'd0};
    end else if (exp_zero) begin
      mag = man_zero ? 31'd0 : sub_mag;
    end else begin
      mag = {8'(exp_f) + 8'(127 - BIAS), man23};
    end
  end
  assign fp32_o = {sign, mag};

  // Bits some parameterisations do not use.
  // verilator lint_off UNUSED
  logic unused;
  assign unused = exp_ones;
  // verilator lint_on UNUSED
endmodule
