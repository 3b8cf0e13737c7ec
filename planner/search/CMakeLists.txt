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

# What decides an evaluation's result, for the state file's key (evaluator.h): the planner and
# its kernels, the genome-to-configuration mapping and the evaluator, the format library and
# the robot. Not the search's own logic (which configurations it asks for) nor its reports.
file(GLOB_RECURSE vapr_planner_hashed CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/planner/*.h ${PROJECT_SOURCE_DIR}/planner/*.cpp
     ${PROJECT_SOURCE_DIR}/planner/*.cu ${PROJECT_SOURCE_DIR}/planner/*.cuh)
list(FILTER vapr_planner_hashed EXCLUDE REGEX
     "/planner/search/(evaluator|width_search|nsga_search|distributed_evaluator|format_search|trade_report)\\.")
file(GLOB vapr_core_hashed CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/core/include/vapr/core/*.h
     ${PROJECT_SOURCE_DIR}/core/src/format_name.cpp ${PROJECT_SOURCE_DIR}/core/src/precision_config.cpp)
file(GLOB vapr_robot_hashed CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/data/robots/franka/*.urdf
     ${PROJECT_SOURCE_DIR}/data/robots/franka/*.yaml)
vapr_source_hash(vapr_planner_search planner kPlannerHash ${vapr_planner_hashed} ${vapr_core_hashed} ${vapr_robot_hashed})

# Its tests live in tests/planner/search (added from here, as planner/motion does).
if(VAPR_BUILD_TESTS)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tests/planner/search ${PROJECT_BINARY_DIR}/tests/planner/search)
  set_property(DIRECTORY ${PROJECT_SOURCE_DIR} APPEND PROPERTY TEST_INCLUDE_FILES
               ${PROJECT_BINARY_DIR}/tests/planner/search/CTestTestfile.cmake)
endif()
