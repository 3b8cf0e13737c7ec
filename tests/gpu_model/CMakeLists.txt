vapr_add_test(gpu_model_test device_profile_test.cc traffic_model_test.cc launch_fit_test.cc converter_timing_test.cc simulation_test.cc
  validation_test.cc emulated_run_test.cc sm_scaling_test.cc)
target_link_libraries(gpu_model_test PRIVATE vapr::gpu_model nlohmann_json::nlohmann_json fmt::fmt)
# The committed converter timing table (reports/sim/) is read by converter_timing_test.
target_compile_definitions(gpu_model_test PRIVATE VAPR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
