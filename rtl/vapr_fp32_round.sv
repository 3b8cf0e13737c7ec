// vapr_fp32_round: a normalised significand and exponent -> FP32, round to nearest even.
//
// The rounding and packing step that vapr_fp32_mul and vapr_fp32_div share (IEEE 754 4.3.1):
// the value is sig_i * 2^(exp_i - (SigBits - 1)), plus less than one unit of sig_i's LSB when
// sticky_i is set. The result's quantum is 2^(max(exp_i, -126) - 23), so sig_i is shifted
// right by SigBits - 24 for a normal result and by that plus -126 - exp_i for a subnormal one;
// the bits shifted out give the guard bit and the sticky bit. Packing adds the rounded
// significand (hidden bit included) to the exponent field's base, (exp_i + 126) << 23 or 0 for
// a subnormal, so a rounding carry walks into the exponent field, a subnormal that rounds up
// to 2^-126 becomes the smallest normal, and a result at or above 2^128 becomes Inf (nearest
// even overflows to Inf).
//
// Parameters
//   SigBits   width of sig_i, at least 26 (24 kept bits, a guard bit and one below)
// Ports
//   sign_i    the result's sign
//   exp_i     exponent of sig_i's leading one, two's complement
//   sig_i     significand, leading one at SigBits - 1 (the callers never pass zero)
//   sticky_i  some non-zero bit lies below sig_i
//   fp32_o    the rounded FP32 bit pattern
module vapr_fp32_round #(
  parameter int unsigned SigBits = 27
) (
  input  logic               sign_i,
  input  logic signed [11:0] exp_i,
  input  logic [SigBits-1:0] sig_i,
  input  logic               sticky_i,
  output logic [31:0]        fp32_o
);
  localparam int unsigned NORMAL_SHIFT = SigBits - 24;
  localparam int unsigned MAX_SHIFT = SigBits + 1;  // everything below the guard position
  localparam int unsigned SHW = $clog2(MAX_SHIFT + 1);

`ifndef SYNTHESIS
  initial begin
    if (SigBits < 26) $fatal(1, "vapr_fp32_round: need SigBits >= 26");
  end
`endif

  logic signed [11:0] below;  // how far the leading one lies under 2^-126
  logic [11:0]        shift_full;
  logic [SHW-1:0]     shift;
  assign below = -12'sd126 - exp_i;
  assign shift_full = (below > 0) ? 12'(NORMAL_SHIFT) + below : 12'(NORMAL_SHIFT);
  assign shift = (shift_full > 12'(MAX_SHIFT)) ? SHW'(MAX_SHIFT) : SHW'(shift_full);

  // sig_i above SigBits + 1 zeros, shifted: the kept bits on top, then guard, then the rest.
  logic [2*SigBits:0] ext;
  logic [24:0]        kept, rounded;
  logic               guard, rest, round_up;
  assign ext = {sig_i, (SigBits + 1)'(0)} >> shift;
  assign kept = ext[SigBits+1 +: 25];  // the shift is at least SigBits - 24: at most 24 bits
  assign guard = ext[SigBits];
  assign rest = (ext[SigBits-1:0] != '0) || sticky_i;
  assign round_up = guard && (rest || kept[0]);
  assign rounded = kept + 25'(round_up);

  logic [11:0] biased;  // the exponent field less one: the hidden bit of `rounded` adds it
  logic [35:0] base, magnitude;
  assign biased = exp_i + 12'sd126;
  assign base = (below > 0) ? 36'd0 : {1'b0, biased, 23'd0};
  assign magnitude = base + 36'(rounded);
  assign fp32_o = {sign_i, (magnitude >= 36'h07F800000) ? 31'h7F800000 : magnitude[30:0]};

  // verilator lint_off UNUSED
  logic unused;
  assign unused = ^ext[2*SigBits:SigBits+26];  // zero: the shift is at least SigBits - 24
  // verilator lint_on UNUSED
endmodule
