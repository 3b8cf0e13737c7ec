# GoogleTest suites, one folder per source folder.
function(vapr_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  vapr_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()

add_subdirectory(core)
add_subdirectory(verify)
add_subdirectory(cli)
foreach(part parallel rtl synth gpu_model sim planner traces scripts install)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()

# The Python module (python/): bit-exact with the CLI on the boundary set, against ml_dtypes.
if(TARGET vapr_python)
  add_test(NAME python_module
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/vapr_module_test.py
                   $<TARGET_FILE_DIR:vapr_python> $<TARGET_FILE:vapr>)
endif()

# The repository stands alone: the data-reading commands never look into the team folder beside
# the clone (strace; the script names the path it checks).
find_program(VAPR_STRACE strace)
if(VAPR_STRACE AND NOT VAPR_SANITIZE)  # LeakSanitizer cannot run under ptrace
  add_test(NAME no_shared_reads
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/standalone/no_shared_reads_test.sh $<TARGET_FILE:vapr>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/no_shared_reads_work)
endif()
