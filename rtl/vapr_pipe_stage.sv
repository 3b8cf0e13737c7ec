// vapr_pipe_stage: one valid/ready pipeline register (cvfpu style).
//
// The stage accepts a new item when it is empty or when its item leaves in the same cycle
// (in_ready_o = out_ready_i | !valid), so a chain of stages moves one item per cycle with no
// bubbles and stalls back-to-front. flush_i empties the stage (data are dropped).
//
// Parameters
//   Width   data bits
// Ports
//   clk_i, rst_ni          clock, asynchronous active-low reset (empties the stage)
//   flush_i                synchronous flush
//   in_valid_i/in_ready_o  upstream handshake, in_data_i transfers when both are high
//   out_valid_o/out_ready_i downstream handshake, out_data_o is the held item
module vapr_pipe_stage #(
  parameter int unsigned Width = 32
) (
  input  logic             clk_i,
  input  logic             rst_ni,
  input  logic             flush_i,
  input  logic             in_valid_i,
  output logic             in_ready_o,
  input  logic [Width-1:0] in_data_i,
  output logic             out_valid_o,
  input  logic             out_ready_i,
  output logic [Width-1:0] out_data_o
);
  logic             valid_q;
  logic [Width-1:0] data_q;

  assign in_ready_o = out_ready_i || !valid_q;

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) valid_q <= 1'b0;
    else if (flush_i) valid_q <= 1'b0;
    else if (in_ready_o) valid_q <= in_valid_i;
  end

  always_ff @(posedge clk_i) begin
    if (in_ready_o && in_valid_i) data_q <= in_data_i;
  end

  assign out_valid_o = valid_q;
  assign out_data_o = data_q;
endmodule
