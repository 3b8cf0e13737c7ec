# libFuzzer targets (clang only): the text parsers and one per file schema. CTest runs each for a
# bounded number of inputs from its seed corpus; longer runs, keeping what they find:
#   ./fuzz_trace -max_total_time=600 NEW_DIR tests/fuzz/corpus/fuzz_trace
function(vapr_add_fuzzer target runs max_len)
  add_executable(${target} ${target}.cc)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${target} PRIVATE ${ARGN})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  if(VAPR_BUILD_TESTS)
    # New inputs go to the first corpus folder (in the build tree); the seeds stay read-only.
    file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/corpus_${target})
    add_test(NAME ${target} COMMAND ${target} -runs=${runs} -max_len=${max_len} -seed=1
             ${CMAKE_CURRENT_BINARY_DIR}/corpus_${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
    set_tests_properties(${target} PROPERTIES TIMEOUT 300)
  endif()
endfunction()

vapr_add_fuzzer(fuzz_format_name 50000 512 vapr::core)
vapr_add_fuzzer(fuzz_precision_config 50000 512 vapr::core)
# The file schemas: larger inputs, fewer runs, to keep CI's ASan stage short.
vapr_add_fuzzer(fuzz_trace 20000 8192 vapr::core)
if(TARGET vapr::gpu_model)
  vapr_add_fuzzer(fuzz_device_profile 20000 4096 vapr::gpu_model)
  vapr_add_fuzzer(fuzz_converter_timing 20000 8192 vapr::gpu_model)
endif()
if(TARGET vapr::planner)
  vapr_add_fuzzer(fuzz_problem_set 20000 8192 vapr::planner)
endif()
if(TARGET vapr::planner_motion)
  vapr_add_fuzzer(fuzz_tensor_dump_manifest 20000 4096 vapr::planner_motion)
endif()
if(TARGET vapr::planner_search)
  # Through a file, as the command reads it: fewer runs.
  vapr_add_fuzzer(fuzz_search_state 5000 8192 vapr::planner_search)
endif()
