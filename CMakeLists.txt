# vapr: narrow-float converter units, a GPU motion planner, and the model that joins them.
cmake_minimum_required(VERSION 3.25)
project(vapr VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(cmake/VaprOptions.cmake)
include(cmake/SourceHash.cmake)

# Folders in dependency order (a folder may use only those before it).
add_subdirectory(core)
add_subdirectory(parallel)  # one process or MPI ranks; used by plan-bench and the search
add_subdirectory(verify)
foreach(part rtl synth gpu_model sim planner traces)  # each after what it links
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
add_subdirectory(python)  # core and verify in Python
add_subdirectory(cli)

if(VAPR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VAPR_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(VAPR_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

# find_package(vapr) and pkg-config for the installed format library (core/), and the vapr command.
include(CMakePackageConfigHelpers)
install(EXPORT vaprTargets NAMESPACE vapr:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vapr)
configure_package_config_file(cmake/vaprConfig.cmake.in ${PROJECT_BINARY_DIR}/vaprConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vapr)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/vaprConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/vaprConfig.cmake ${PROJECT_BINARY_DIR}/vaprConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vapr)
configure_file(cmake/vapr.pc.in ${PROJECT_BINARY_DIR}/vapr.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/vapr.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

message(STATUS "vapr: CUDA=${VAPR_CUDA} hardware tools=${VAPR_HW} "
               "(verilator=${VAPR_HAVE_VERILATOR} systemc=${VAPR_HAVE_SYSTEMC} yosys=${VAPR_HAVE_YOSYS}) "
               "CUDA host references=${VAPR_HAVE_CUDA_HEADERS} MPI=${VAPR_MPI} fuzzers=${VAPR_BUILD_FUZZERS}")
