vapr_add_test(verify_test oracle_test.cc format_suite_test.cc)
target_link_libraries(verify_test PRIVATE vapr::verify)
