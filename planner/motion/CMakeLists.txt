# vapr::planner_motion: the motion planner on planner/'s kernels (L-BFGS, IK, trajectory
# optimisation, seeding, attempts, the independent validator, the benchmark runner).
find_package(Eigen3 REQUIRED NO_MODULE)
add_library(vapr_planner_motion STATIC
  motion_backend.cpp
  lbfgs_solver.cpp
  motion_planner.cpp
  validator.cpp
  plan_bench.cpp
  tensor_dump.cpp
  cpu/motion_kernels_cpu.cpp
  cpu/cpu_motion_backend.cpp)
add_library(vapr::planner_motion ALIAS vapr_planner_motion)
target_link_libraries(vapr_planner_motion
  PUBLIC vapr::planner vapr::core Eigen3::Eigen ${VAPR_YAML_TARGET}
  PRIVATE nlohmann_json::nlohmann_json fmt::fmt)
vapr_warnings(vapr_planner_motion)
if(VAPR_CUDA)
  target_sources(vapr_planner_motion PRIVATE cuda/motion_kernels.cu cuda/cuda_motion_backend.cpp)
  target_compile_options(vapr_planner_motion PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr -lineinfo>)
else()
  target_sources(vapr_planner_motion PRIVATE cuda/no_cuda_motion.cpp)
endif()

# The tests mirror this folder in tests/planner/motion. tests/planner/CMakeLists.txt covers the
# kernels and tests/ is added after the source folders, so the motion tests are added from here
# (GTest is found by cmake/VaprOptions.cmake before any folder).
# Testing is enabled only later at the top level, so this folder's test file is included from
# the top level's explicitly.
if(VAPR_BUILD_TESTS)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tests/planner/motion ${PROJECT_BINARY_DIR}/tests/planner/motion)
  set_property(DIRECTORY ${PROJECT_SOURCE_DIR} APPEND PROPERTY TEST_INCLUDE_FILES
               ${PROJECT_BINARY_DIR}/tests/planner/motion/CTestTestfile.cmake)
endif()
