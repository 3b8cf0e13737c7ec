# The commands over MPI ranks (parallel/, plan-bench, the search), driven through mpirun on the
# CPU backend; registered only in builds with MPI (the ASan preset has none: see
# CMakePresets.json).
if(VAPR_MPI AND TARGET vapr::planner_motion)
  vapr_add_test(mpi_runs_test mpi_runs_test.cc)
  # The same VAPR_WITH_* as the binary, so the search's tests exist exactly where it does.
  target_compile_definitions(mpi_runs_test PRIVATE VAPR_BINARY="$<TARGET_FILE:vapr>"
    VAPR_SOURCE_DIR="${PROJECT_SOURCE_DIR}" VAPR_MPIEXEC="${VAPR_MPIEXEC}" $<TARGET_PROPERTY:vapr,COMPILE_DEFINITIONS>)
  add_dependencies(mpi_runs_test vapr)
  target_link_libraries(mpi_runs_test PRIVATE nlohmann_json::nlohmann_json)
endif()
