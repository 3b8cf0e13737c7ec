# gpu_model/: the GPU memory-traffic model: device profiles (devices/*.yaml, schema
# vapr.device/1) and their loader, shared with sim/; the traffic model; and `vapr simulate`'s
# engine (converter timing from sim/, traces x configurations x devices, its report files).
add_library(vapr_gpu_model STATIC
  src/device_profile.cpp
  src/traffic_model.cpp
  src/converter_timing.cpp
  src/simulation.cpp
  src/emulated_run.cpp
  src/sm_scaling.cpp
  src/launch_fit.cpp
  src/simulation_report.cpp
  src/validation.cpp
  src/validation_report.cpp)
add_library(vapr::gpu_model ALIAS vapr_gpu_model)
target_include_directories(vapr_gpu_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vapr_gpu_model PUBLIC vapr::core PRIVATE fmt::fmt nlohmann_json::nlohmann_json ${VAPR_YAML_TARGET})
target_compile_definitions(vapr_gpu_model PRIVATE
  VAPR_DEVICES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/devices")
vapr_warnings(vapr_gpu_model)
