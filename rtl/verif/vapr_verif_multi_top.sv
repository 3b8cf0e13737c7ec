// vapr_verif_multi_top: LANES copies of vapr_cast_multi sharing one format select, rounding,
// flush and op, so one Verilated evaluation converts LANES operands. formats_o exposes
// vapr_pkg::FORMATS so the C++ harness learns the table from the model. Simulation only.
module vapr_verif_multi_top #(
  parameter int unsigned LANES = 16
) (
  input  logic [vapr_pkg::FMT_SEL_W-1:0]                   fmt_sel_i,
  input  logic [1:0]                                       rnd_mode_i,
  input  logic                                             ftz_i,
  input  logic                                             op_i,
  input  logic [32*LANES-1:0]                              operand_i,
  input  logic [32*LANES-1:0]                              rand_i,
  output logic [32*LANES-1:0]                              result_o,
  output logic [vapr_pkg::NUM_FORMATS*vapr_pkg::FMT_ENTRY_W-1:0] formats_o
);
  assign formats_o = vapr_pkg::FORMATS;
  for (genvar l = 0; l < LANES; l++) begin : gen_lane
    vapr_cast_multi i_multi (
      .fmt_sel_i, .rnd_mode_i, .ftz_i, .op_i,
      .operand_i(operand_i[32*l +: 32]), .rand_i(rand_i[32*l +: 32]),
      .result_o(result_o[32*l +: 32]));
  end
endmodule
