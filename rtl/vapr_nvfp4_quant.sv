// vapr_nvfp4_quant: FP32 block -> NVFP4 block (E4M3 scale + 16 E2M1 codes), valid/ready.
//
// Bit-exact with vapr::core::nvfp4_encode_block (core/include/vapr/core/block_convert.h, whose
// file comment states the recipe and its sources). The tensor's FP32 scale s_t comes in with
// each block (tensor_scale_i): it needs the whole tensor's largest magnitude, which software
// (or a reduction ahead of the store) finds before the tensor is written. One block a cycle:
//   reduce   amax = max |V_i| over 31-bit magnitudes (the order of non-negative FP32 values is
//            that of their bits). A NaN or Inf has a magnitude at or above 0x7F800000, the
//            largest, so amax tells whether the block holds one.
//   scale    s_b = E4M3(fp32(fp32(amax / 6) / s_t)): two vapr_fp32_div and one vapr_encode
//            (E4M3, nanonly, saturating, nearest even); the decode scale D = fp32(s_b * s_t)
//            by vapr_decode and vapr_fp32_mul. A NaN/Inf block, or an s_t that is not a
//            positive finite number, gets the NaN scale 0x7F and element codes 0.
//   encode   P_i = E2M1(fp32(V_i / D)) without a divider. E2M1's magnitudes are 0, 0.5, 1,
//            1.5, 2, 3, 4, 6, so P_i's magnitude is the number of its seven decision points
//            (0.25, 0.75, 1.25, 1.75, 2.5, 3.5, 5) that fp32(V_i / D) passes, strictly where
//            E2M1's tie goes down to the even code and inclusively where it goes up. Each
//            point t is an FP32 number with an even significand, so FP32's own nearest-even
//            rounding passes it exactly when the exact quotient passes an edge half an FP32
//            ulp beside it: fp32(q) > t iff q > t + ulp/2, fp32(q) >= t iff q >= t - ulp/2
//            (ulp in t's binade; t = 0.25 is the only power of two, and its edge is on its
//            upper side). No quotient of two FP32 numbers equals an edge (its significand
//            would be a 25-bit odd number), so whether a comparison is strict does not
//            matter. Every edge is K * 2^(p - 25) with K a 26-bit integer, so
//            q > edge iff sig_V * 2^(25 + s) > sig_D * K, s = exp_V - exp_D - p, with both
//            significands normalised: true for s >= 2, false for s <= -2, else one 51-bit
//            comparison against sig_D * K, which the block computes once per edge (K is a
//            constant: shifts and adds). A quotient that would overflow FP32 passes every
//            edge and saturates at 6, as E2M1 (saturating) does with Inf. D = 0 or Inf leaves
//            only signed zeros; zeros keep their sign.
// Pipeline: NumPipeRegs vapr_pipe_stage registers (two vapr_pipe_chain); the first after the
// scale (between the dividers and the comparisons), any further ones on the result.
//
// Parameters
//   BlockSize     elements per block (NVFP4: 16)
//   NumPipeRegs   pipeline registers, 0..
// Ports
//   clk_i, rst_ni, flush_i   clock, async active-low reset, synchronous flush (drops all)
//   values_i         the block's FP32 bit patterns, element i at [32*i +: 32]
//   tensor_scale_i   the tensor's FP32 scale s_t, taken with the block
//   in_valid_i/in_ready_o, out_valid_o/out_ready_i   handshakes
//   codes_o          E2M1 codes, element i at [4*i +: 4] (core's pack_block_elements order)
//   scale_o          the block's E4M3 scale code (0x7F: NaN)
//   busy_o           some pipeline register holds a block
module vapr_nvfp4_quant #(
  parameter int unsigned BlockSize = 16,
  parameter int unsigned NumPipeRegs = 1
) (
  input  logic                    clk_i,
  input  logic                    rst_ni,
  input  logic                    flush_i,
  input  logic [32*BlockSize-1:0] values_i,
  input  logic [31:0]             tensor_scale_i,
  input  logic                    in_valid_i,
  output logic                    in_ready_o,
  output logic [4*BlockSize-1:0]  codes_o,
  output logic [7:0]              scale_o,
  output logic                    out_valid_o,
  input  logic                    out_ready_i,
  output logic                    busy_o
);
  localparam int LEVELS = $clog2(BlockSize);
  localparam int unsigned LEAVES = 1 << LEVELS;
  localparam int unsigned NUM_MID = (NumPipeRegs > 0) ? 1 : 0;
  localparam int unsigned NUM_OUT = NumPipeRegs - NUM_MID;
  localparam int unsigned MW = 32 * BlockSize + 32 + 8 + 1;  // values, D, scale, NaN block
  localparam int unsigned OW = 4 * BlockSize + 8;            // codes, scale
  // The decision edges K * 2^(P - 25), in E2M1 code order: 0.25 + 2^-26, 0.75 - 2^-25,
  // 1.25 + 2^-24, 1.75 - 2^-24, 2.5 + 2^-23, 3.5 - 2^-23, 5 + 2^-22 (functions rather than
  // unpacked parameter arrays, which Yosys does not read).
  function automatic logic [25:0] edge_k(input int j);
    case (j)
      0: edge_k = 26'd33554434;        // 2^25 + 2
      1: edge_k = 26'd50331646;        // 3 * 2^24 - 2
      2, 4, 6: edge_k = 26'd41943042;  // 5 * 2^23 + 2
      default: edge_k = 26'd58720254;  // 7 * 2^23 - 2
    endcase
  endfunction
  function automatic logic signed [11:0] edge_p(input int j);
    case (j)
      0: edge_p = -12'sd2;
      1: edge_p = -12'sd1;
      2, 3: edge_p = 12'sd0;
      4, 5: edge_p = 12'sd1;
      default: edge_p = 12'sd2;
    endcase
  endfunction

`ifndef SYNTHESIS
  initial begin
    if (BlockSize < 1) $fatal(1, "vapr_nvfp4_quant: BlockSize must be at least 1");
  end
`endif

  // ---- reduce ----
  logic [31*LEAVES-1:0] level;  // node i at [31*i +: 31]
  logic [30:0] amax;
  always_comb begin
    for (int i = 0; i < LEAVES; i++)
      level[31*i +: 31] = (i < BlockSize) ? values_i[32*i +: 31] : 31'd0;
    // In place, level by level, as in vapr_block_quant.
    for (int l = 0; l < LEVELS; l++)
      for (int i = 0; i < (LEAVES >> (l + 1)); i++)
        level[31*i +: 31] = (level[62*i +: 31] > level[62*i+31 +: 31]) ? level[62*i +: 31] :
                                                                          level[62*i+31 +: 31];
    amax = level[30:0];
  end

  // ---- scale ----
  logic        bad_tensor_scale, nan_block;
  logic [31:0] amax_sixth, ratio, scale_fp32, decode_scale;
  logic [7:0]  scale_code;
  assign bad_tensor_scale = tensor_scale_i[31] || tensor_scale_i == 32'd0 ||
                            tensor_scale_i[30:0] >= 31'h7F800000;
  assign nan_block = bad_tensor_scale || amax >= 31'h7F800000;
  vapr_fp32_div i_div_six (.a_i({1'b0, amax}), .b_i(32'h40C00000), .q_o(amax_sixth));
  vapr_fp32_div i_div_tensor (.a_i(amax_sixth), .b_i(tensor_scale_i), .q_o(ratio));
  vapr_encode #(
    .ExpBits(4), .ManBits(3), .Specials(vapr_pkg::SPECIALS_NANONLY), .Saturate(1'b1),
    .Rounding(vapr_pkg::RND_RNE), .FlushSubnormals(1'b0)
  ) i_encode_scale (.fp32_i(ratio), .rand_i(32'd0), .code_o(scale_code));
  vapr_decode #(.ExpBits(4), .ManBits(3), .Specials(vapr_pkg::SPECIALS_NANONLY)) i_decode_scale (
    .code_i(scale_code), .fp32_o(scale_fp32));
  vapr_fp32_mul i_decode_scale_mul (.a_i(scale_fp32), .b_i(tensor_scale_i), .p_o(decode_scale));

  // ---- register between scale and encoders ----
  logic          mid_valid, mid_ready, mid_busy;
  logic [MW-1:0] mid_data;
  vapr_pipe_chain #(.Width(MW), .NumRegs(NUM_MID)) i_mid (
    .clk_i, .rst_ni, .flush_i, .in_valid_i, .in_ready_o,
    .in_data_i({nan_block, nan_block ? 8'h7F : scale_code, decode_scale, values_i}),
    .out_valid_o(mid_valid), .out_ready_i(mid_ready), .out_data_o(mid_data), .busy_o(mid_busy));

  // ---- encode ----
  logic [32*BlockSize-1:0] enc_values;
  logic [31:0]             enc_d;
  logic [7:0]              enc_scale;
  logic                    enc_nan;
  logic [4*BlockSize-1:0]  enc_codes;
  assign {enc_nan, enc_scale, enc_d, enc_values} = mid_data;

  logic               d_sign, d_zero, d_inf, d_nan;
  logic signed [11:0] d_exp;
  logic [23:0]        d_sig;
  vapr_fp32_normalise i_norm_d (
    .fp32_i(enc_d), .sign_o(d_sign), .exp_o(d_exp), .sig_o(d_sig), .zero_o(d_zero), .inf_o(d_inf),
    .nan_o(d_nan));
  logic [50*7-1:0] edge_products;  // sig_D * edge_k(j) at [50*j +: 50]
  for (genvar j = 0; j < 7; j++) begin : gen_edge
    assign edge_products[50*j +: 50] = 50'(d_sig) * 50'(edge_k(j));
  end
  logic only_zeros;  // D = 0 or Inf: every quotient is a signed zero
  assign only_zeros = d_zero || d_inf;

  for (genvar i = 0; i < BlockSize; i++) begin : gen_lane
    logic               v_sign, v_zero, v_inf, v_nan;
    logic signed [11:0] v_exp;
    logic [23:0]        v_sig;
    vapr_fp32_normalise i_norm_v (
      .fp32_i(enc_values[32*i +: 32]), .sign_o(v_sign), .exp_o(v_exp), .sig_o(v_sig),
      .zero_o(v_zero), .inf_o(v_inf), .nan_o(v_nan));

    // sig_V * 2^(25 + s) against sig_D * K for s in -1 .. 1: three fixed placements of sig_V,
    // shared by the seven edges (a shifter by s would be far larger).
    logic signed [11:0] exp_diff;
    logic [50:0]        placed[3];  // s = -1, 0, 1
    assign exp_diff = v_exp - d_exp;
    assign placed[0] = {3'd0, v_sig, 24'd0};
    assign placed[1] = {2'd0, v_sig, 25'd0};
    assign placed[2] = {1'd0, v_sig, 26'd0};
    // No arithmetic under a condition (s = exp_diff - P is compared with constants, and one
    // comparator per edge takes the placement the exponents select), which keeps Yosys's
    // resource sharing from searching the lanes' muxes.
    logic [6:0] passed;
    always_comb begin
      for (int j = 0; j < 7; j++) begin
        logic [50:0] lhs;
        lhs = (exp_diff == edge_p(j) - 12'sd1) ? placed[0] : (exp_diff == edge_p(j)) ? placed[1] : placed[2];
        passed[j] = (exp_diff >= edge_p(j) + 12'sd2) ||
                    (exp_diff > edge_p(j) - 12'sd2 && lhs > {1'b0, edge_products[50*j +: 50]});
      end
    end
    // The edges rise, so the passed ones are a run from edge 0: the magnitude is its length.
    logic [2:0] magnitude;
    always_comb begin
      magnitude = 3'd0;
      for (int j = 0; j < 7; j++)
        if (passed[j]) magnitude = 3'(j + 1);
    end
    assign enc_codes[4*i +: 4] = enc_nan ? 4'd0 : {v_sign, (v_zero || only_zeros) ? 3'd0 : magnitude};

    // verilator lint_off UNUSED
    logic unused_lane;
    assign unused_lane = ^{v_inf, v_nan};  // NaN/Inf blocks write codes 0 (enc_nan)
    // verilator lint_on UNUSED
  end

  // ---- result registers ----
  logic out_busy;
  vapr_pipe_chain #(.Width(OW), .NumRegs(NUM_OUT)) i_out (
    .clk_i, .rst_ni, .flush_i, .in_valid_i(mid_valid), .in_ready_o(mid_ready), .in_data_i({enc_scale, enc_codes}),
    .out_valid_o, .out_ready_i, .out_data_o({scale_o, codes_o}), .busy_o(out_busy));
  assign busy_o = mid_busy || out_busy;

  // verilator lint_off UNUSED
  logic unused;
  assign unused = ^{d_sign, d_nan};  // D is never negative or NaN
  // verilator lint_on UNUSED
endmodule
