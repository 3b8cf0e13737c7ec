// Host side of the five tensors' precision: from precision configurations (one per batch
// slice) to the PrecisionPlan the kernels read, with the byte layout of every tensor.
//
// StorageMode::kFakeQuant stores FP32 rounded through each tensor's format (any element format,
// and the OCP MX and NVFP4 block formats through a block pass after each producer: storage.h).
// StorageMode::kNative stores fp16 as packed half2, e4m3fn / e5m2 as packed FP8 and fp32 as
// FP32; any other format is an error (its bytes have no native type).
#pragma once

#include <cstdint>
#include <vector>

#include "vapr/planner/kernels/storage.h"
#include "vapr/core/precision_config.h"

namespace vapr::planner {

enum class StorageMode { kFakeQuant, kNative };

struct SliceConfig {
  core::PrecisionConfig config;
  StorageMode mode = StorageMode::kFakeQuant;
};

/// Plan for `batch` x `horizon` items of `spheres` spheres, the batch split into
/// slices.size() consecutive slices of ceil(batch / slices) indices. Throws ConfigError.
PrecisionPlan make_precision_plan(const std::vector<SliceConfig>& slices, int batch, int horizon, int spheres,
                                  uint64_t seed = 0);

/// One configuration for the whole batch.
PrecisionPlan make_precision_plan(const core::PrecisionConfig& config, StorageMode mode, int batch, int horizon,
                                  int spheres, uint64_t seed = 0);

/// Bytes to allocate per tensor so that any plan for this shape fits (FP32 plus alignment).
uint64_t tensor_capacity_bytes(int batch, int horizon, int spheres);

/// The codec a tensor gets under `mode` for `format`; throws ConfigError naming the tensor.
TensorCodec codec_for(const core::FpFormat& format, StorageMode mode, core::Tensor tensor);
/// The codec of tensor `tensor` of `config`, block formats included (OCP MX and NVFP4); native
/// block storage is an error naming the tensor.
TensorCodec codec_for(const core::PrecisionConfig& config, StorageMode mode, core::Tensor tensor);

}  // namespace vapr::planner
