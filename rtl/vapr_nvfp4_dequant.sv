// vapr_nvfp4_dequant: NVFP4 block (E4M3 scale + E2M1 codes) -> FP32, valid/ready.
//
// Bit-exact with vapr::core::nvfp4_decode_block: V_i = fp32(fp32(P_i * s_b) * s_t), P_i the
// E2M1 value, s_b the E4M3 scale's value and s_t the tensor's FP32 scale (tensor_scale_i,
// taken with the block). The inner product is exact (at most 2 x 4 significant bits, inside
// FP32's normal range: 2^-10 .. 2688), so its vapr_fp32_mul never rounds, and its fraction
// bits below the top 6 are zero. Stating that (the mask on `scaled`) lets synthesis reduce the
// outer vapr_fp32_mul, which rounds to nearest even, from 24 x 24 to 7 x 24 bits: without it
// the tool cannot see that those bits are zero, and a first netlist was 2203 um^2 on ASAP7. A NaN scale code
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
    logic [31:0] element, scaled, product;
    vapr_decode #(.ExpBits(2), .ManBits(1), .Specials(vapr_pkg::SPECIALS_FINITE)) i_decode (
      .code_i(codes_i[4*i +: 4]), .fp32_o(element));
    vapr_fp32_mul i_mul_block (.a_i(element), .b_i(scale_fp32), .p_o(product));
    // NaN (a NaN scale) keeps a non-zero fraction bit above the mask: 0x7FC00000.
    assign scaled = {product[31:17], 17'd0};

    // verilator lint_off UNUSED
    logic unused_product;
    assign unused_product = ^product[16:0];  // zero: the product is exact (header)
    // verilator lint_on UNUSED
    vapr_fp32_mul i_mul_tensor (.a_i(scaled), .b_i(tensor_scale_i), .p_o(values[32*i +: 32]));
  end

  vapr_pipe_chain #(.Width(OW), .NumRegs(NumPipeRegs)) i_out (
    .clk_i, .rst_ni, .flush_i, .in_valid_i, .in_ready_o, .in_data_i(values),
    .out_valid_o, .out_ready_i, .out_data_o(values_o), .busy_o);
endmodule
