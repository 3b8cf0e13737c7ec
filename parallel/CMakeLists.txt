# vapr::parallel: one process or the ranks of an MPI job (communicator.h), and the ranks' check
# that they agree on their inputs (same_inputs.h). Only mpi_world.cpp includes MPI, so a build
# without MPI has the same interface with one process behind it.
add_library(vapr_parallel STATIC same_inputs.cpp single_world.cpp)
add_library(vapr::parallel ALIAS vapr_parallel)
target_include_directories(vapr_parallel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vapr_parallel PUBLIC vapr::core PRIVATE fmt::fmt nlohmann_json::nlohmann_json)
vapr_warnings(vapr_parallel)
if(VAPR_MPI)
  target_sources(vapr_parallel PRIVATE mpi_world.cpp)
  target_link_libraries(vapr_parallel PRIVATE MPI::MPI_CXX)
else()
  target_sources(vapr_parallel PRIVATE no_mpi_world.cpp)
endif()
