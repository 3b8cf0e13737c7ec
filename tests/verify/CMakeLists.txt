vapr_add_test(verify_test oracle_test.cc format_suite_test.cc exhaustive_test.cc)
target_link_libraries(verify_test PRIVATE vapr::verify)

# ml_dtypes (PyPI) as one more independent reference, through `vapr encode-file`.
# scripts/setup installs it; the test exists whenever the interpreter can import it.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import ml_dtypes, numpy"
                  RESULT_VARIABLE vapr_ml_dtypes_missing OUTPUT_QUIET ERROR_QUIET)
  if(vapr_ml_dtypes_missing EQUAL 0)
    add_test(NAME ml_dtypes_reference
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/ml_dtypes_reference.py
                     $<TARGET_FILE:vapr> ${CMAKE_CURRENT_BINARY_DIR}/ml_dtypes_work)
  else()
    message(STATUS "vapr: ml_dtypes not importable by ${Python3_EXECUTABLE}: its reference test is not built")
  endif()
endif()
