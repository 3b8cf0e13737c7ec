# rtl/: SystemVerilog converter units (*.sv here), the Verilator verification tops
# (verif/) and the C++ harness that drives their Verilated models (harness/).
#
# vapr::rtl_model (only when Verilator is found): the Verilated tops in one library:
#   Vvapr_verif_fixed_top  every fixed-format encoder (Part 0; no tracing: the fast path)
#   Vvapr_verif_codec_top  the same top's decoders, packers and unpackers (Part 1)
#   Vvapr_verif_multi_top  vapr_cast_multi lanes (no tracing)
#   Vvapr_verif_pipe_top   the handshake units, built with FST tracing (small)
#   Vvapr_verif_wave_top   one vapr_cast_multi lane with FST tracing: `rtl-verify --wave`
#   Vvapr_verif_block_top  the OCP MX block quantisers and dequantisers (no tracing)
#   Vvapr_verif_m0_top     the no-mantissa (EkM0) encoders and decoders (no tracing)
#   Vvapr_verif_nvfp4_top  the NVFP4 quantiser and dequantiser, and the FP32 divider and
#                          multiplier they are built from (no tracing)
set(VAPR_RTL_UNIT_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/vapr_pkg.sv
  ${CMAKE_CURRENT_SOURCE_DIR}/vapr_encode.sv
  ${CMAKE_CURRENT_SOURCE_DIR}/vapr_decode.sv
  ${CMAKE_CURRENT_SOURCE_DIR}/vapr_pack.sv
  ${CMAKE_CURRENT_SOURCE_DIR}/vapr_unpack.sv
  ${CMAKE_CURRENT_SOURCE_DIR}/vapr_pipe_stage.sv
  ${CMAKE_CURRENT_SOURCE_DIR}/vapr_pipe_chain.sv
  ${CMAKE_CURRENT_SOURCE_DIR}/vapr_cast_pipe.sv
  ${CMAKE_CURRENT_SOURCE_DIR}/vapr_cast_multi.sv
  ${CMAKE_CURRENT_SOURCE_DIR}/vapr_block_quant.sv
  ${CMAKE_CURRENT_SOURCE_DIR}/vapr_block_dequant.sv
  ${CMAKE_CURRENT_SOURCE_DIR}/vapr_encode_m0.sv
  ${CMAKE_CURRENT_SOURCE_DIR}/vapr_decode_m0.sv
  ${CMAKE_CURRENT_SOURCE_DIR}/vapr_fp32_normalise.sv
  ${CMAKE_CURRENT_SOURCE_DIR}/vapr_fp32_round.sv
  ${CMAKE_CURRENT_SOURCE_DIR}/vapr_fp32_div.sv
  ${CMAKE_CURRENT_SOURCE_DIR}/vapr_fp32_mul.sv
  ${CMAKE_CURRENT_SOURCE_DIR}/vapr_nvfp4_quant.sv
  ${CMAKE_CURRENT_SOURCE_DIR}/vapr_nvfp4_dequant.sv
  CACHE INTERNAL "vapr RTL units, package first")
set(VAPR_RTL_VERIF_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/verif/vapr_verif_fixed_top.sv
  ${CMAKE_CURRENT_SOURCE_DIR}/verif/vapr_verif_multi_top.sv
  ${CMAKE_CURRENT_SOURCE_DIR}/verif/vapr_verif_pipe_top.sv
  ${CMAKE_CURRENT_SOURCE_DIR}/verif/vapr_verif_block_top.sv
  ${CMAKE_CURRENT_SOURCE_DIR}/verif/vapr_verif_m0_top.sv
  ${CMAKE_CURRENT_SOURCE_DIR}/verif/vapr_verif_nvfp4_top.sv
  CACHE INTERNAL "vapr RTL verification tops")

if(NOT VAPR_HAVE_VERILATOR)
  return()
endif()

add_library(vapr_rtl_model STATIC harness/src/models.cpp harness/src/block_exhaustive.cpp harness/src/nvfp4_check.cpp)
add_library(vapr::rtl_model ALIAS vapr_rtl_model)
target_include_directories(vapr_rtl_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/harness/include)
target_link_libraries(vapr_rtl_model PUBLIC vapr::core vapr::verify)
set_source_files_properties(harness/src/models.cpp PROPERTIES
  COMPILE_OPTIONS "-Wall;-Wextra;-Wshadow")

# -O3: Verilator's own optimisations; --x-assign/--x-initial fast: no X randomisation code.
set(VAPR_VERILATOR_ARGS -O3 -Wall --x-assign fast --x-initial fast --output-split 20000)
verilate(vapr_rtl_model
  SOURCES ${VAPR_RTL_UNIT_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/verif/vapr_verif_fixed_top.sv
  TOP_MODULE vapr_verif_fixed_top PREFIX Vvapr_verif_fixed_top
  VERILATOR_ARGS ${VAPR_VERILATOR_ARGS} -GPart=0)
verilate(vapr_rtl_model
  SOURCES ${VAPR_RTL_UNIT_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/verif/vapr_verif_fixed_top.sv
  TOP_MODULE vapr_verif_fixed_top PREFIX Vvapr_verif_codec_top
  VERILATOR_ARGS ${VAPR_VERILATOR_ARGS} -GPart=1)
verilate(vapr_rtl_model
  SOURCES ${VAPR_RTL_UNIT_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/verif/vapr_verif_multi_top.sv
  TOP_MODULE vapr_verif_multi_top PREFIX Vvapr_verif_multi_top
  VERILATOR_ARGS ${VAPR_VERILATOR_ARGS})
verilate(vapr_rtl_model TRACE_FST
  SOURCES ${VAPR_RTL_UNIT_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/verif/vapr_verif_pipe_top.sv
  TOP_MODULE vapr_verif_pipe_top PREFIX Vvapr_verif_pipe_top
  VERILATOR_ARGS ${VAPR_VERILATOR_ARGS})
verilate(vapr_rtl_model TRACE_FST
  SOURCES ${VAPR_RTL_UNIT_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/verif/vapr_verif_multi_top.sv
  TOP_MODULE vapr_verif_multi_top PREFIX Vvapr_verif_wave_top
  VERILATOR_ARGS ${VAPR_VERILATOR_ARGS} -GLANES=1)
verilate(vapr_rtl_model
  SOURCES ${VAPR_RTL_UNIT_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/verif/vapr_verif_block_top.sv
  TOP_MODULE vapr_verif_block_top PREFIX Vvapr_verif_block_top
  VERILATOR_ARGS ${VAPR_VERILATOR_ARGS})
verilate(vapr_rtl_model
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/vapr_pkg.sv ${CMAKE_CURRENT_SOURCE_DIR}/vapr_encode_m0.sv
    ${CMAKE_CURRENT_SOURCE_DIR}/vapr_decode_m0.sv ${CMAKE_CURRENT_SOURCE_DIR}/verif/vapr_verif_m0_top.sv
  TOP_MODULE vapr_verif_m0_top PREFIX Vvapr_verif_m0_top
  VERILATOR_ARGS ${VAPR_VERILATOR_ARGS})
verilate(vapr_rtl_model
  SOURCES ${VAPR_RTL_UNIT_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/verif/vapr_verif_nvfp4_top.sv
  TOP_MODULE vapr_verif_nvfp4_top PREFIX Vvapr_verif_nvfp4_top
  VERILATOR_ARGS ${VAPR_VERILATOR_ARGS})
# Verilator's own headers are not held to vapr's warning flags.
target_include_directories(vapr_rtl_model SYSTEM PUBLIC ${VERILATOR_ROOT}/include ${VERILATOR_ROOT}/include/vltstd)
