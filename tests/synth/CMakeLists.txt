# Synthesis flow tests: parsers on canned tool output, then a few small real runs on OSU 0.18.
if(NOT VAPR_HAVE_YOSYS)
  return()
endif()
vapr_add_test(synth_test flow_test.cc share_report_test.cc)
target_link_libraries(synth_test PRIVATE vapr::synth)
target_compile_definitions(synth_test PRIVATE
  VAPR_SYNTH_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  VAPR_SYNTH_TEST_WORK="${CMAKE_CURRENT_BINARY_DIR}/synth-test-work"
  VAPR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# One format per library end to end through the CLI, from an empty work folder (no cache):
# Yosys + ABC mapping, OpenSTA timing and report_power on the tensor stimulus, about a second
# each on the 2-core build machine.
foreach(_lib osu018 nangate45 asap7)
  set(_work ${CMAKE_CURRENT_BINARY_DIR}/synth-e2e-${_lib})
  add_test(NAME synth_end_to_end_${_lib}
    COMMAND sh -c "rm -rf '${_work}' && '$<TARGET_FILE:vapr>' synth --unit encode --format e4m3fn --library ${_lib} --work-dir '${_work}' --power tensors")
  set_tests_properties(synth_end_to_end_${_lib} PROPERTIES
    PASS_REGULAR_EXPRESSION "${_lib}-encode-e4m3fn-505ps: [0-9.]+ s.*area +[0-9.]+ um\\^2, [0-9]+ cells.*STA min period +[0-9.]+ ps.*energy +[0-9.e+-]+ pJ per converted value")
endforeach()

# A retimed pipeline end to end: ABC moves the registers, OpenSTA times them register to
# register, and the bounded equivalence check proves the netlist is still the RTL.
set(_work ${CMAKE_CURRENT_BINARY_DIR}/synth-e2e-retimed)
add_test(NAME synth_retimed_end_to_end_asap7
  COMMAND sh -c "rm -rf '${_work}' && '$<TARGET_FILE:vapr>' synth --unit pipe --format e5m2 --pipe-regs 2 --retime --check-equivalence --work-dir '${_work}'")
set_tests_properties(synth_retimed_end_to_end_asap7 PROPERTIES
  PASS_REGULAR_EXPRESSION "asap7-pipe-e5m2-enc-rt-p2-505ps: [0-9.]+ s.*flops\\).*STA reg-to-reg +[0-9.]+ ps.*retiming +ABC retime -M [45].*equivalence +equivalent to the RTL over 14 cycles")
# Flags that need another flag say so.
add_test(NAME synth_retime_needs_a_pipe COMMAND vapr synth --unit encode --retime)
set_tests_properties(synth_retime_needs_a_pipe PROPERTIES
  PASS_REGULAR_EXPRESSION "--retime: only --unit pipe has retimable registers \\(got --unit encode\\)")
add_test(NAME synth_equivalence_needs_retime COMMAND vapr synth --unit pipe --check-equivalence)
set_tests_properties(synth_equivalence_needs_retime PROPERTIES
  PASS_REGULAR_EXPRESSION "--check-equivalence: only a --retime netlist is checked against its RTL")
