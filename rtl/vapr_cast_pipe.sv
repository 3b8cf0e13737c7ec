// vapr_cast_pipe: a fixed-format converter (vapr_encode or vapr_decode) with a valid/ready
// handshake and NumPipeRegs pipeline registers, so one design can be retimed for a clock.
//
// Latency: an operation accepted in cycle c (in_valid_i && in_ready_o at the clock edge
// ending cycle c) is presented on out_valid_o in cycle c + NumPipeRegs when the pipeline is
// not stalled (NumPipeRegs = 0: combinational, result in the same cycle). Throughput: one
// operation per cycle. Every stage is a vapr_pipe_stage, so back-pressure (out_ready_i low)
// stalls the stages front to back without losing or duplicating an operation.
// PipeConfig places the registers (as cvfpu's PipeConfig):
//   0 BEFORE       all registers on the operand, before the datapath (default)
//   1 AFTER        all registers on the result
//   2 DISTRIBUTED  NumPipeRegs/2 before, the rest after
//   3 RETIMED      all registers before the datapath, as one shift register with a single
//                  enable (the pipeline advances when its last register is empty or taken)
//                  and no reset on the data, so synthesis retiming (`abc -dff`, which keeps
//                  flops of one clock and enable together) can move them into the datapath.
//                  A stall freezes every stage, so a bubble is not squeezed out; latency and
//                  throughput unstalled are as above.
// Configs 0-2 use vapr_pipe_stage, whose per-stage enable pins each register where it is.
//
// Parameters
//   ExpBits, ManBits, Specials, Saturate, Rounding, FlushSubnormals   as vapr_encode
//   Direction    0: FP32 -> FPn (result_o = code, zero-extended); 1: FPn -> FP32
//   NumPipeRegs  pipeline registers, 0.. (0 = combinational)
//   PipeConfig   register placement, see above
//   TagWidth     bits of tag_i/tag_o, carried alongside each operation (for the caller's IDs)
// Ports
//   clk_i, rst_ni, flush_i   clock, async active-low reset, synchronous flush (drops all)
//   operand_i    FP32 bits (Direction 0) or an FPn code in the low bits (Direction 1)
//   rand_i       random word for stochastic rounding
//   tag_i/tag_o  caller tag, leaves with its result
//   in_valid_i/in_ready_o, out_valid_o/out_ready_i   handshakes
//   result_o     converted value
//   busy_o       some pipeline register holds an operation
module vapr_cast_pipe #(
  parameter int unsigned ExpBits = 4,
  parameter int unsigned ManBits = 3,
  parameter int unsigned Specials = vapr_pkg::SPECIALS_NANONLY,
  parameter bit Saturate = 1'b1,
  parameter int unsigned Rounding = vapr_pkg::RND_RNE,
  parameter bit FlushSubnormals = 1'b0,
  parameter bit Direction = 1'b0,
  parameter int unsigned NumPipeRegs = 1,
  parameter int unsigned PipeConfig = 0,
  parameter int unsigned TagWidth = 1
) (
  input  logic                clk_i,
  input  logic                rst_ni,
  input  logic                flush_i,
  input  logic [31:0]         operand_i,
  input  logic [31:0]         rand_i,
  input  logic [TagWidth-1:0] tag_i,
  input  logic                in_valid_i,
  output logic                in_ready_o,
  output logic [31:0]         result_o,
  output logic [TagWidth-1:0] tag_o,
  output logic                out_valid_o,
  input  logic                out_ready_i,
  output logic                busy_o
);
  localparam int unsigned NUM_INP = (PipeConfig == 0) ? NumPipeRegs :
                                    (PipeConfig == 2) ? NumPipeRegs / 2 : 0;
  localparam int unsigned NUM_RET = (PipeConfig == 3) ? NumPipeRegs : 0;
  localparam int unsigned NUM_OUT = NumPipeRegs - NUM_INP - NUM_RET;
  localparam int unsigned IW = 64 + TagWidth;  // operand, rand, tag
  localparam int unsigned OW = 32 + TagWidth;  // result, tag
  localparam int unsigned W = 1 + ExpBits + ManBits;

`ifndef SYNTHESIS
  initial begin
    if (PipeConfig > 3) $fatal(1, "vapr_cast_pipe: PipeConfig must be 0, 1, 2 or 3");
  end
`endif

  // Input side: stage i drives inp_*[i+1]; inp_*[0] is the unit's input (RETIMED: the last
  // register of its shift register).
  logic [NUM_INP:0]      inp_valid, inp_ready;
  logic [(NUM_INP+1)*IW-1:0] inp_data;
  logic ret_busy;
  generate
    if (NUM_RET > 0) begin : gen_retimed
      logic               advance;
      logic [NUM_RET-1:0] valid_q;
      logic [IW-1:0]      data_q [NUM_RET];
      assign advance = !valid_q[NUM_RET-1] || inp_ready[0];
      always_ff @(posedge clk_i or negedge rst_ni) begin
        if (!rst_ni) begin
          valid_q <= '0;
        end else if (flush_i) begin
          valid_q <= '0;
        end else if (advance) begin
          for (int i = NUM_RET - 1; i > 0; i--) valid_q[i] <= valid_q[i-1];
          valid_q[0] <= in_valid_i;
        end
      end
      always_ff @(posedge clk_i) begin
        if (advance) begin
          for (int i = NUM_RET - 1; i > 0; i--) data_q[i] <= data_q[i-1];
          data_q[0] <= {tag_i, rand_i, operand_i};
        end
      end
      assign in_ready_o = advance;
      assign inp_valid[0] = valid_q[NUM_RET-1];
      assign inp_data[IW-1:0] = data_q[NUM_RET-1];
      assign ret_busy = |valid_q;
    end else begin : gen_ports
      assign in_ready_o = inp_ready[0];
      assign inp_valid[0] = in_valid_i;
      assign inp_data[IW-1:0] = {tag_i, rand_i, operand_i};
      assign ret_busy = 1'b0;
    end
  endgenerate
  for (genvar i = 0; i < NUM_INP; i++) begin : gen_inp_regs
    vapr_pipe_stage #(.Width(IW)) i_stage (
      .clk_i, .rst_ni, .flush_i,
      .in_valid_i(inp_valid[i]), .in_ready_o(inp_ready[i]), .in_data_i(inp_data[IW*i +: IW]),
      .out_valid_o(inp_valid[i+1]), .out_ready_i(inp_ready[i+1]),
      .out_data_o(inp_data[IW*(i+1) +: IW])
    );
  end

  // Datapath.
  logic [31:0] op_operand, op_rand, op_result;
  logic [TagWidth-1:0] op_tag;
  assign {op_tag, op_rand, op_operand} = inp_data[IW*NUM_INP +: IW];
  generate
    if (Direction == 1'b0) begin : gen_encode
      logic [W-1:0] code;
      vapr_encode #(
        .ExpBits(ExpBits), .ManBits(ManBits), .Specials(Specials), .Saturate(Saturate),
        .Rounding(Rounding), .FlushSubnormals(FlushSubnormals)
      ) i_encode (.fp32_i(op_operand), .rand_i(op_rand), .code_o(code));
      assign op_result = 32'(code);
    end else begin : gen_decode
      vapr_decode #(.ExpBits(ExpBits), .ManBits(ManBits), .Specials(Specials)) i_decode (
        .code_i(op_operand[W-1:0]), .fp32_o(op_result));
    end
  endgenerate

  // Output side: stage i drives out_*[i+1]; out_*[NUM_OUT] is the unit's output.
  logic [NUM_OUT:0]      out_valid, out_ready;
  logic [(NUM_OUT+1)*OW-1:0] out_data;
  assign out_valid[0] = inp_valid[NUM_INP];
  assign inp_ready[NUM_INP] = out_ready[0];
  assign out_data[OW-1:0] = {op_tag, op_result};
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
  assign {tag_o, result_o} = out_data[OW*NUM_OUT +: OW];

  // busy: a register holds an operation (index 0 of each chain is not a register).
  always_comb begin
    busy_o = ret_busy;
    for (int i = 1; i <= NUM_INP; i++) busy_o = busy_o || inp_valid[i];
    for (int i = 1; i <= NUM_OUT; i++) busy_o = busy_o || out_valid[i];
  end

  // verilator lint_off UNUSED
  logic unused;
  assign unused = ^{op_operand, op_rand, clk_i, rst_ni, flush_i};
  // verilator lint_on UNUSED
endmodule
