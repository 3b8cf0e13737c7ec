// vapr_pkg: the format facts every vapr RTL unit shares (DESIGN.md "Formats").
//
// Encodings of the format options, mirroring core/include/vapr/core/fp_format.h, and the
// format table of the runtime-configurable unit (vapr_cast_multi): the 21-format search
// catalog, the presets and the two no-saturation FP8 variants, in the order of
// FORMAT_NAMES below. Use as `vapr_pkg::NAME` (Yosys 0.23 has no `import vapr_pkg::*`).
// A package's constants are not all used by every unit that includes it.
// verilator lint_off UNUSEDPARAM
package vapr_pkg;

  // Specials (core::Specials).
  localparam int SPECIALS_IEEE = 0;     // top exponent field: Inf (mantissa 0) and NaNs
  localparam int SPECIALS_NANONLY = 1;  // no Inf; only S.1..1.1..1 is NaN (OCP E4M3)
  localparam int SPECIALS_FINITE = 2;   // every code is finite (OCP MX FP6/FP4)

  // Rounding (core::Rounding).
  localparam int RND_RNE = 0;  // roundTiesToEven, IEEE 754-2019 4.3.1
  localparam int RND_RTZ = 1;  // roundTowardZero, IEEE 754-2019 4.3.2
  localparam int RND_SR = 2;   // stochastic: up iff (32-bit window below the LSB) + rand >= 2^32

  // Format table of vapr_cast_multi. One entry is FMT_ENTRY_W bits:
  //   [11:8] exponent bits E (1..8), [7:3] mantissa bits M (1..23),
  //   [2:1] specials (SPECIALS_*), [0] saturate (1: overflow -> max finite).
  // Entry i sits at FORMATS[i*FMT_ENTRY_W +: FMT_ENTRY_W]; every entry rounds as the unit's
  // rounding input says and keeps or flushes subnormals as its flush input says.
  localparam int FMT_ENTRY_W = 12;
  localparam int NUM_FORMATS = 31;
  localparam int FMT_SEL_W = 5;

  // Index of each entry (catalog first, in core::kCatalog order, then core::kPresets order).
  localparam int FMT_E2M1 = 0;
  localparam int FMT_E2M2 = 1;
  localparam int FMT_E3M1 = 2;
  localparam int FMT_E2M3 = 3;
  localparam int FMT_E3M2 = 4;
  localparam int FMT_E4M1 = 5;
  localparam int FMT_E2M5 = 6;
  localparam int FMT_E3M4 = 7;
  localparam int FMT_E4M3 = 8;
  localparam int FMT_E5M2 = 9;
  localparam int FMT_E6M1 = 10;
  localparam int FMT_E2M7 = 11;
  localparam int FMT_E3M6 = 12;
  localparam int FMT_E4M5 = 13;
  localparam int FMT_E5M4 = 14;
  localparam int FMT_E6M3 = 15;
  localparam int FMT_E7M2 = 16;
  localparam int FMT_E8M1 = 17;
  localparam int FMT_E5M10 = 18;
  localparam int FMT_E8M7 = 19;
  localparam int FMT_E8M23 = 20;
  localparam int FMT_PRESET_E4M3FN = 21;
  localparam int FMT_PRESET_E5M2 = 22;
  localparam int FMT_PRESET_E3M2FN = 23;
  localparam int FMT_PRESET_E2M3FN = 24;
  localparam int FMT_PRESET_E2M1FN = 25;
  localparam int FMT_PRESET_FP16 = 26;
  localparam int FMT_PRESET_BF16 = 27;
  localparam int FMT_PRESET_FP32 = 28;
  localparam int FMT_E4M3FN_NOSAT = 29;
  localparam int FMT_E5M2_NOSAT = 30;

  // {E[3:0], M[4:0], specials[1:0], saturate}, entry NUM_FORMATS-1 first.
  localparam logic [NUM_FORMATS*FMT_ENTRY_W-1:0] FORMATS = {
    {4'd5, 5'd2, 2'd0, 1'b0},   // 30 e5m2:nosat
    {4'd4, 5'd3, 2'd1, 1'b0},   // 29 e4m3fn:nosat
    {4'd8, 5'd23, 2'd0, 1'b0},  // 28 fp32
    {4'd8, 5'd7, 2'd0, 1'b0},   // 27 bf16
    {4'd5, 5'd10, 2'd0, 1'b0},  // 26 fp16
    {4'd2, 5'd1, 2'd2, 1'b1},   // 25 e2m1fn
    {4'd2, 5'd3, 2'd2, 1'b1},   // 24 e2m3fn
    {4'd3, 5'd2, 2'd2, 1'b1},   // 23 e3m2fn
    {4'd5, 5'd2, 2'd0, 1'b1},   // 22 e5m2
    {4'd4, 5'd3, 2'd1, 1'b1},   // 21 e4m3fn
    {4'd8, 5'd23, 2'd0, 1'b0},  // 20 E8M23 (= fp32)
    {4'd8, 5'd7, 2'd0, 1'b1},   // 19 E8M7 (bf16:sat)
    {4'd5, 5'd10, 2'd0, 1'b1},  // 18 E5M10 (fp16:sat)
    {4'd8, 5'd1, 2'd0, 1'b1},   // 17 E8M1 (ieee, saturating: see core/catalog.h)
    {4'd7, 5'd2, 2'd2, 1'b1},   // 16 E7M2
    {4'd6, 5'd3, 2'd2, 1'b1},   // 15 E6M3
    {4'd5, 5'd4, 2'd2, 1'b1},   // 14 E5M4
    {4'd4, 5'd5, 2'd2, 1'b1},   // 13 E4M5
    {4'd3, 5'd6, 2'd2, 1'b1},   // 12 E3M6
    {4'd2, 5'd7, 2'd2, 1'b1},   // 11 E2M7
    {4'd6, 5'd1, 2'd2, 1'b1},   // 10 E6M1
    {4'd5, 5'd2, 2'd0, 1'b1},   //  9 E5M2 (= e5m2)
    {4'd4, 5'd3, 2'd1, 1'b1},   //  8 E4M3 (= e4m3fn)
    {4'd3, 5'd4, 2'd2, 1'b1},   //  7 E3M4
    {4'd2, 5'd5, 2'd2, 1'b1},   //  6 E2M5
    {4'd4, 5'd1, 2'd2, 1'b1},   //  5 E4M1
    {4'd3, 5'd2, 2'd2, 1'b1},   //  4 E3M2
    {4'd2, 5'd3, 2'd2, 1'b1},   //  3 E2M3
    {4'd3, 5'd1, 2'd2, 1'b1},   //  2 E3M1
    {4'd2, 5'd2, 2'd2, 1'b1},   //  1 E2M2
    {4'd2, 5'd1, 2'd2, 1'b1}    //  0 E2M1
  };

endpackage
// verilator lint_on UNUSEDPARAM
