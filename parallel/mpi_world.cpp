// world() of a build with MPI (communicator.h): MPI_COMM_WORLD when an MPI launcher started
// this process, else one process. A plain `vapr ...` therefore never initialises MPI and
// behaves exactly as a build without it.
#include <mpi.h>

#include <climits>
#include <cstdlib>
#include <memory>

#include "vapr/parallel/communicator.h"
#include "vapr/parallel/single_world.h"
#include "vapr/core/error.h"

namespace vapr::parallel {
namespace {

// The variables the common launchers set in every rank's environment: Open MPI's mpirun,
// MPICH's Hydra and Slurm's PMI-2, and PMIx (srun --mpi=pmix, Open MPI 5).
bool started_by_mpi_launcher() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(name) != nullptr) return true;
  return false;
}

int checked_length(size_t bytes) {
  if (bytes > static_cast<size_t>(INT_MAX))
    throw vapr::Error("internal: an MPI message of " + std::to_string(bytes) + " bytes is too long");
  return static_cast<int>(bytes);
}

class MpiWorld final : public Communicator {
 public:
  MpiWorld() {
    // FUNNELED: rank 0 plans on helper threads while its main thread alone calls MPI.
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    if (provided < MPI_THREAD_FUNNELED) {
      MPI_Finalize();
      throw vapr::Error("MPI provides no MPI_THREAD_FUNNELED support, which vapr's ranks need");
    }
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    MPI_Comm host;
    MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &host);
    MPI_Comm_rank(host, &host_rank_);
    MPI_Comm_free(&host);
  }
  ~MpiWorld() override {
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized) MPI_Finalize();
  }

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  int host_rank() const override { return host_rank_; }

  void send(int to, int tag, const std::string& data) override {
    MPI_Send(data.data(), checked_length(data.size()), MPI_BYTE, to, tag, MPI_COMM_WORLD);
  }

  Message receive(int from, int tag) override {
    MPI_Status status;
    MPI_Probe(from == kAny ? MPI_ANY_SOURCE : from, tag == kAny ? MPI_ANY_TAG : tag, MPI_COMM_WORLD, &status);
    int bytes = 0;
    MPI_Get_count(&status, MPI_BYTE, &bytes);
    Message m;
    m.source = status.MPI_SOURCE;
    m.tag = status.MPI_TAG;
    m.data.resize(static_cast<size_t>(bytes));
    // The probed message itself (its source and tag), so another one cannot slip in between.
    MPI_Recv(m.data.data(), bytes, MPI_BYTE, m.source, m.tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    return m;
  }

  std::vector<std::string> all_gather(const std::string& data) override {
    int mine = checked_length(data.size());
    std::vector<int> lengths(static_cast<size_t>(size_)), offsets(static_cast<size_t>(size_));
    MPI_Allgather(&mine, 1, MPI_INT, lengths.data(), 1, MPI_INT, MPI_COMM_WORLD);
    size_t total = 0;
    for (int r = 0; r < size_; ++r) {
      offsets[static_cast<size_t>(r)] = checked_length(total);
      total += static_cast<size_t>(lengths[static_cast<size_t>(r)]);
    }
    std::string all(total, '\0');
    MPI_Allgatherv(data.data(), mine, MPI_BYTE, all.data(), lengths.data(), offsets.data(), MPI_BYTE, MPI_COMM_WORLD);
    std::vector<std::string> out;
    for (int r = 0; r < size_; ++r)
      out.push_back(all.substr(static_cast<size_t>(offsets[static_cast<size_t>(r)]),
                               static_cast<size_t>(lengths[static_cast<size_t>(r)])));
    return out;
  }

 private:
  int rank_ = 0, size_ = 1, host_rank_ = 0;
};

}  // namespace

Communicator& world() {
  // Function-local statics: MPI is initialised once, on first use, and finalised at exit.
  if (!started_by_mpi_launcher()) {
    static SingleProcess single;
    return single;
  }
  static MpiWorld mpi;
  return mpi;
}

bool built_with_mpi() { return true; }

}  // namespace vapr::parallel
