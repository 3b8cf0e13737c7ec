# sim/: the SystemC cycle-level model of converter units in one SM's memory path.
#
# vapr::sim (only with SystemC and Verilator): Verilated SystemC models of the real RTL
# units plus the memory path around them, behind a plain C++ API (vapr/sim/*.h) that
# includes no SystemC header, so C++20 clients (the CLI) never see SystemC.
#   Vvapr_sim_slice_p<N>   sim/rtl/vapr_sim_slice.sv (vapr_cast_multi lanes + vapr_pipe_stage)
#                          with NumPipeRegs = N, for N in VAPR_SIM_PIPE_REGS; built with FST
#                          tracing for `vapr sim --wave` (a run without --wave never opens a
#                          trace file, so it pays only Verilator's activity flags)
#   Vvapr_cast_pipe_p<N>   rtl/vapr_cast_pipe.sv as it is (e4m3fn encode), NumPipeRegs = N
# Debian's SystemC 2.3.4 is built for C++17; the model compiles as C++20 (vapr::core needs
# it) with SC_CPLUSPLUS=201703L, so its headers pick the library's C++17 API.
if(NOT (VAPR_HAVE_SYSTEMC AND VAPR_HAVE_VERILATOR))
  return()
endif()

set(VAPR_SIM_PIPE_REGS 0 1 2 4 CACHE INTERNAL "NumPipeRegs variants of the simulator's slice")
set(VAPR_SIM_CAST_PIPE_REGS 0 1 3 CACHE INTERNAL "NumPipeRegs variants of vapr_cast_pipe")

add_library(vapr_sim STATIC
  src/slice.cpp
  src/converter_unit.cpp
  src/memory_path.cpp
  src/model_run.cpp
  src/sim_config.cpp
  src/converter_timing.cpp
  src/block_timing.cpp)
add_library(vapr::sim ALIAS vapr_sim)
target_include_directories(vapr_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# vapr::rtl_model: the runtime format table is read from the Verilated configurable unit.
target_link_libraries(vapr_sim PUBLIC vapr::core vapr::gpu_model
  PRIVATE vapr::rtl_model PkgConfig::SYSTEMC nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(vapr_sim PRIVATE SC_CPLUSPLUS=201703L
)
set_source_files_properties(
  src/slice.cpp
  src/slice.cpp src/converter_unit.cpp src/memory_path.cpp src/model_run.cpp src/sim_config.cpp
  src/converter_timing.cpp src/block_timing.cpp
  PROPERTIES COMPILE_OPTIONS "-Wall;-Wextra;-Wshadow")

set(VAPR_SIM_VERILATOR_ARGS -O3 -Wall --x-assign fast --x-initial fast)
foreach(regs ${VAPR_SIM_PIPE_REGS})
  verilate(vapr_sim SYSTEMC TRACE_FST
    SOURCES ${CMAKE_SOURCE_DIR}/rtl/vapr_pkg.sv ${CMAKE_SOURCE_DIR}/rtl/vapr_pipe_stage.sv
            ${CMAKE_SOURCE_DIR}/rtl/vapr_cast_multi.sv ${CMAKE_CURRENT_SOURCE_DIR}/rtl/vapr_sim_slice.sv
    TOP_MODULE vapr_sim_slice PREFIX Vvapr_sim_slice_p${regs}
    VERILATOR_ARGS ${VAPR_SIM_VERILATOR_ARGS} -GNumPipeRegs=${regs})
endforeach()
foreach(regs ${VAPR_SIM_CAST_PIPE_REGS})
  verilate(vapr_sim SYSTEMC
    SOURCES ${CMAKE_SOURCE_DIR}/rtl/vapr_pkg.sv ${CMAKE_SOURCE_DIR}/rtl/vapr_pipe_stage.sv
            ${CMAKE_SOURCE_DIR}/rtl/vapr_encode.sv ${CMAKE_SOURCE_DIR}/rtl/vapr_decode.sv
            ${CMAKE_SOURCE_DIR}/rtl/vapr_cast_pipe.sv
    TOP_MODULE vapr_cast_pipe PREFIX Vvapr_cast_pipe_p${regs}
    VERILATOR_ARGS ${VAPR_SIM_VERILATOR_ARGS} -GNumPipeRegs=${regs} -GTagWidth=16)
endforeach()
