# vapr::core_headers: the header-only format library (host and CUDA device code).
# vapr::core: plus name parsing and precision configurations (host only).
add_library(vapr_core_headers INTERFACE)
add_library(vapr::core_headers ALIAS vapr_core_headers)
target_include_directories(vapr_core_headers INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                     $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(vapr_core_headers PROPERTIES EXPORT_NAME core_headers)
target_compile_features(vapr_core_headers INTERFACE cxx_std_20)

add_library(vapr_core STATIC
  src/format_name.cpp
  src/precision_config.cpp
  src/atomic_file.cpp
  src/data_dir.cpp
  src/document.cpp
  src/json_fields.cpp
  src/number.cpp
  src/plot.cpp
  src/provenance.cpp
  src/trace.cpp)
add_library(vapr::core ALIAS vapr_core)
set_target_properties(vapr_core PROPERTIES EXPORT_NAME core)
target_link_libraries(vapr_core PUBLIC vapr_core_headers fmt::fmt nlohmann_json::nlohmann_json ${VAPR_YAML_TARGET}
                      PRIVATE ZLIB::ZLIB)  # read_text_file reads .gz (compressed traces)
vapr_warnings(vapr_core)
# The repository's data/ is the default; $VAPR_DATA_DIR overrides it (core/data_dir.h).
set_source_files_properties(src/data_dir.cpp PROPERTIES
  COMPILE_DEFINITIONS VAPR_DEFAULT_DATA_DIR="${PROJECT_SOURCE_DIR}/data")

# Coverage feedback for the libFuzzer targets in tests/fuzz (clang builds only).
if(VAPR_BUILD_FUZZERS)
  target_compile_options(vapr_core PRIVATE -fsanitize=fuzzer-no-link)
endif()

# Installed as vapr::core_headers and vapr::core (find_package(vapr), cmake/vaprConfig.cmake.in).
install(TARGETS vapr_core_headers vapr_core EXPORT vaprTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/vapr DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
