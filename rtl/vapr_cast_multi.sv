// vapr_cast_multi: runtime-configurable FP32 <-> FPn converter (combinational).
//
// One shared datapath serves every format of vapr_pkg::FORMATS (the 21-format catalog, the
// presets and e4m3fn:nosat / e5m2:nosat), chosen per operation by fmt_sel_i: the entry's
// E, M, specials and saturation drive the shifters, the rounding and the overflow limits at
// run time (it is not a multiplexer over fixed units). Rounding mode and subnormal flush are
// per-operation inputs, so e.g. "e2m1fn:rtz" or "fp16:ftz:sr" are one select away.
// The datapath is vapr_encode's (see its header) with the constant shifts made variable:
// the significand is shifted right by d = (23 - M) + max(0, emin - lead) in one shifter, and
// the magnitude is (base exponent << M) + rounded significand. Decode is vapr_decode's with
// a variable leading-one search. Bit-exact with vapr::core for every entry.
//
// Ports
//   fmt_sel_i   index into vapr_pkg::FORMATS (vapr_pkg::FMT_*); indices >= NUM_FORMATS give
//               result 0
//   rnd_mode_i  vapr_pkg::RND_RNE / _RTZ / _SR (3 behaves as RNE)
//   ftz_i       1: subnormal results (after rounding) become signed zero
//   op_i        0: encode FP32 operand_i -> FPn code in result_o[W-1:0] (higher bits zero)
//               1: decode the FPn code in operand_i[W-1:0] (higher bits ignored) -> FP32
//   operand_i   FP32 bits or FPn code
//   rand_i      random word for stochastic rounding
//   result_o    result
module vapr_cast_multi (
  input  logic [vapr_pkg::FMT_SEL_W-1:0] fmt_sel_i,
  input  logic [1:0]                     rnd_mode_i,
  input  logic                           ftz_i,
  input  logic                           op_i,
  input  logic [31:0]                    operand_i,
  input  logic [31:0]                    rand_i,
  output logic [31:0]                    result_o
);
  // ---- format lookup ----
  logic [vapr_pkg::FMT_ENTRY_W-1:0] entry;
  logic       sel_ok;
  logic [3:0] e_bits;
  logic [4:0] m_bits;
  logic [1:0] specials;
  logic       saturate;
  assign sel_ok = 32'(fmt_sel_i) < vapr_pkg::NUM_FORMATS;
  assign entry = sel_ok ? vapr_pkg::FORMATS[vapr_pkg::FMT_ENTRY_W*fmt_sel_i +: vapr_pkg::FMT_ENTRY_W]
                        : '0;
  assign {e_bits, m_bits, specials, saturate} = entry;
  logic is_ieee, is_nanonly, is_finite;
  assign is_ieee = specials == 2'(vapr_pkg::SPECIALS_IEEE);
  assign is_nanonly = specials == 2'(vapr_pkg::SPECIALS_NANONLY);
  assign is_finite = specials == 2'(vapr_pkg::SPECIALS_FINITE);

  // Format constants, computed from the entry.
  logic [7:0]  bias;        // 2^(E-1) - 1
  logic [8:0]  exp_max;     // 2^E - 1
  logic [31:0] all_ones;    // 2^(E+M) - 1: magnitude mask
  logic [31:0] man_mask;    // 2^M - 1
  logic [31:0] inf_mag;     // exp_max << M
  logic [31:0] max_finite;  // magnitude of the largest finite value
  logic [5:0]  mag_w;       // E + M: position of the sign bit
  assign bias = 8'((9'd1 << (e_bits - 4'd1)) - 9'd1);
  assign exp_max = (9'd1 << e_bits) - 9'd1;
  assign mag_w = 6'(e_bits) + 6'(m_bits);
  assign all_ones = 32'((33'd1 << mag_w) - 33'd1);
  assign man_mask = (32'd1 << m_bits) - 32'd1;
  assign inf_mag = 32'(exp_max) << m_bits;
  assign max_finite = is_ieee ? inf_mag - 32'd1 : is_nanonly ? all_ones - 32'd1 : all_ones;

  // ---- encode: unpack ----
  logic        sign;
  logic [7:0]  exp_in;
  logic [22:0] frac;
  assign {sign, exp_in, frac} = operand_i;
  logic exp_zero, exp_ones, frac_zero, is_nan, is_inf, is_zero;
  assign exp_zero = exp_in == 8'd0;
  assign exp_ones = &exp_in;
  assign frac_zero = frac == 23'd0;
  assign is_nan = exp_ones && !frac_zero;
  assign is_inf = exp_ones && frac_zero;
  assign is_zero = exp_zero && frac_zero;

  logic [8:0] t_plus, base_exp;
  logic       normal_out;
  logic [7:0] u, d;
  assign t_plus = {1'b0, exp_zero ? 8'd1 : exp_in} + 9'(bias);
  assign normal_out = t_plus >= 9'd128;
  assign base_exp = normal_out ? t_plus - 9'd128 : 9'd0;
  assign u = normal_out ? 8'd0 : 8'd128 - t_plus[7:0];
  assign d = 8'd23 - 8'(m_bits) + u;  // <= 150

  // ---- encode: round ----
  logic [55:0] x, x_sh, lost_mask;
  logic        sticky;
  logic [23:0] kept;
  logic [31:0] window;
  assign x = {~exp_zero, frac, 32'd0};
  assign x_sh = x >> d;
  assign lost_mask = ~({56{1'b1}} << d);
  assign sticky = |(x & lost_mask);
  assign kept = x_sh[55:32];
  assign window = x_sh[31:0];

  logic        round_up;
  logic [32:0] sr_sum;
  assign sr_sum = {1'b0, window} + {1'b0, rand_i};
  always_comb begin
    case (rnd_mode_i)
      2'(vapr_pkg::RND_RTZ): round_up = 1'b0;
      2'(vapr_pkg::RND_SR): round_up = sr_sum[32];
      default: round_up = window[31] && ((|window[30:0]) || sticky || kept[0]);
    endcase
  end

  logic [24:0] sig;
  logic [32:0] mag;
  logic        is_sub, overflow, ovf_to_special, inf_to_special;
  assign sig = {1'b0, kept} + 25'(round_up);
  assign mag = (33'(base_exp) << m_bits) + 33'(sig);
  assign is_sub = mag < (33'd1 << m_bits);
  assign overflow = mag > 33'(max_finite);
  assign ovf_to_special = !saturate && rnd_mode_i != 2'(vapr_pkg::RND_RTZ) && !is_finite;
  assign inf_to_special = !saturate && !is_finite;

  // ---- encode: pack ----
  logic [31:0] special_mag, nan_mag, enc_mag;
  logic        enc_sign;
  assign special_mag = is_ieee ? inf_mag : all_ones;
  // ieee NaN: all-ones exponent | quiet bit | top M-1 payload bits
  assign nan_mag = is_ieee ? (inf_mag | ((32'(frac) >> (5'd23 - m_bits)) & (man_mask >> 1)) |
                              (32'd1 << (m_bits - 5'd1))) :
                   is_nanonly ? all_ones : max_finite;
  always_comb begin
    enc_sign = sign;
    if (is_nan) begin
      enc_mag = nan_mag;
      if (is_finite) enc_sign = 1'b0;  // +max (CUDA FP6/FP4)
    end else if (is_inf) begin
      enc_mag = inf_to_special ? special_mag : max_finite;
    end else if (is_zero || (ftz_i && is_sub)) begin
      enc_mag = '0;
    end else if (overflow) begin
      enc_mag = ovf_to_special ? special_mag : max_finite;
    end else begin
      enc_mag = mag[31:0];
    end
  end
  logic [31:0] enc_result;
  assign enc_result = (32'(enc_sign) << mag_w) | enc_mag;

  // ---- decode ----
  logic [31:0] code_mag;
  logic        dec_sign;
  logic [7:0]  exp_f;
  logic [22:0] man, man23;
  assign code_mag = operand_i & all_ones;
  assign dec_sign = operand_i[mag_w[4:0]];
  assign exp_f = 8'(code_mag >> m_bits);
  assign man = 23'(code_mag & man_mask);
  assign man23 = man << (5'd23 - m_bits);

  logic [4:0] lead;  // index of the leading one of man
  always_comb begin
    lead = '0;
    for (int i = 0; i < 23; i++)
      if (man[i]) lead = 5'(i);
  end
  logic [7:0]  sub_exp;
  logic [23:0] sub_sig;
  assign sub_exp = 8'd128 - bias - 8'(m_bits) + 8'(lead);
  assign sub_sig = 24'(man) << (5'd23 - lead);

  logic [30:0] dec_mag;
  always_comb begin
    if (is_ieee && 9'(exp_f) == exp_max) begin
      dec_mag = man == '0 ? {8'hFF, 23'd0} : {8'hFF, man23 | 23'h400000};
    end else if (is_nanonly && code_mag == all_ones) begin
      dec_mag = {8'hFF, 23'h400000};
    end else if (exp_f == 8'd0) begin
      if (man == '0) dec_mag = '0;
      else if (e_bits == 4'd8) dec_mag = {8'd0, man23};
      else dec_mag = {sub_exp, sub_sig[22:0]};
    end else begin
      dec_mag = {exp_f + 8'd127 - bias, man23};
    end
  end

  assign result_o = !sel_ok ? 32'd0 : op_i ? {dec_sign, dec_mag} : enc_result;

  // verilator lint_off UNUSED
  logic unused;
  assign unused = ^{sub_sig[23], mag[32], code_mag, operand_i, sr_sum[31:0]};
  // verilator lint_on UNUSED
endmodule
