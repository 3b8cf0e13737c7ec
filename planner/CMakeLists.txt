# vapr::planner_kernels: the __host__ __device__ kernel bodies (header-only).
# vapr::planner: robot, world, precision plans, the CPU launchers and, with CUDA, the CUDA launchers
# (the backend that runs them is planner/motion's).
add_library(vapr_planner_kernels INTERFACE)
add_library(vapr::planner_kernels ALIAS vapr_planner_kernels)
target_include_directories(vapr_planner_kernels INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vapr_planner_kernels INTERFACE vapr::core_headers)

add_library(vapr_planner STATIC
  xml_reader.cpp
  robot.cpp
  world.cpp
  precision_plan.cpp
  workspace.cpp
  cpu/cpu_kernels.cpp)
add_library(vapr::planner ALIAS vapr_planner)
target_link_libraries(vapr_planner
  PUBLIC vapr::planner_kernels vapr::core
  PRIVATE ${VAPR_YAML_TARGET} nlohmann_json::nlohmann_json fmt::fmt)
vapr_warnings(vapr_planner)

if(VAPR_CUDA)
  # CMake < 3.26 knows no C++20 flag for nvcc (which has it since CUDA 12); tell it, for the
  # planner's folders only. CMake 4.x on the GPU machine knows it already.
  if(NOT DEFINED CMAKE_CUDA20_STANDARD_COMPILE_OPTION)
    set(CMAKE_CUDA20_STANDARD_COMPILE_OPTION "-std=c++20" PARENT_SCOPE)
    set(CMAKE_CUDA20_EXTENSION_COMPILE_OPTION "-std=c++20" PARENT_SCOPE)
    set(CMAKE_CUDA20_STANDARD_COMPILE_OPTION "-std=c++20")
    set(CMAKE_CUDA20_EXTENSION_COMPILE_OPTION "-std=c++20")
  endif()
  find_package(CUDAToolkit REQUIRED)
  target_sources(vapr_planner PRIVATE cuda/cuda_kernels.cu cuda/device_count.cpp)
  target_link_libraries(vapr_planner PUBLIC CUDA::cudart)
  target_compile_options(vapr_planner PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr -lineinfo>)
  target_compile_definitions(vapr_planner PUBLIC VAPR_PLANNER_HAS_CUDA=1)
else()
  target_sources(vapr_planner PRIVATE cuda/no_cuda.cpp)
endif()
add_subdirectory(motion)
add_subdirectory(search)
