vapr_add_test(cli_test cli_test.cc)
target_compile_definitions(cli_test PRIVATE VAPR_BINARY="$<TARGET_FILE:vapr>")
add_dependencies(cli_test vapr)
target_link_libraries(cli_test PRIVATE vapr::core_headers nlohmann_json::nlohmann_json)
