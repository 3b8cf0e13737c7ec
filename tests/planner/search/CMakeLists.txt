# Format search tests (added from planner/search/CMakeLists.txt when pagmo is found; the
# same steps as tests/planner/motion, for the same reason).
enable_testing()
add_executable(planner_search_test search_logic_test.cc planner_evaluator_test.cc)
target_link_libraries(planner_search_test PRIVATE GTest::gtest_main vapr::planner_search)
target_include_directories(planner_search_test PRIVATE ${PROJECT_SOURCE_DIR})
vapr_warnings(planner_search_test)
gtest_discover_tests(planner_search_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

