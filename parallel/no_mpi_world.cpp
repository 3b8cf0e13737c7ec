// world() of a build without MPI: always one process (communicator.h).
#include "vapr/parallel/communicator.h"
#include "vapr/parallel/single_world.h"

namespace vapr::parallel {

Communicator& world() {
  static SingleProcess single;
  return single;
}

bool built_with_mpi() { return false; }

}  // namespace vapr::parallel
