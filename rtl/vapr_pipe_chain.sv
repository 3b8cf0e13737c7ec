// vapr_pipe_chain: NumRegs vapr_pipe_stage registers in a row (0: wires), valid/ready.
//
// The chain moves one item per cycle with no bubbles and stalls back-to-front, as each stage
// does; busy_o says some register holds an item. The NVFP4 units build their pipelines from it.
//
// Parameters
//   Width     data bits
//   NumRegs   registers, 0..
// Ports
//   clk_i, rst_ni, flush_i   clock, asynchronous active-low reset, synchronous flush (drops all)
//   in_valid_i/in_ready_o, in_data_i     upstream handshake and data
//   out_valid_o/out_ready_i, out_data_o  downstream handshake and data
//   busy_o                                some register holds an item
module vapr_pipe_chain #(
  parameter int unsigned Width = 32,
  parameter int unsigned NumRegs = 1
) (
  input  logic             clk_i,
  input  logic             rst_ni,
  input  logic             flush_i,
  input  logic             in_valid_i,
  output logic             in_ready_o,
  input  logic [Width-1:0] in_data_i,
  output logic             out_valid_o,
  input  logic             out_ready_i,
  output logic [Width-1:0] out_data_o,
  output logic             busy_o
);
  logic [NumRegs:0]           valid, ready;
  logic [(NumRegs+1)*Width-1:0] data;
  assign valid[0] = in_valid_i;
  assign in_ready_o = ready[0];
  assign data[Width-1:0] = in_data_i;
  for (genvar i = 0; i < NumRegs; i++) begin : gen_regs
    vapr_pipe_stage #(.Width(Width)) i_stage (
      .clk_i, .rst_ni, .flush_i,
      .in_valid_i(valid[i]), .in_ready_o(ready[i]), .in_data_i(data[Width*i +: Width]),
      .out_valid_o(valid[i+1]), .out_ready_i(ready[i+1]), .out_data_o(data[Width*(i+1) +: Width])
    );
  end
  assign out_valid_o = valid[NumRegs];
  assign ready[NumRegs] = out_ready_i;
  assign out_data_o = data[Width*NumRegs +: Width];

  always_comb begin
    busy_o = 1'b0;
    for (int i = 1; i <= NumRegs; i++) busy_o = busy_o || valid[i];
  end

  // verilator lint_off UNUSED
  logic unused;
  assign unused = ^{clk_i, rst_ni, flush_i};  // NumRegs = 0 has no register
  // verilator lint_on UNUSED
endmodule
