// Without MPI (or outside an MPI launcher): the world is this process alone (communicator.h).
#include "vapr/parallel/single_world.h"

#include "vapr/core/error.h"

namespace vapr::parallel {

void SingleProcess::send(int to, int, const std::string&) {
  throw vapr::Error("internal: a single process has no rank " + std::to_string(to) + " to send to");
}

Communicator::Message SingleProcess::receive(int, int) {
  throw vapr::Error("internal: a single process has no other rank to receive from");
}

std::vector<std::string> SingleProcess::all_gather(const std::string& data) { return {data}; }

}  // namespace vapr::parallel
