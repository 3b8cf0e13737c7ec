# libFuzzer targets (clang only) for the text parsers. CTest runs each for a bounded number of
# inputs from its seed corpus; longer runs: ./fuzz_format_name -max_total_time=600 NEW_DIR SEED_DIR
foreach(target fuzz_format_name fuzz_precision_config)
  add_executable(${target} ${target}.cc)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${target} PRIVATE vapr::core)
  if(VAPR_BUILD_TESTS)
    # New inputs go to the first corpus folder (in the build tree); the seeds stay read-only.
    file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/corpus_${target})
    add_test(NAME ${target} COMMAND ${target} -runs=50000 -max_len=512 -seed=1
             ${CMAKE_CURRENT_BINARY_DIR}/corpus_${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
    set_tests_properties(${target} PROPERTIES TIMEOUT 300)
  endif()
endforeach()
