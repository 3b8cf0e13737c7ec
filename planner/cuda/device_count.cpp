// How many GPUs the CUDA runtime sees (vapr/planner/backend.h); the backend that runs on them is
// planner/motion's.
#include <cuda_runtime_api.h>

#include "vapr/planner/backend.h"

namespace vapr::planner {

int cuda_device_count() {
  int count = 0;
  if (cudaGetDeviceCount(&count) != cudaSuccess) {
    cudaGetLastError();  // clear the sticky "no device" error
    return 0;
  }
  return count;
}

}  // namespace vapr::planner
