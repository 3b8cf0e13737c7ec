find_package(Eigen3 REQUIRED NO_MODULE)
vapr_add_test(planner_test
  robot_test.cc
  world_test.cc
  kernels_test.cc
  precision_test.cc)
target_link_libraries(planner_test PRIVATE vapr::planner_motion Eigen3::Eigen ${VAPR_YAML_TARGET})

# The motion backend on the GPU against it on the CPU and the format library; skips without a GPU, and
# scripts/gpu/run_planner_checks.sh runs it on the GPU machine.
vapr_add_test(planner_cuda_test cuda_backend_test.cc)
target_link_libraries(planner_cuda_test PRIVATE vapr::planner_motion Eigen3::Eigen ${VAPR_YAML_TARGET} Threads::Threads)
