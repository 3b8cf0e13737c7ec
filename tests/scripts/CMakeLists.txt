# The GPU-side report scripts (scripts/gpu/*.py) on small hand-made inputs: they turn device
# results into committed reports, so a wrong count there would be a wrong figure.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME search_report_scripts
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/search_report_scripts_test.py
                   ${PROJECT_SOURCE_DIR}/scripts/gpu ${CMAKE_CURRENT_BINARY_DIR}/search_report_scripts_work)
endif()
