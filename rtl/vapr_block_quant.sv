// vapr_block_quant: FP32 block -> OCP MX block (E8M0 scale + element codes), valid/ready.
//
// Bit-exact with vapr::core::mx_encode_block (core/include/vapr/core/block_convert.h, whose
// file comment states the OCP MX v1.0 rules). One whole block enters per cycle (BlockSize
// lanes): the scale depends on every element of the block, so a narrower datapath would have
// to buffer the block before it could encode its first element, and would gain only area.
//   reduce   the scale needs only the exponent field of amax = max |V_i|, and that is the
//            largest exponent field of the block, so the max tree (log2(BlockSize) compares
//            deep) compares 8-bit exponent fields, not 31-bit magnitudes. NaN and Inf have the
//            all-ones field, the largest, so it is all ones iff the block holds a NaN or an
//            Inf, and no separate flag is needed.
//   scale    code = that exponent field - emax_elem, floored at 0: the OCP exponent
//            floor(log2(amax)) - emax_elem, biased by 127 and clamped to E8M0's [-127, 127].
//            An FP32 subnormal or zero amax lies below 2^-126 and always clamps to 0; from
//            FP32 input the upper clamp cannot act (254 - emax_elem < 254); a NaN/Inf block
//            gets 0xFF.
//   encode   per lane V_i / 2^(code - 127): only the exponent moves, so the quotient is exact
//            and one vapr_encode (nearest-even, saturating) rounds it. The quotient is handed
//            to vapr_encode as a normal FP32 number, which needs care where vapr_encode's own
//            shortcut (FP32 subnormals need no normalisation, since FP32's emin is below the
//            element's) no longer holds: dividing by a scale below 1 can lift an FP32
//            subnormal into the element's normal range, so a subnormal V_i is normalised first
//            (leading-one search, only over the positions that can give a non-zero element,
//            LEAD_MIN up: 11 of 23 for E4M3, 18 for E5M2, 3 for E2M1). A quotient below
//            2^-126 is sent as a signed zero: it lies under half the element's smallest
//            subnormal (ExpBits <= 7) and rounds to zero anyway. No quotient exceeds
//            2^(emax_elem+1), which FP32 holds. A NaN/Inf block writes element codes 0.
// Pipeline: NumPipeRegs vapr_pipe_stage registers; the first sits between the scale and the
// element encoders (the natural cut: compare tree, then normalise + round), any further ones
// on the result. Latency NumPipeRegs cycles (0: combinational), one block per cycle, and
// back-pressure (out_ready_i low) stalls the stages without losing or duplicating a block.
//
// Parameters
//   ExpBits, ManBits, Specials   the element format (vapr_encode's meaning; the OCP elements:
//                                E4M3 4/3/NANONLY, E5M2 5/2/IEEE, E2M3 2/3/FINITE,
//                                E3M2 3/2/FINITE, E2M1 2/1/FINITE). Elements always saturate.
//   BlockSize                    elements per block (OCP fixes 32)
//   NumPipeRegs                  pipeline registers, 0..
// Ports
//   clk_i, rst_ni, flush_i   clock, async active-low reset, synchronous flush (drops all)
//   values_i    the block's FP32 bit patterns, element i at [32*i +: 32]
//   in_valid_i/in_ready_o, out_valid_o/out_ready_i   handshakes
//   codes_o     element codes, element i at [W*i +: W] (W = 1 + ExpBits + ManBits): the dense
//               little-endian element stream of core's pack_block_elements
//   scale_o     the block's E8M0 scale code (0xFF: NaN)
//   busy_o      some pipeline register holds a block
module vapr_block_quant #(
  parameter int unsigned ExpBits = 2,
  parameter int unsigned ManBits = 1,
  parameter int unsigned Specials = vapr_pkg::SPECIALS_FINITE,
  parameter int unsigned BlockSize = 32,
  parameter int unsigned NumPipeRegs = 2
) (
  input  logic                          clk_i,
  input  logic                          rst_ni,
  input  logic                          flush_i,
  input  logic [32*BlockSize-1:0]       values_i,
  input  logic                          in_valid_i,
  output logic                          in_ready_o,
  output logic [(1+ExpBits+ManBits)*BlockSize-1:0] codes_o,
  output logic [7:0]                    scale_o,
  output logic                          out_valid_o,
  input  logic                          out_ready_i,
  output logic                          busy_o
);
  localparam int unsigned W = 1 + ExpBits + ManBits;
  localparam int unsigned BIAS = (1 << (ExpBits - 1)) - 1;
  // Exponent of the element's largest normal number: ieee formats lose the top binade to
  // Inf/NaN, nanonly and finite formats keep it.
  localparam int unsigned EMAX_ELEM = (Specials == vapr_pkg::SPECIALS_IEEE) ? BIAS : BIAS + 1;
  // Lowest leading-one position of an FP32 subnormal that can give a non-zero element: a
  // subnormal with its leading one at L, divided by the smallest scale 2^-127, is below
  // 2^(L - 21), and rounds to zero when that is at most half the element's smallest
  // subnormal, 2^(-BIAS - ManBits).
  localparam int LEAD_MIN = (BIAS + ManBits >= 22) ? 0 : 22 - BIAS - ManBits;
  localparam int SHIFT_W = $clog2(24 - LEAD_MIN);  // bits of a shift by 1 .. 23 - LEAD_MIN
  localparam int LEVELS = $clog2(BlockSize);  // signed: 0 for BlockSize 1 without a lint warning
  localparam int unsigned LEAVES = 1 << LEVELS;
  localparam int unsigned NUM_MID = (NumPipeRegs > 0) ? 1 : 0;
  localparam int unsigned NUM_OUT = NumPipeRegs - NUM_MID;
  localparam int unsigned MW = 32 * BlockSize + 8;  // values, scale
  localparam int unsigned OW = W * BlockSize + 8;   // codes, scale

`ifndef SYNTHESIS
  initial begin
    if (ExpBits < 1 || ExpBits > 7 || ManBits < 1 || ManBits > 23)
      $fatal(1, "vapr_block_quant: need 1 <= ExpBits <= 7 and 1 <= ManBits <= 23");
    if (BlockSize < 1) $fatal(1, "vapr_block_quant: BlockSize must be at least 1");
  end
`endif

  // ---- reduce and scale ----
  logic [8*LEAVES-1:0] level;  // node i at [8*i +: 8]
  logic [7:0] amax_exp, scale;
  always_comb begin
    for (int i = 0; i < LEAVES; i++)
      level[8*i +: 8] = (i < BlockSize) ? values_i[32*i+23 +: 8] : 8'd0;  // 0 is neutral for max
    // In place, level by level: node i of a level reads nodes 2i and 2i+1 of the one below,
    // which no lower-numbered node of this level has overwritten.
    for (int l = 0; l < LEVELS; l++)
      for (int i = 0; i < (LEAVES >> (l + 1)); i++)
        level[8*i +: 8] = (level[16*i +: 8] > level[16*i+8 +: 8]) ? level[16*i +: 8] :
                                                                     level[16*i+8 +: 8];
    amax_exp = level[7:0];
  end

  assign scale = (&amax_exp) ? 8'hFF :
                 (amax_exp > 8'(EMAX_ELEM)) ? amax_exp - 8'(EMAX_ELEM) : 8'd0;

  // ---- register between scale and encoders ----
  logic [NUM_MID:0]          mid_valid, mid_ready;
  logic [(NUM_MID+1)*MW-1:0] mid_data;
  assign mid_valid[0] = in_valid_i;
  assign in_ready_o = mid_ready[0];
  assign mid_data[MW-1:0] = {scale, values_i};
  for (genvar i = 0; i < NUM_MID; i++) begin : gen_mid_regs
    vapr_pipe_stage #(.Width(MW)) i_stage (
      .clk_i, .rst_ni, .flush_i,
      .in_valid_i(mid_valid[i]), .in_ready_o(mid_ready[i]), .in_data_i(mid_data[MW*i +: MW]),
      .out_valid_o(mid_valid[i+1]), .out_ready_i(mid_ready[i+1]),
      .out_data_o(mid_data[MW*(i+1) +: MW])
    );
  end

  // ---- encode ----
  logic [32*BlockSize-1:0] enc_values;
  logic [7:0]              enc_scale;
  logic                    enc_nan;
  logic [W*BlockSize-1:0]  enc_codes;
  assign {enc_scale, enc_values} = mid_data[MW*NUM_MID +: MW];
  assign enc_nan = enc_scale == 8'hFF;

  for (genvar i = 0; i < BlockSize; i++) begin : gen_lane
    logic        sign;
    logic [7:0]  exp_in;
    logic [22:0] frac;
    assign {sign, exp_in, frac} = enc_values[32*i +: 32];

    // Normalise an FP32 subnormal: its leading one at `lead` becomes the hidden bit and the
    // exponent field it would have is lead - 22 (<= 0), two's complement. Only leads from
    // LEAD_MIN up are searched: below, the quotient stays under half the element's smallest
    // subnormal even at the smallest scale, and the value is sent as a signed zero.
    logic [4:0]  lead;
    logic [SHIFT_W-1:0] sub_shift;  // 23 - lead, in [1, 23 - LEAD_MIN]
    logic [22:0] sub_frac;
    logic        sub_tiny;
    always_comb begin
      lead = 5'(LEAD_MIN);
      for (int b = LEAD_MIN; b < 23; b++)
        if (frac[b]) lead = 5'(b);
    end
    assign sub_shift = SHIFT_W'(5'd23 - lead);
    assign sub_frac = frac << sub_shift;
    assign sub_tiny = frac[22:LEAD_MIN] == '0;
    logic [10:0] norm_exp, quot_exp;
    logic [22:0] norm_frac;
    assign norm_exp = (exp_in != 8'd0) ? {3'd0, exp_in} : 11'(lead) - 11'd22;
    assign norm_frac = (exp_in != 8'd0) ? frac : sub_frac;
    // The quotient's exponent field: - (scale - 127); in [-149, 127 + emax_elem].
    assign quot_exp = norm_exp + 11'd127 - {3'd0, enc_scale};

    logic        quot_zero;
    logic [31:0] quot;
    logic [W-1:0] code;
    assign quot_zero = (exp_in == 8'd0 && sub_tiny) || quot_exp[10] || quot_exp == 11'd0;
    assign quot = quot_zero ? {sign, 31'd0} : {sign, quot_exp[7:0], norm_frac};
    vapr_encode #(
      .ExpBits(ExpBits), .ManBits(ManBits), .Specials(Specials), .Saturate(1'b1),
      .Rounding(vapr_pkg::RND_RNE), .FlushSubnormals(1'b0)
    ) i_encode (.fp32_i(quot), .rand_i(32'd0), .code_o(code));
    assign enc_codes[W*i +: W] = enc_nan ? '0 : code;

    // verilator lint_off UNUSED
    logic unused_exp;
    assign unused_exp = ^quot_exp[9:8];  // above 254 only for NaN/Inf blocks, whose codes are 0
    // verilator lint_on UNUSED
  end

  // ---- result registers ----
  logic [NUM_OUT:0]          out_valid, out_ready;
  logic [(NUM_OUT+1)*OW-1:0] out_data;
  assign out_valid[0] = mid_valid[NUM_MID];
  assign mid_ready[NUM_MID] = out_ready[0];
  assign out_data[OW-1:0] = {enc_scale, enc_codes};
  for (genvar i = 0; i < NUM_OUT; i++) begin : gen_out_regs
    vapr_pipe_stage #(.Width(OW)) i_stage (
      .clk_i, .rst_ni, .flush_i,
      .in_valid_i(out_valid[i]), .in_ready_o(out_ready[i]), .in_data_i(out_data[OW*i +: OW]),
      .out_valid_o(out_valid[i+1]), .out_ready_i(out_ready[i+1]),
      .out_data_o(out_data[OW*(i+1) +: OW])
    );
  end
  assign out_valid_o = out_valid[NUM_OUT];
  assign out_ready[NUM_OUT] = out_ready_i;
  assign {scale_o, codes_o} = out_data[OW*NUM_OUT +: OW];

  always_comb begin
    busy_o = 1'b0;
    for (int i = 1; i <= NUM_MID; i++) busy_o = busy_o || mid_valid[i];
    for (int i = 1; i <= NUM_OUT; i++) busy_o = busy_o || out_valid[i];
  end

  // Bits some parameterisations do not use.
  // verilator lint_off UNUSED
  logic unused;
  assign unused = ^{values_i, clk_i, rst_ni, flush_i};
  // verilator lint_on UNUSED
endmodule
