// vapr_verif_m0_top: verification top of the no-mantissa units (vapr_encode_m0,
// vapr_decode_m0), one Verilated model for the test suite and `vapr rtl-verify`.
//
// Slot s of SLOTS is one EkM0 format (the same 16-bit descriptor as vapr_verif_fixed_top's);
// each slot holds LANES encoders and LANES decoders, all slots seeing the same lane inputs.
// slots_o exposes SLOTS so the C++ harness learns the formats from the model. Simulation only.
//   enc_in_i/enc_rand_i [32*l +: 32]                 lane l FP32 input / random word
//   enc_out_o [32*(LANES*s + l) +: 32]               slot s lane l code (zero-extended)
//   dec_in_i  [32*l +: 32]                           lane l code (each slot uses its low bits)
//   dec_out_o [32*(LANES*s + l) +: 32]               slot s lane l FP32 value
module vapr_verif_m0_top #(
  parameter int unsigned LANES = 4
) (
  input  logic [32*LANES-1:0]           enc_in_i,
  input  logic [32*LANES-1:0]           enc_rand_i,
  output logic [32*LANES*NUM_SLOTS-1:0] enc_out_o,
  input  logic [32*LANES-1:0]           dec_in_i,
  output logic [32*LANES*NUM_SLOTS-1:0] dec_out_o,
  output logic [16*NUM_SLOTS-1:0]       slots_o
);
  localparam int unsigned NUM_SLOTS = 15;
  // {0, E[3:0], M[4:0] = 0, specials[1:0], saturate, rounding[1:0], flush}, slot NUM_SLOTS-1 first.
  localparam logic [16*NUM_SLOTS-1:0] SLOTS = {
    {1'b0, 4'd6, 5'd0, 2'd1, 1'b0, 2'd1, 1'b0},  // 14 E6M0:nanonly:nosat:rtz
    {1'b0, 4'd2, 5'd0, 2'd2, 1'b1, 2'd0, 1'b1},  // 13 E2M0:ftz
    {1'b0, 4'd7, 5'd0, 2'd2, 1'b1, 2'd2, 1'b0},  // 12 E7M0:sr
    {1'b0, 4'd3, 5'd0, 2'd2, 1'b1, 2'd2, 1'b0},  // 11 E3M0:sr
    {1'b0, 4'd2, 5'd0, 2'd2, 1'b1, 2'd1, 1'b0},  // 10 E2M0:rtz
    {1'b0, 4'd5, 5'd0, 2'd2, 1'b1, 2'd1, 1'b0},  //  9 E5M0:rtz
    {1'b0, 4'd4, 5'd0, 2'd1, 1'b0, 2'd0, 1'b0},  //  8 E4M0:nanonly:nosat
    {1'b0, 4'd3, 5'd0, 2'd1, 1'b1, 2'd0, 1'b0},  //  7 E3M0:nanonly
    {1'b0, 4'd7, 5'd0, 2'd2, 1'b1, 2'd0, 1'b0},  //  6 E7M0
    {1'b0, 4'd6, 5'd0, 2'd2, 1'b1, 2'd0, 1'b0},  //  5 E6M0
    {1'b0, 4'd5, 5'd0, 2'd2, 1'b1, 2'd0, 1'b0},  //  4 E5M0
    {1'b0, 4'd4, 5'd0, 2'd2, 1'b1, 2'd0, 1'b0},  //  3 E4M0
    {1'b0, 4'd3, 5'd0, 2'd2, 1'b1, 2'd0, 1'b0},  //  2 E3M0
    {1'b0, 4'd2, 5'd0, 2'd2, 1'b1, 2'd0, 1'b0},  //  1 E2M0
    {1'b0, 4'd1, 5'd0, 2'd2, 1'b1, 2'd0, 1'b0}   //  0 E1M0
  };
  assign slots_o = SLOTS;

  for (genvar s = 0; s < NUM_SLOTS; s++) begin : gen_slot
    localparam logic [15:0] D = SLOTS[16*s +: 16];
    localparam int unsigned E = 32'(D[14:11]);
    localparam int unsigned SPEC = 32'(D[5:4]);
    localparam bit SAT = D[3];
    localparam int unsigned RND = 32'(D[2:1]);
    localparam bit FTZ = D[0];
    for (genvar l = 0; l < LANES; l++) begin : gen_lane
      logic [E:0] code;
      vapr_encode_m0 #(
        .ExpBits(E), .Specials(SPEC), .Saturate(SAT), .Rounding(RND), .FlushSubnormals(FTZ)
      ) i_encode (.fp32_i(enc_in_i[32*l +: 32]), .rand_i(enc_rand_i[32*l +: 32]), .code_o(code));
      assign enc_out_o[32*(LANES*s + l) +: 32] = 32'(code);
      vapr_decode_m0 #(.ExpBits(E), .Specials(SPEC)) i_decode (
        .code_i(dec_in_i[32*l +: E + 1]), .fp32_o(dec_out_o[32*(LANES*s + l) +: 32]));
    end
  end

  // verilator lint_off UNUSED
  logic unused;
  assign unused = ^dec_in_i;  // each slot reads only its code's low bits
  // verilator lint_on UNUSED
endmodule
