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
