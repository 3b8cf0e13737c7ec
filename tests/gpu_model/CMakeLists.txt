vapr_add_test(gpu_model_test device_profile_test.cc traffic_model_test.cc)
target_link_libraries(gpu_model_test PRIVATE vapr::gpu_model)
