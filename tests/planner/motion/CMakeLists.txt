# Motion planner tests (added from planner/motion/CMakeLists.txt, before tests/CMakeLists.txt
# defines vapr_add_test, so the same steps are spelled out here).
enable_testing()
function(vapr_motion_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main vapr::planner_motion)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  vapr_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()

vapr_motion_test(planner_motion_test lbfgs_test.cc motion_planner_test.cc trace_capture_test.cc
                 plan_bench_shards_test.cc)
# CUDA against CPU; skips without a GPU (scripts/gpu/run_plan_bench.sh runs it there).
vapr_motion_test(planner_motion_cuda_test motion_cuda_test.cc)
