// Test fixture for the synthesis flow (not a vapr unit): a Width-bit adder whose sum passes
// through NumRegs output registers. Area grows with Width and the path is a carry chain, so
// the flow tests can check that areas and delays parse and move the right way.
module synth_fixture #(
  parameter int unsigned Width = 8,
  parameter int unsigned NumRegs = 0
) (
  input  logic             clk_i,
  input  logic [Width-1:0] a_i,
  input  logic [Width-1:0] b_i,
  output logic [Width:0]   sum_o
);
  logic [Width:0] sum;
  assign sum = a_i + b_i;
  if (NumRegs == 0) begin : gen_comb
    assign sum_o = sum;
  end else begin : gen_regs
    logic [Width:0] stage_q [NumRegs];
    always_ff @(posedge clk_i) begin
      stage_q[0] <= sum;
      for (int unsigned i = 1; i < NumRegs; i++) stage_q[i] <= stage_q[i-1];
    end
    assign sum_o = stage_q[NumRegs-1];
  end
endmodule
