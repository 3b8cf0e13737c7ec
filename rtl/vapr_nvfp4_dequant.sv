// vapr_nvfp4_dequant: NVFP4 block (E4M3 scale + E2M1 codes) -> FP32, valid/ready.
//
// Bit-exact with vapr::core::nvfp4_decode_block: V_i = fp32(fp32(P_i * s_b) * s_t), P_i the
// E2M1 value, s_b the E4M3 scale's value and s_t the tensor's FP32 scale (tensor_scale_i,
// taken with the block). The inner product is exact: E2M1 and E4M3 values have 2 and 4
// significant bits and their product lies in FP32's normal range (2^-10 .. 2688), so it is
// formed directly (a 2 x 4-bit significand product and an exponent sum, no rounding) and only
// the outer product goes through a vapr_fp32_mul, which rounds to nearest even; its operand's
// fraction bits below the top 5 are constant zeros, which synthesis folds away. A first version
// with a vapr_fp32_mul for the inner product too was 2240 um^2 on ASAP7. A NaN scale code
// (0x7F, 0xFF), a NaN s_t, or Inf * 0 gives the quiet NaN 0x7FC00000 (core computes these
// with host floats, whose NaN payloads IEEE leaves open; the tests compare them as NaN).
// Pipeline: NumPipeRegs vapr_pipe_stage registers on the result (vapr_pipe_chain).
//
// Parameters
//   BlockSize     elements per block (NVFP4: 16)
//   NumPipeRegs   pipeline registers, 0..
// Ports
//   clk_i, rst_ni, flush_i   clock, async active-low reset, synchronous flush (drops all)
//   codes_i          E2M1 codes, element i at [4*i +: 4]
//   scale_i          the block's E4M3 scale code
//   tensor_scale_i   the tensor's FP32 scale
//   in_valid_i/in_ready_o, out_valid_o/out_ready_i   handshakes
//   values_o         FP32 bit patterns, element i at [32*i +: 32]
//   busy_o           some pipeline register holds a block
module vapr_nvfp4_dequant #(
  parameter int unsigned BlockSize = 16,
  parameter int unsigned NumPipeRegs = 1
) (
  input  logic                    clk_i,
  input  logic                    rst_ni,
  input  logic                    flush_i,
  input  logic [4*BlockSize-1:0]  codes_i,
  input  logic [7:0]              scale_i,
  input  logic [31:0]             tensor_scale_i,
  input  logic                    in_valid_i,
  output logic                    in_ready_o,
  output logic [32*BlockSize-1:0] values_o,
  output logic                    out_valid_o,
  input  logic                    out_ready_i,
  output logic                    busy_o
);
  localparam int unsigned OW = 32 * BlockSize;

`ifndef SYNTHESIS
  initial begin
    if (BlockSize < 1) $fatal(1, "vapr_nvfp4_dequant: BlockSize must be at least 1");
  end
`endif

  logic [31:0] scale_fp32;
  vapr_decode #(.ExpBits(4), .ManBits(3), .Specials(vapr_pkg::SPECIALS_NANONLY)) i_decode_scale (
    .code_i(scale_i), .fp32_o(scale_fp32));

  logic [OW-1:0] values;
  for (genvar i = 0; i < BlockSize; i++) begin : gen_lane
    logic [31:0] element, scaled;
    vapr_decode #(.ExpBits(2), .ManBits(1), .Specials(vapr_pkg::SPECIALS_FINITE)) i_decode (
      .code_i(codes_i[4*i +: 4]), .fp32_o(element));

    // P * s_b exactly: significands 1.a (E2M1) and 1.bbb (E4M3) multiply to a value in
    // [16, 45] / 16, whose leading one is bit 5 or 4; the exponent fields add, less the bias.
    logic [5:0] sig;
    logic       high;
    logic [8:0] exp_field;
    assign sig = {4'd0, 1'b1, element[22]} * {2'd0, 1'b1, scale_fp32[22:20]};
    assign high = sig[5];
    assign exp_field = {1'b0, element[30:23]} + {1'b0, scale_fp32[30:23]} - 9'd127 + {8'd0, high};
    always_comb begin
      if (scale_fp32[30:23] == 8'hFF) scaled = 32'h7FC00000;  // a NaN scale code
      else if (element[30:0] == 31'd0 || scale_fp32[30:0] == 31'd0) scaled = {element[31] ^ scale_fp32[31], 31'd0};
      else if (high) scaled = {element[31] ^ scale_fp32[31], exp_field[7:0], sig[4:0], 18'd0};
      else scaled = {element[31] ^ scale_fp32[31], exp_field[7:0], sig[3:0], 19'd0};
    end

    // verilator lint_off UNUSED
    logic unused_bits;
    assign unused_bits = ^{element[21:0], exp_field[8]};  // zero: 1 mantissa bit; in range
    // verilator lint_on UNUSED
    vapr_fp32_mul i_mul_tensor (.a_i(scaled), .b_i(tensor_scale_i), .p_o(values[32*i +: 32]));
  end

  vapr_pipe_chain #(.Width(OW), .NumRegs(NumPipeRegs)) i_out (
    .clk_i, .rst_ni, .flush_i, .in_valid_i, .in_ready_o, .in_data_i(values),
    .out_valid_o, .out_ready_i, .out_data_o(values_o), .busy_o);
endmodule
