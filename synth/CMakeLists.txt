# vapr::synth: the Yosys + ABC + OpenSTA flow behind `vapr synth` and reports/area_latency.*.
# Built only when Yosys was found (VAPR_HAVE_YOSYS); OpenSTA is looked up as VAPR_STA.
if(NOT VAPR_HAVE_YOSYS)
  return()
endif()

set(VAPR_OSU018_LIB /usr/share/qflow/tech/osu018/osu018_stdcells.lib CACHE FILEPATH
  "OSU 0.18 um Liberty file (Debian qflow-tech-osu018)")
if(NOT VAPR_STA)
  set(VAPR_STA sta)
endif()

add_library(vapr_synth STATIC
  src/cell_library.cpp
  src/flow.cpp
  src/unit.cpp
  src/sweep.cpp
  src/power.cpp
  src/report.cpp
  src/share_report.cpp
  src/equivalence.cpp)
add_library(vapr::synth ALIAS vapr_synth)
target_include_directories(vapr_synth PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vapr_synth PUBLIC vapr::core fmt::fmt nlohmann_json::nlohmann_json)
target_compile_definitions(vapr_synth PRIVATE
  VAPR_YOSYS_PROGRAM="${VAPR_YOSYS}"
  VAPR_STA_PROGRAM="${VAPR_STA}"
  VAPR_SYNTH_SCRIPT_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scripts"
  VAPR_SYNTH_FIXTURE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
  VAPR_SYNTH_WORK_DIR="${CMAKE_BINARY_DIR}/synth-work"
  VAPR_RTL_DIR="${PROJECT_SOURCE_DIR}/rtl"
  VAPR_OSU018_LIB="${VAPR_OSU018_LIB}")
vapr_warnings(vapr_synth)
