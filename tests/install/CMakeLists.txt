# The installed library from a project outside this tree (find_package and pkg-config). Not in
# sanitizer builds: their static libraries need the sanitizer runtime a plain consumer lacks.
if(NOT VAPR_SANITIZE)
  add_test(NAME install_consumer
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/work)
  set_tests_properties(install_consumer PROPERTIES TIMEOUT 300)
endif()
