// VAPR_CUDA_CHECK: turns a failed CUDA runtime call into a vapr::Error naming the kernel or
// operation, the CUDA error and where it happened.
#pragma once

#include <cuda_runtime_api.h>

#include <string>

#include "vapr/core/error.h"

#define VAPR_CUDA_CHECK(call, what)                                                                                   \
  do {                                                                                                                \
    const cudaError_t vapr_cuda_err_ = (call);                                                                        \
    if (vapr_cuda_err_ != cudaSuccess)                                                                                \
      throw ::vapr::Error(std::string("CUDA error in ") + (what) + ": " + cudaGetErrorString(vapr_cuda_err_) + " (" + \
                          __FILE__ + ":" + std::to_string(__LINE__) + ")");                                           \
  } while (0)
