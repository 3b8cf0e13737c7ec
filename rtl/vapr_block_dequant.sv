// vapr_block_dequant: OCP MX block (E8M0 scale + element codes) -> FP32 block, valid/ready.
//
// Bit-exact with vapr::core::mx_decode_block (core/include/vapr/core/block_convert.h): value
// i = X * P_i, X = 2^(scale - 127). Per lane, vapr_decode gives P_i as FP32 (exact, and for
// ExpBits <= 7 a zero, a normal number, Inf or NaN, never an FP32 subnormal); multiplying by
// X adds scale - 127 to its exponent field:
//   scale 0xFF (E8M0 NaN)      every value is the quiet NaN 0x7FC00000, whatever the codes
//   P_i zero, Inf or NaN       passed through unchanged (core returns such inputs as they are)
//   field + scale - 127 >= 255 +-Inf: the product exceeds FP32 (only scale codes above what an
//                              FP32 block produces reach this; IEEE rounding of the product
//                              gives Inf, since an element has too few bits to round down)
//   1 .. 254                   the exponent field of the exact product
//   <= 0                       an FP32 subnormal: the significand shifted right. No bit is
//                              lost when the element's smallest value (every value is a
//                              multiple of it) times 2^-127 is at least
//                              2^-149 (2^(emin - ManBits - 127) >= 2^-149), which the
//                              parameter check requires; the OCP elements leave 6 or more
//                              binades to spare, so the product is exact and needs no rounding.
// Pipeline: NumPipeRegs vapr_pipe_stage registers on the result; latency NumPipeRegs cycles
// (0: combinational), one block per cycle, back-pressure stalls without loss.
//
// Parameters
//   ExpBits, ManBits, Specials   the element format, as vapr_decode (vapr_block_quant lists
//                                the OCP elements)
//   BlockSize                    elements per block (OCP fixes 32)
//   NumPipeRegs                  pipeline registers, 0..
// Ports
//   clk_i, rst_ni, flush_i   clock, async active-low reset, synchronous flush (drops all)
//   codes_i     element codes, element i at [W*i +: W] (W = 1 + ExpBits + ManBits), as
//               vapr_block_quant writes them
//   scale_i     the block's E8M0 scale code
//   in_valid_i/in_ready_o, out_valid_o/out_ready_i   handshakes
//   values_o    FP32 bit patterns, element i at [32*i +: 32]
//   busy_o      some pipeline register holds a block
module vapr_block_dequant #(
  parameter int unsigned ExpBits = 2,
  parameter int unsigned ManBits = 1,
  parameter int unsigned Specials = vapr_pkg::SPECIALS_FINITE,
  parameter int unsigned BlockSize = 32,
  parameter int unsigned NumPipeRegs = 1
) (
  input  logic                          clk_i,
  input  logic                          rst_ni,
  input  logic                          flush_i,
  input  logic [(1+ExpBits+ManBits)*BlockSize-1:0] codes_i,
  input  logic [7:0]                    scale_i,
  input  logic                          in_valid_i,
  output logic                          in_ready_o,
  output logic [32*BlockSize-1:0]       values_o,
  output logic                          out_valid_o,
  input  logic                          out_ready_i,
  output logic                          busy_o
);
  localparam int unsigned W = 1 + ExpBits + ManBits;
  localparam int unsigned BIAS = (1 << (ExpBits - 1)) - 1;
  localparam int unsigned OW = 32 * BlockSize;

`ifndef SYNTHESIS
  initial begin
    if (ExpBits < 1 || ExpBits > 7 || ManBits < 1 || ManBits > 23)
      $fatal(1, "vapr_block_dequant: need 1 <= ExpBits <= 7 and 1 <= ManBits <= 23");
    // emin - ManBits - 127 >= -149, emin = 1 - BIAS: the products need no rounding.
    if (BIAS + ManBits > 23)
      $fatal(1, "vapr_block_dequant: the element's smallest value times 2^-127 is below FP32");
    if (BlockSize < 1) $fatal(1, "vapr_block_dequant: BlockSize must be at least 1");
  end
`endif

  logic                    scale_nan;
  logic [OW-1:0]           values;
  assign scale_nan = scale_i == 8'hFF;

  for (genvar i = 0; i < BlockSize; i++) begin : gen_lane
    logic [31:0] element;
    vapr_decode #(.ExpBits(ExpBits), .ManBits(ManBits), .Specials(Specials)) i_decode (
      .code_i(codes_i[W*i +: W]), .fp32_o(element));

    logic        sign;
    logic [7:0]  exp_in;
    logic [22:0] frac;
    assign {sign, exp_in, frac} = element;

    // The product's exponent field, two's complement: in [1 - 127, 254 + 127].
    logic [9:0]  prod_exp;
    logic [4:0]  sub_shift;  // right shift into the subnormal range, <= 23 (parameter check)
    logic [23:0] sub_sig;
    assign prod_exp = {2'd0, exp_in} + {2'd0, scale_i} - 10'd127;
    assign sub_shift = 5'(10'd1 - prod_exp);
    assign sub_sig = {1'b1, frac} >> sub_shift;

    logic [31:0] product;
    always_comb begin
      if (exp_in == 8'd0 || exp_in == 8'hFF) product = element;
      else if (!prod_exp[9] && prod_exp >= 10'd255) product = {sign, 8'hFF, 23'd0};
      else if (!prod_exp[9] && prod_exp != 10'd0) product = {sign, prod_exp[7:0], frac};
      else product = {sign, 8'd0, sub_sig[22:0]};
    end
    assign values[32*i +: 32] = scale_nan ? 32'h7FC00000 : product;

    // verilator lint_off UNUSED
    logic unused_sig;
    assign unused_sig = sub_sig[23];  // the hidden bit: shifted by at least one
    // verilator lint_on UNUSED
  end

  logic [NumPipeRegs:0]          out_valid, out_ready;
  logic [(NumPipeRegs+1)*OW-1:0] out_data;
  assign out_valid[0] = in_valid_i;
  assign in_ready_o = out_ready[0];
  assign out_data[OW-1:0] = values;
  for (genvar i = 0; i < NumPipeRegs; i++) begin : gen_out_regs
    vapr_pipe_stage #(.Width(OW)) i_stage (
      .clk_i, .rst_ni, .flush_i,
      .in_valid_i(out_valid[i]), .in_ready_o(out_ready[i]), .in_data_i(out_data[OW*i +: OW]),
      .out_valid_o(out_valid[i+1]), .out_ready_i(out_ready[i+1]),
      .out_data_o(out_data[OW*(i+1) +: OW])
    );
  end
  assign out_valid_o = out_valid[NumPipeRegs];
  assign out_ready[NumPipeRegs] = out_ready_i;
  assign values_o = out_data[OW*NumPipeRegs +: OW];

  always_comb begin
    busy_o = 1'b0;
    for (int i = 1; i <= NumPipeRegs; i++) busy_o = busy_o || out_valid[i];
  end

  // verilator lint_off UNUSED
  logic unused;
  assign unused = ^{clk_i, rst_ni, flush_i};
  // verilator lint_on UNUSED
endmodule
