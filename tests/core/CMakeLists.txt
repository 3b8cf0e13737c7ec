vapr_add_test(core_test
  fp_format_test.cc
  convert_test.cc
  format_name_test.cc
  pack_test.cc
  e8m0_test.cc
  block_format_test.cc
  block_convert_test.cc
  precision_config_test.cc
  atomic_file_test.cc
  number_test.cc
  document_test.cc
  trace_test.cc
  kernels_test.cc)
target_link_libraries(core_test PRIVATE vapr::core ZLIB::ZLIB)  # zlib: the test writes .gz files
# The block-format tests read their committed reference vectors (tests/core/data/).
target_compile_definitions(core_test PRIVATE VAPR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
