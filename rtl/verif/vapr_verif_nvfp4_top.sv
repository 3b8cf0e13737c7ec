// vapr_verif_nvfp4_top: one vapr_nvfp4_quant and one vapr_nvfp4_dequant (BlockSize 16, one
// pipeline register each), and a bare vapr_fp32_div and vapr_fp32_mul on their own ports, for
// the NVFP4 tests (harness Nvfp4Model). The units share tensor_scale_i. Simulation only.
module vapr_verif_nvfp4_top (
  input  logic         clk_i,
  input  logic         rst_ni,
  input  logic         flush_i,
  input  logic [31:0]  tensor_scale_i,
  input  logic [511:0] values_i,
  input  logic         quant_valid_i,
  output logic         quant_ready_o,
  output logic [63:0]  codes_o,
  output logic [7:0]   scale_o,
  output logic         quant_out_valid_o,
  input  logic         quant_out_ready_i,
  output logic         quant_busy_o,
  input  logic [63:0]  codes_i,
  input  logic [7:0]   scale_i,
  input  logic         dequant_valid_i,
  output logic         dequant_ready_o,
  output logic [511:0] values_o,
  output logic         dequant_out_valid_o,
  input  logic         dequant_out_ready_i,
  output logic         dequant_busy_o,
  input  logic [31:0]  a_i,
  input  logic [31:0]  b_i,
  output logic [31:0]  quotient_o,
  output logic [31:0]  product_o
);
  vapr_nvfp4_quant #(.BlockSize(16), .NumPipeRegs(1)) i_quant (
    .clk_i, .rst_ni, .flush_i, .values_i, .tensor_scale_i,
    .in_valid_i(quant_valid_i), .in_ready_o(quant_ready_o), .codes_o, .scale_o,
    .out_valid_o(quant_out_valid_o), .out_ready_i(quant_out_ready_i), .busy_o(quant_busy_o));
  vapr_nvfp4_dequant #(.BlockSize(16), .NumPipeRegs(1)) i_dequant (
    .clk_i, .rst_ni, .flush_i, .codes_i, .scale_i, .tensor_scale_i,
    .in_valid_i(dequant_valid_i), .in_ready_o(dequant_ready_o), .values_o,
    .out_valid_o(dequant_out_valid_o), .out_ready_i(dequant_out_ready_i), .busy_o(dequant_busy_o));
  vapr_fp32_div i_div (.a_i, .b_i, .q_o(quotient_o));
  vapr_fp32_mul i_mul (.a_i, .b_i, .p_o(product_o));
endmodule
