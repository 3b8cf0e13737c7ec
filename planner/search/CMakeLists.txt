# vapr::planner_search: the per-tensor format search behind `vapr search` (binary search over
# widths, then NSGA-II from pagmo). Optional: without pagmo the library and the command are
# not built.
find_package(Pagmo CONFIG QUIET)
if(NOT Pagmo_FOUND)
  message(STATUS "vapr: pagmo not found, `vapr search` is not built")
  return()
endif()
add_library(vapr_planner_search STATIC
  search_space.cpp
  evaluator.cpp
  width_search.cpp
  nsga_search.cpp
  planner_evaluator.cpp
  work_weights.cpp
  distributed_evaluator.cpp
  format_search.cpp
  trade_report.cpp)
add_library(vapr::planner_search ALIAS vapr_planner_search)
target_link_libraries(vapr_planner_search
  PUBLIC vapr::planner_motion vapr::parallel vapr::gpu_model nlohmann_json::nlohmann_json
  PRIVATE Pagmo::pagmo fmt::fmt Threads::Threads)
vapr_warnings(vapr_planner_search)

# Its tests live in tests/planner/search (added from here, as planner/motion does).
if(VAPR_BUILD_TESTS)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tests/planner/search ${PROJECT_BINARY_DIR}/tests/planner/search)
  set_property(DIRECTORY ${PROJECT_SOURCE_DIR} APPEND PROPERTY TEST_INCLUDE_FILES
               ${PROJECT_BINARY_DIR}/tests/planner/search/CTestTestfile.cmake)
endif()
