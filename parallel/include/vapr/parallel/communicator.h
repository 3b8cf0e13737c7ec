// The processes of one run: a single process, or the ranks of an MPI job (mpirun, srun). The
// commands that spread their work (plan-bench's problems, the search's evaluations) talk to
// the other ranks only through this interface, so no header outside parallel/ includes MPI,
// a build without MPI still has every command (one process), and the tests can put an
// in-process stand-in in its place.
//
// Messages are byte strings (the callers send JSON) between rank pairs, tagged; MPI keeps
// the order of the messages from one rank to another, which the callers rely on.
#pragma once

#include <string>
#include <vector>

namespace vapr::parallel {

class Communicator {
 public:
  static constexpr int kAny = -1;  ///< receive: any source, any tag
  struct Message {
    int source = 0;
    int tag = 0;
    std::string data;
  };

  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  /// Rank among the ranks on this host (MPI_COMM_TYPE_SHARED); 0 for one process. Picks the
  /// GPU of a rank (motion_backend.h make_motion_backend).
  virtual int host_rank() const = 0;
  bool distributed() const { return size() > 1; }

  /// Blocking send of `data` to rank `to` with `tag` (>= 0).
  virtual void send(int to, int tag, const std::string& data) = 0;
  /// Blocks until a message from `from` with `tag` (kAny: any) arrives.
  virtual Message receive(int from = kAny, int tag = kAny) = 0;
  /// Collective: every rank's `data`, in rank order, on every rank.
  virtual std::vector<std::string> all_gather(const std::string& data) = 0;
};

/// This process's communicator: MPI_COMM_WORLD when vapr was built with MPI and the process was
/// started by an MPI launcher (its environment says so), else one process. MPI is initialised
/// on the first call (threads: only the calling thread talks to MPI) and finalised at exit.
Communicator& world();

/// Whether this vapr was built with MPI.
bool built_with_mpi();

}  // namespace vapr::parallel
