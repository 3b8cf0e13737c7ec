# Format search tests (added from planner/search/CMakeLists.txt when pagmo is found; the
# same steps as tests/planner/motion, for the same reason).
enable_testing()
add_executable(planner_search_test search_logic_test.cc planner_evaluator_test.cc trade_report_test.cc)
target_link_libraries(planner_search_test PRIVATE GTest::gtest_main vapr::planner_search)
target_include_directories(planner_search_test PRIVATE ${PROJECT_SOURCE_DIR})
vapr_warnings(planner_search_test)
gtest_discover_tests(planner_search_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

# The command's bad-input table runs the built binary (cli/ defines the target later; the
# generator expression and the dependency resolve at generation time).
add_executable(search_command_test search_command_test.cc)
target_link_libraries(search_command_test PRIVATE GTest::gtest_main)
target_include_directories(search_command_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(search_command_test PRIVATE VAPR_BINARY="$<TARGET_FILE:vapr>")
add_dependencies(search_command_test vapr)
vapr_warnings(search_command_test)
gtest_discover_tests(search_command_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
