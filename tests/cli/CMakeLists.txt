vapr_add_test(cli_test cli_test.cc)
# The same VAPR_WITH_* as the binary, so the table tests exactly the commands it has.
target_compile_definitions(cli_test PRIVATE VAPR_BINARY="$<TARGET_FILE:vapr>"
  VAPR_SOURCE_DIR="${PROJECT_SOURCE_DIR}" $<TARGET_PROPERTY:vapr,COMPILE_DEFINITIONS>)
add_dependencies(cli_test vapr)
target_link_libraries(cli_test PRIVATE vapr::core_headers nlohmann_json::nlohmann_json)

vapr_add_test(simulate_cli_test simulate_command_test.cc)
target_compile_definitions(simulate_cli_test PRIVATE VAPR_BINARY="$<TARGET_FILE:vapr>"
  VAPR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(simulate_cli_test vapr)
target_link_libraries(simulate_cli_test PRIVATE vapr::core nlohmann_json::nlohmann_json)

# Code and committed reports cannot drift apart unnoticed (not in sanitizer builds: another
# compiler may round the last digit differently).
if(NOT VAPR_SANITIZE)
  add_test(NAME committed_simulate_report
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/committed_reports_test.sh $<TARGET_FILE:vapr> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/committed_simulate_work)
endif()
