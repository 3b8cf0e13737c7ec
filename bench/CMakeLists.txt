# Google Benchmark programs. Figures are stored with the machine they ran on (see README).
add_executable(format_bench format_bench.cc)
target_link_libraries(format_bench PRIVATE vapr::core benchmark::benchmark)
vapr_warnings(format_bench)

if(TARGET vapr::planner)
  add_executable(planner_kernels_bench planner_kernels_bench.cc)
  target_link_libraries(planner_kernels_bench PRIVATE vapr::planner_motion benchmark::benchmark)
  vapr_warnings(planner_kernels_bench)
endif()

# The model's validation proxy: kernels that move only a narrow format's bytes.
if(VAPR_CUDA)
  find_package(CUDAToolkit REQUIRED)
  add_executable(traffic_proxy traffic_proxy.cu)
  target_link_libraries(traffic_proxy PRIVATE vapr::core nlohmann_json::nlohmann_json CUDA::cudart)
  target_compile_options(traffic_proxy PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr>)
endif()
