// vapr_verif_block_top: one vapr_block_quant and one vapr_block_dequant per OCP MX element
// format, BlockSize 32, for the block tests. The quantisers share values_i and the
// dequantisers share codes_i / scale_i (a test drives one unit at a time through its own
// valid bit); unit u uses bit [u] of the handshake ports and [256*u +: 256] of codes_o (its
// W*32 low bits) and [1024*u +: 1024] of values_o. Units (element, quantiser registers,
// dequantiser registers), mirrored by the harness's BlockModel::units():
//   0: mxfp8e4m3  E4M3 nanonly  2  1
//   1: mxfp8e5m2  E5M2 ieee     1  0
//   2: mxfp6e2m3  E2M3 finite   2  2
//   3: mxfp6e3m2  E3M2 finite   0  1
//   4: mxfp4      E2M1 finite   2  1
// Simulation only.
module vapr_verif_block_top (
  input  logic          clk_i,
  input  logic          rst_ni,
  input  logic          flush_i,
  input  logic [1023:0] values_i,
  input  logic [4:0]    quant_valid_i,
  output logic [4:0]    quant_ready_o,
  output logic [1279:0] codes_o,
  output logic [39:0]   scales_o,
  output logic [4:0]    quant_out_valid_o,
  input  logic [4:0]    quant_out_ready_i,
  output logic [4:0]    quant_busy_o,
  input  logic [255:0]  codes_i,
  input  logic [7:0]    scale_i,
  input  logic [4:0]    dequant_valid_i,
  output logic [4:0]    dequant_ready_o,
  output logic [5119:0] values_o,
  output logic [4:0]    dequant_out_valid_o,
  input  logic [4:0]    dequant_out_ready_i,
  output logic [4:0]    dequant_busy_o
);
  localparam int unsigned E[5] = '{4, 5, 2, 3, 2};
  localparam int unsigned M[5] = '{3, 2, 3, 2, 1};
  localparam int unsigned SPEC[5] = '{1, 0, 2, 2, 2};
  localparam int unsigned QREGS[5] = '{2, 1, 2, 0, 2};
  localparam int unsigned DREGS[5] = '{1, 0, 2, 1, 1};
  for (genvar u = 0; u < 5; u++) begin : gen_unit
    localparam int unsigned W = 1 + E[u] + M[u];
    logic [W*32-1:0] codes;
    vapr_block_quant #(
      .ExpBits(E[u]), .ManBits(M[u]), .Specials(SPEC[u]), .BlockSize(32), .NumPipeRegs(QREGS[u])
    ) i_quant (
      .clk_i, .rst_ni, .flush_i, .values_i,
      .in_valid_i(quant_valid_i[u]), .in_ready_o(quant_ready_o[u]),
      .codes_o(codes), .scale_o(scales_o[8*u +: 8]),
      .out_valid_o(quant_out_valid_o[u]), .out_ready_i(quant_out_ready_i[u]),
      .busy_o(quant_busy_o[u]));
    assign codes_o[256*u +: 256] = 256'(codes);

    vapr_block_dequant #(
      .ExpBits(E[u]), .ManBits(M[u]), .Specials(SPEC[u]), .BlockSize(32), .NumPipeRegs(DREGS[u])
    ) i_dequant (
      .clk_i, .rst_ni, .flush_i, .codes_i(codes_i[W*32-1:0]), .scale_i,
      .in_valid_i(dequant_valid_i[u]), .in_ready_o(dequant_ready_o[u]),
      .values_o(values_o[1024*u +: 1024]),
      .out_valid_o(dequant_out_valid_o[u]), .out_ready_i(dequant_out_ready_i[u]),
      .busy_o(dequant_busy_o[u]));
  end
  // The FP6 and FP4 units read only the low 192 / 128 bits of codes_i.
  // verilator lint_off UNUSED
  logic unused;
  assign unused = ^codes_i;
  // verilator lint_on UNUSED
endmodule
