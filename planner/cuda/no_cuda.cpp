// Built instead of the CUDA backend when vapr is configured without CUDA
// (-DVAPR_ENABLE_CUDA=OFF or no nvcc): reports that no GPU backend exists.
#include "planner/backend.h"
#include "vapr/core/error.h"

namespace vapr::planner {

int cuda_device_count() { return 0; }

std::unique_ptr<KernelBackend> make_cuda_backend(int) {
  throw vapr::Error("the CUDA backend is not built: configure with CUDA (nvcc) to use the GPU");
}

}  // namespace vapr::planner
