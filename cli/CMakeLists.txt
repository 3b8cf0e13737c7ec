# The `vapr` command-line tool.
add_executable(vapr
  main.cpp
  formats_command.cpp
  convert_command.cpp
  verify_formats_command.cpp
  encode_file_command.cpp
  trace_command.cpp
  simulate_command.cpp
  validate_model_command.cpp
  validate_slices_command.cpp)
target_include_directories(vapr PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(vapr PRIVATE vapr::core vapr::parallel vapr::verify vapr::gpu_model CLI11::CLI11
                      nlohmann_json::nlohmann_json)
# `vapr simulate` finds the repository's traces, configurations and reports here when the
# current directory is not a checkout.
target_compile_definitions(vapr PRIVATE VAPR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vapr_warnings(vapr)
if(VAPR_HAVE_YOSYS)
  target_sources(vapr PRIVATE synth_command.cpp)
  target_link_libraries(vapr PRIVATE vapr::synth)
  target_compile_definitions(vapr PRIVATE VAPR_WITH_SYNTH=1)
endif()
if(VAPR_HAVE_VERILATOR)
  target_sources(vapr PRIVATE rtl_verify_command.cpp rtl_verify_blocks_command.cpp rtl_replay_command.cpp)
  target_link_libraries(vapr PRIVATE vapr::rtl_model)
  # The rtl-verify state's key: the sources of the units it checks (the fixed-format top and
  # the configurable unit's), so that changed RTL restarts their exhaustive progress.
  vapr_source_hash(vapr rtl_verify_units kRtlVerifyUnitsHash
    ${PROJECT_SOURCE_DIR}/rtl/vapr_pkg.sv ${PROJECT_SOURCE_DIR}/rtl/vapr_encode.sv
    ${PROJECT_SOURCE_DIR}/rtl/vapr_decode.sv ${PROJECT_SOURCE_DIR}/rtl/vapr_pack.sv
    ${PROJECT_SOURCE_DIR}/rtl/vapr_unpack.sv ${PROJECT_SOURCE_DIR}/rtl/vapr_cast_multi.sv
    ${PROJECT_SOURCE_DIR}/rtl/verif/vapr_verif_fixed_top.sv ${PROJECT_SOURCE_DIR}/rtl/verif/vapr_verif_multi_top.sv)
  # The no-mantissa units (M = 0) are keyed apart, so each set's progress follows its own sources.
  vapr_source_hash(vapr rtl_verify_m0_units kRtlVerifyM0UnitsHash
    ${PROJECT_SOURCE_DIR}/rtl/vapr_pkg.sv ${PROJECT_SOURCE_DIR}/rtl/vapr_encode_m0.sv
    ${PROJECT_SOURCE_DIR}/rtl/vapr_decode_m0.sv ${PROJECT_SOURCE_DIR}/rtl/verif/vapr_verif_m0_top.sv)
  target_compile_definitions(vapr PRIVATE VAPR_WITH_RTL=1)
endif()
if(TARGET vapr::planner_motion)
  target_sources(vapr PRIVATE plan_bench_command.cpp)
  target_link_libraries(vapr PRIVATE vapr::planner_motion)
  target_compile_definitions(vapr PRIVATE VAPR_WITH_PLANNER=1)
endif()
if(TARGET vapr::planner_search)
  target_sources(vapr PRIVATE search_command.cpp)
  target_link_libraries(vapr PRIVATE vapr::planner_search)
  target_compile_definitions(vapr PRIVATE VAPR_WITH_SEARCH=1)
endif()
if(VAPR_HAVE_SYSTEMC AND VAPR_HAVE_VERILATOR)
  target_sources(vapr PRIVATE sim_command.cpp)
  target_link_libraries(vapr PRIVATE vapr::sim)
  target_compile_definitions(vapr PRIVATE VAPR_WITH_SIM=1)
endif()

install(TARGETS vapr RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
