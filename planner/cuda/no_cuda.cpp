// Built instead of planner/cuda's host code when vapr is configured without CUDA
// (-DVAPR_ENABLE_CUDA=OFF or no nvcc): no GPU is ever seen.
#include "vapr/planner/backend.h"

namespace vapr::planner {

int cuda_device_count() { return 0; }

}  // namespace vapr::planner
