# Motion planner tests (added from planner/motion/CMakeLists.txt, before tests/CMakeLists.txt
# defines vapr_add_test, so the same steps are spelled out here).
function(vapr_motion_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main vapr::planner_motion)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  vapr_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()

vapr_motion_test(planner_motion_test lbfgs_test.cc)
