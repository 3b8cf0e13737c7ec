# RTL checks: Verilator lint and Yosys readability of every unit (CTest commands), and the
# Verilated models against vapr::core (GoogleTest, only when Verilator is found).
set(_rtl_dir ${PROJECT_SOURCE_DIR}/rtl)

if(VAPR_HAVE_VERILATOR)
  find_program(VAPR_VERILATOR_BIN verilator HINTS $ENV{VERILATOR_ROOT}/bin)
  # Every module file as the top of a -Wall lint run with all units visible (the package is
  # linted in each of them).
  foreach(_file ${VAPR_RTL_UNIT_SOURCES} ${VAPR_RTL_VERIF_SOURCES})
    get_filename_component(_top ${_file} NAME_WE)
    if(_top STREQUAL "vapr_pkg")
      continue()
    endif()
    set(_lint_sources ${VAPR_RTL_UNIT_SOURCES})
    if(NOT _file IN_LIST VAPR_RTL_UNIT_SOURCES)
      list(APPEND _lint_sources ${_file})
    endif()
    add_test(NAME rtl_lint_${_top}
      COMMAND ${VAPR_VERILATOR_BIN} --lint-only -Wall ${_lint_sources} --top-module ${_top})
  endforeach()

  vapr_add_test(rtl_test rtl_equivalence_test.cc no_mantissa_rtl_test.cc cast_pipe_test.cc block_quant_test.cc
    nvfp4_rtl_test.cc)
  target_link_libraries(rtl_test PRIVATE vapr::rtl_model vapr::verify)

  vapr_add_test(rtl_verify_command_test rtl_verify_command_test.cc)
  target_link_libraries(rtl_verify_command_test PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(rtl_verify_command_test PRIVATE VAPR_CLI_PATH="$<TARGET_FILE:vapr>")
  add_dependencies(rtl_verify_command_test vapr)
  # rtl-verify-blocks: a quick run through the CLI, and its bad calls named.
  add_test(NAME rtl_verify_blocks_quick
    COMMAND vapr rtl-verify-blocks --format mxfp4 --scales 127,0 --limit 65535 --threads 2)
  set_tests_properties(rtl_verify_blocks_quick PROPERTIES
    PASS_REGULAR_EXPRESSION "mxfp4 +scale 127 \\(anchor 0x40ffffff\\): +131072 values, 0 mismatches.*mxfp4 +scale +0 .*131072 values, 0 mismatches")
  add_test(NAME rtl_verify_blocks_nvfp4_quick COMMAND vapr rtl-verify-blocks --format nvfp4 --random-blocks 4000 --threads 2)
  set_tests_properties(rtl_verify_blocks_nvfp4_quick PROPERTIES
    PASS_REGULAR_EXPRESSION "nvfp4 +random blocks \\(seed 1\\): 4000 blocks, 0 mismatches")
  add_test(NAME rtl_verify_blocks_bad_format COMMAND vapr rtl-verify-blocks --format mxfp4 --format nvfp4)
  set_tests_properties(rtl_verify_blocks_bad_format PROPERTIES
    PASS_REGULAR_EXPRESSION "--format nvfp4: runs alone")
  add_test(NAME rtl_verify_blocks_nvfp4_scales COMMAND vapr rtl-verify-blocks --format nvfp4 --scales 127)
  set_tests_properties(rtl_verify_blocks_nvfp4_scales PROPERTIES
    PASS_REGULAR_EXPRESSION "--scales: NVFP4's block scale follows the tensor scale")
  add_test(NAME rtl_verify_blocks_bad_scale COMMAND vapr rtl-verify-blocks --format mxfp4 --scales 253 --limit 1)
  set_tests_properties(rtl_verify_blocks_bad_scale PROPERTIES
    PASS_REGULAR_EXPRESSION "scale 253: FP32 input gives mxfp4 scale codes 0..252")
  vapr_add_test(rtl_replay_command_test rtl_replay_command_test.cc)
  target_link_libraries(rtl_replay_command_test PRIVATE vapr::core nlohmann_json::nlohmann_json)
  target_compile_definitions(rtl_replay_command_test PRIVATE VAPR_CLI_PATH="$<TARGET_FILE:vapr>")
  add_dependencies(rtl_replay_command_test vapr)
endif()

if(VAPR_HAVE_YOSYS)
  string(REPLACE ";" " " _srcs "${VAPR_RTL_UNIT_SOURCES}")
  # name | top | chparam arguments (several parameterisations per unit).
  set(_configs
    "encode_e4m3fn|vapr_encode|-set ExpBits 4 -set ManBits 3 -set Specials 1"
    "encode_fp16_nosat|vapr_encode|-set ExpBits 5 -set ManBits 10 -set Specials 0 -set Saturate 0"
    "encode_e2m1fn_sr_ftz|vapr_encode|-set ExpBits 2 -set ManBits 1 -set Specials 2 -set Rounding 2 -set FlushSubnormals 1"
    "encode_bf16_rtz|vapr_encode|-set ExpBits 8 -set ManBits 7 -set Specials 0 -set Saturate 0 -set Rounding 1"
    "encode_fp32|vapr_encode|-set ExpBits 8 -set ManBits 23 -set Specials 0 -set Saturate 0"
    "decode_e4m3fn|vapr_decode|-set ExpBits 4 -set ManBits 3 -set Specials 1"
    "decode_fp16|vapr_decode|-set ExpBits 5 -set ManBits 10 -set Specials 0"
    "decode_e3m2fn|vapr_decode|-set ExpBits 3 -set ManBits 2 -set Specials 2"
    "decode_bf16|vapr_decode|-set ExpBits 8 -set ManBits 7 -set Specials 0"
    "encode_e3m0|vapr_encode_m0|-set ExpBits 3"
    "encode_e5m0_nanonly_nosat_sr|vapr_encode_m0|-set ExpBits 5 -set Specials 1 -set Saturate 0 -set Rounding 2"
    "decode_e4m0_nanonly|vapr_decode_m0|-set ExpBits 4 -set Specials 1"
    "pack_e2m1fn|vapr_pack|-set ExpBits 2 -set ManBits 1 -set Specials 2"
    "pack_e5m2|vapr_pack|-set ExpBits 5 -set ManBits 2 -set Specials 0"
    "unpack_e3m2fn|vapr_unpack|-set ExpBits 3 -set ManBits 2 -set Specials 2"
    "unpack_fp16|vapr_unpack|-set ExpBits 5 -set ManBits 10 -set Specials 0"
    "pipe_stage|vapr_pipe_stage|-set Width 40"
    "cast_pipe_0|vapr_cast_pipe|-set NumPipeRegs 0"
    "cast_pipe_3_distributed_decode|vapr_cast_pipe|-set NumPipeRegs 3 -set PipeConfig 2 -set Direction 1"
    "cast_pipe_2_after_sr|vapr_cast_pipe|-set NumPipeRegs 2 -set PipeConfig 1 -set Rounding 2"
    "cast_pipe_3_retimed|vapr_cast_pipe|-set NumPipeRegs 3 -set PipeConfig 3"
    "cast_multi|vapr_cast_multi|"
    "block_quant_mxfp8e4m3|vapr_block_quant|-set ExpBits 4 -set ManBits 3 -set Specials 1"
    "block_dequant_mxfp6e3m2|vapr_block_dequant|-set ExpBits 3 -set ManBits 2 -set Specials 2"
    "fp32_div|vapr_fp32_div|"
    "fp32_mul|vapr_fp32_mul|"
    "nvfp4_quant_2|vapr_nvfp4_quant|-set BlockSize 2"
    "nvfp4_dequant_2|vapr_nvfp4_dequant|-set BlockSize 2 -set NumPipeRegs 0")
  foreach(_config ${_configs})
    string(REPLACE "|" ";" _fields "${_config}")
    list(GET _fields 0 _name)
    list(GET _fields 1 _top)
    list(GET _fields 2 _params)
    if(_params STREQUAL "")
      set(_chparam "")
    else()
      set(_chparam "chparam ${_params} ${_top}; ")
    endif()
    add_test(NAME rtl_yosys_${_name}
      COMMAND ${VAPR_YOSYS} -q -p "read_verilog -sv ${_srcs}; ${_chparam}synth -top ${_top}")
    set_tests_properties(rtl_yosys_${_name} PROPERTIES FAIL_REGULAR_EXPRESSION "ERROR")
  endforeach()
endif()
