// vapr_verif_fixed_top: verification top holding every fixed-format unit the test suite and
// `vapr rtl-verify` check, so one Verilated model (one build) serves them all.
//
// Slot s of SLOTS is one format (E, M, specials, saturate, rounding, flush); for each slot the
// top holds LANES vapr_encode and LANES vapr_decode units (all slots see the same lane
// inputs, so one evaluation converts LANES inputs into every format), one vapr_pack and one
// vapr_unpack. slots_o exposes SLOTS so the C++ harness learns the formats from the model.
// The top is Verilated twice (Part 0 and 1, see below); unused outputs of a part are zero.
// Simulation only (Verilator); not a synthesis target.
//   enc_in_i/enc_rand_i [32*l +: 32]                 lane l FP32 input / random word
//   enc_out_o [32*(LANES*s + l) +: 32]               slot s lane l code (zero-extended)
//   dec_in_i  [32*l +: 32]                           lane l code (each slot uses its low W bits)
//   dec_out_o [32*(LANES*s + l) +: 32]               slot s lane l FP32 value
//   pack_in_i/pack_rand_i [32*l +: 32], l < 8        lanes for every slot's packer (k used)
//   pack_out_o [32*s +: 32]                          slot s packed word
//   unpack_in_i                                      one word for every slot's unpacker
//   unpack_out_o [32*(8*s + l) +: 32]                slot s lane l (lanes >= k are zero)
module vapr_verif_fixed_top #(
  parameter int unsigned LANES = 4,
  // 0: only the encoders (the exhaustive check's fast path: Verilator evaluates all logic on
  //    every eval, so the other units would only cost time); 1: decoders, packers, unpackers.
  parameter int unsigned Part = 0
) (
  input  logic [32*LANES-1:0]           enc_in_i,
  input  logic [32*LANES-1:0]           enc_rand_i,
  output logic [32*LANES*NUM_SLOTS-1:0] enc_out_o,
  input  logic [32*LANES-1:0]           dec_in_i,
  output logic [32*LANES*NUM_SLOTS-1:0] dec_out_o,
  input  logic [32*8-1:0]               pack_in_i,
  input  logic [32*8-1:0]               pack_rand_i,
  output logic [32*NUM_SLOTS-1:0]       pack_out_o,
  input  logic [31:0]                   unpack_in_i,
  output logic [32*8*NUM_SLOTS-1:0]     unpack_out_o,
  output logic [16*NUM_SLOTS-1:0]       slots_o
);
  localparam int unsigned NUM_SLOTS = 44;
  // {0, E[3:0], M[4:0], specials[1:0], saturate, rounding[1:0], flush}, slot NUM_SLOTS-1 first.
  localparam logic [16*NUM_SLOTS-1:0] SLOTS = {
    {1'b0, 4'd5, 5'd10, 2'd0, 1'b0, 2'd2, 1'b1},  // 43 fp16:sr:ftz
    {1'b0, 4'd5, 5'd2, 2'd0, 1'b0, 2'd1, 1'b0},  // 42 e5m2:nosat:rtz
    {1'b0, 4'd8, 5'd7, 2'd0, 1'b0, 2'd1, 1'b0},  // 41 bf16:rtz
    {1'b0, 4'd5, 5'd10, 2'd0, 1'b0, 2'd1, 1'b0},  // 40 fp16:rtz
    {1'b0, 4'd4, 5'd3, 2'd1, 1'b1, 2'd1, 1'b0},  // 39 e4m3fn:rtz
    {1'b0, 4'd2, 5'd1, 2'd2, 1'b1, 2'd0, 1'b1},  // 38 e2m1fn:ftz
    {1'b0, 4'd8, 5'd7, 2'd0, 1'b0, 2'd0, 1'b1},  // 37 bf16:ftz
    {1'b0, 4'd5, 5'd10, 2'd0, 1'b0, 2'd0, 1'b1},  // 36 fp16:ftz
    {1'b0, 4'd4, 5'd3, 2'd1, 1'b1, 2'd0, 1'b1},  // 35 e4m3fn:ftz
    {1'b0, 4'd4, 5'd5, 2'd2, 1'b1, 2'd2, 1'b0},  // 34 E4M5:sr
    {1'b0, 4'd3, 5'd4, 2'd2, 1'b1, 2'd2, 1'b0},  // 33 E3M4:sr
    {1'b0, 4'd8, 5'd7, 2'd0, 1'b0, 2'd2, 1'b0},  // 32 bf16:sr
    {1'b0, 4'd5, 5'd10, 2'd0, 1'b0, 2'd2, 1'b0},  // 31 fp16:sr
    {1'b0, 4'd2, 5'd1, 2'd2, 1'b1, 2'd2, 1'b0},  // 30 e2m1fn:sr
    {1'b0, 4'd5, 5'd2, 2'd0, 1'b1, 2'd2, 1'b0},  // 29 e5m2:sr
    {1'b0, 4'd4, 5'd3, 2'd1, 1'b1, 2'd2, 1'b0},  // 28 e4m3fn:sr
    {1'b0, 4'd2, 5'd1, 2'd2, 1'b1, 2'd1, 1'b0},  // 27 e2m1fn:rtz
    {1'b0, 4'd3, 5'd2, 2'd2, 1'b1, 2'd1, 1'b0},  // 26 e3m2fn:rtz
    {1'b0, 4'd2, 5'd3, 2'd2, 1'b1, 2'd1, 1'b0},  // 25 e2m3fn:rtz
    {1'b0, 4'd5, 5'd2, 2'd0, 1'b0, 2'd0, 1'b0},  // 24 e5m2:nosat
    {1'b0, 4'd4, 5'd3, 2'd1, 1'b0, 2'd0, 1'b0},  // 23 e4m3fn:nosat
    {1'b0, 4'd8, 5'd7, 2'd0, 1'b1, 2'd0, 1'b0},  // 22 E8M7
    {1'b0, 4'd5, 5'd10, 2'd0, 1'b1, 2'd0, 1'b0},  // 21 E5M10
    {1'b0, 4'd8, 5'd1, 2'd0, 1'b1, 2'd0, 1'b0},  // 20 E8M1
    {1'b0, 4'd7, 5'd2, 2'd2, 1'b1, 2'd0, 1'b0},  // 19 E7M2
    {1'b0, 4'd6, 5'd3, 2'd2, 1'b1, 2'd0, 1'b0},  // 18 E6M3
    {1'b0, 4'd5, 5'd4, 2'd2, 1'b1, 2'd0, 1'b0},  // 17 E5M4
    {1'b0, 4'd4, 5'd5, 2'd2, 1'b1, 2'd0, 1'b0},  // 16 E4M5
    {1'b0, 4'd3, 5'd6, 2'd2, 1'b1, 2'd0, 1'b0},  // 15 E3M6
    {1'b0, 4'd2, 5'd7, 2'd2, 1'b1, 2'd0, 1'b0},  // 14 E2M7
    {1'b0, 4'd6, 5'd1, 2'd2, 1'b1, 2'd0, 1'b0},  // 13 E6M1
    {1'b0, 4'd3, 5'd4, 2'd2, 1'b1, 2'd0, 1'b0},  // 12 E3M4
    {1'b0, 4'd2, 5'd5, 2'd2, 1'b1, 2'd0, 1'b0},  // 11 E2M5
    {1'b0, 4'd4, 5'd1, 2'd2, 1'b1, 2'd0, 1'b0},  // 10 E4M1
    {1'b0, 4'd3, 5'd1, 2'd2, 1'b1, 2'd0, 1'b0},  //  9 E3M1
    {1'b0, 4'd2, 5'd2, 2'd2, 1'b1, 2'd0, 1'b0},  //  8 E2M2
    {1'b0, 4'd8, 5'd23, 2'd0, 1'b0, 2'd0, 1'b0},  //  7 fp32
    {1'b0, 4'd8, 5'd7, 2'd0, 1'b0, 2'd0, 1'b0},  //  6 bf16
    {1'b0, 4'd5, 5'd10, 2'd0, 1'b0, 2'd0, 1'b0},  //  5 fp16
    {1'b0, 4'd2, 5'd1, 2'd2, 1'b1, 2'd0, 1'b0},  //  4 e2m1fn
    {1'b0, 4'd2, 5'd3, 2'd2, 1'b1, 2'd0, 1'b0},  //  3 e2m3fn
    {1'b0, 4'd3, 5'd2, 2'd2, 1'b1, 2'd0, 1'b0},  //  2 e3m2fn
    {1'b0, 4'd5, 5'd2, 2'd0, 1'b1, 2'd0, 1'b0},  //  1 e5m2
    {1'b0, 4'd4, 5'd3, 2'd1, 1'b1, 2'd0, 1'b0}   //  0 e4m3fn
  };
  assign slots_o = SLOTS;

  for (genvar s = 0; s < NUM_SLOTS; s++) begin : gen_slot
    localparam logic [15:0] D = SLOTS[16*s +: 16];
    localparam int unsigned E = 32'(D[14:11]);
    localparam int unsigned M = 32'(D[10:6]);
    localparam int unsigned SPEC = 32'(D[5:4]);
    localparam bit SAT = D[3];
    localparam int unsigned RND = 32'(D[2:1]);
    localparam bit FTZ = D[0];
    localparam int unsigned W = 1 + E + M;
    localparam int unsigned K = 32 / W;
    if (Part == 0) begin : gen_enc
      for (genvar l = 0; l < LANES; l++) begin : gen_lane
        logic [W-1:0] code;
        vapr_encode #(
          .ExpBits(E), .ManBits(M), .Specials(SPEC), .Saturate(SAT), .Rounding(RND),
          .FlushSubnormals(FTZ)
        ) i_encode (.fp32_i(enc_in_i[32*l +: 32]), .rand_i(enc_rand_i[32*l +: 32]), .code_o(code));
        assign enc_out_o[32*(LANES*s + l) +: 32] = 32'(code);
        assign dec_out_o[32*(LANES*s + l) +: 32] = '0;
      end
      assign pack_out_o[32*s +: 32] = '0;
      assign unpack_out_o[32*8*s +: 32*8] = '0;
    end else begin : gen_codec
      for (genvar l = 0; l < LANES; l++) begin : gen_lane
        vapr_decode #(.ExpBits(E), .ManBits(M), .Specials(SPEC)) i_decode (
          .code_i(dec_in_i[32*l +: W]), .fp32_o(dec_out_o[32*(LANES*s + l) +: 32]));
        assign enc_out_o[32*(LANES*s + l) +: 32] = '0;
      end
      vapr_pack #(
        .ExpBits(E), .ManBits(M), .Specials(SPEC), .Saturate(SAT), .Rounding(RND),
        .FlushSubnormals(FTZ)
      ) i_pack (
        .fp32_i(pack_in_i[32*K-1:0]), .rand_i(pack_rand_i[32*K-1:0]),
        .word_o(pack_out_o[32*s +: 32]));
      logic [32*K-1:0] lanes;
      vapr_unpack #(.ExpBits(E), .ManBits(M), .Specials(SPEC)) i_unpack (
        .word_i(unpack_in_i), .fp32_o(lanes));
      assign unpack_out_o[32*8*s +: 32*8] = 256'(lanes);
    end
  end

  // verilator lint_off UNUSED
  logic unused;
  assign unused = ^{enc_in_i, enc_rand_i, dec_in_i, pack_in_i, pack_rand_i, unpack_in_i};  // high lanes / bits some slots ignore
  // verilator lint_on UNUSED
endmodule
