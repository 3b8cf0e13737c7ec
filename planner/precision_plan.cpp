// Building PrecisionPlans (precision_plan.h).
#include "vapr/planner/precision_plan.h"

#include <fmt/format.h>

#include "vapr/core/error.h"
#include "vapr/core/format_name.h"

namespace vapr::planner {

namespace {
constexpr uint64_t kAlign = 256;
uint64_t align_up(uint64_t v) { return (v + kAlign - 1) / kAlign * kAlign; }
}  // namespace

TensorCodec codec_for(const core::FpFormat& format, StorageMode mode, core::Tensor tensor) {
  if (const char* why = format.invalid_reason())
    throw ConfigError(fmt::format("tensor {}: invalid format: {}", core::tensor_name(tensor), why));
  if (mode == StorageMode::kFakeQuant) return {Storage::kFp32, format};
  for (Storage s : {Storage::kFp32, Storage::kFp16, Storage::kFp8E4M3, Storage::kFp8E5M2})
    if (native_format(s) == format) return {s, format};
  throw ConfigError(
      fmt::format("tensor {}: native storage supports fp32, fp16, e4m3fn and e5m2 "
                  "(round to nearest-even, their standard overflow), not {}",
                  core::tensor_name(tensor), core::format_name(format)));
}

TensorCodec codec_for(const core::PrecisionConfig& config, StorageMode mode, core::Tensor tensor) {
  const std::optional<core::BlockFormat>& block = config.block(tensor);
  if (!block) return codec_for(config.format(tensor), mode, tensor);
  const std::string name = core::block_format_name(*block);
  if (mode == StorageMode::kNative)
    throw ConfigError(
        fmt::format("tensor {}: {} is a block-scaled format; the planner stores it by fake "
                    "quantisation only (no native block storage)",
                    core::tensor_name(tensor), name));
  TensorCodec codec = codec_for(block->element, mode, tensor);
  codec.block_size = static_cast<uint8_t>(block->block_size);
  codec.tensor_scale = block->has_tensor_scale();
  return codec;
}

uint64_t tensor_capacity_bytes(int batch, int horizon, int spheres) {
  return static_cast<uint64_t>(batch) * horizon * spheres * 16 + kAlign * kMaxSlices;
}

PrecisionPlan make_precision_plan(const std::vector<SliceConfig>& slices, int batch, int horizon, int spheres,
                                  uint64_t seed) {
  if (slices.empty()) throw ConfigError("precision plan: no configuration given");
  if (slices.size() > static_cast<size_t>(kMaxSlices))
    throw ConfigError(
        fmt::format("precision plan: {} configurations, at most {} per launch", slices.size(), kMaxSlices));
  if (batch < static_cast<int>(slices.size()))
    throw ConfigError(
        fmt::format("precision plan: batch {} is smaller than the {} configurations", batch, slices.size()));
  if (horizon < 1 || spheres < 1) throw ConfigError("precision plan: horizon and spheres must be >= 1");
  PrecisionPlan plan;
  plan.seed = seed;
  plan.slice_count = static_cast<int>(slices.size());
  plan.batch_per_slice = (batch + plan.slice_count - 1) / plan.slice_count;
  // The last slices may be empty when batch is not a multiple; fold them away.
  while (plan.slice_count > 1 && (plan.slice_count - 1) * plan.batch_per_slice >= batch) --plan.slice_count;
  for (int t = 0; t < kTensors; ++t) {
    plan.rows_per_batch[t] = horizon * spheres;
    uint64_t offset = 0;
    for (int k = 0; k < plan.slice_count; ++k) {
      const core::Tensor tensor = static_cast<core::Tensor>(t);
      plan.codec[k][t] = codec_for(slices[k].config, slices[k].mode, tensor);
      plan.offset[k][t] = offset;
      const int first = k * plan.batch_per_slice;
      const int count = std::min(batch, first + plan.batch_per_slice) - first;
      offset = align_up(offset +
                        static_cast<uint64_t>(count) * plan.rows_per_batch[t] * row_bytes(plan.codec[k][t].storage));
    }
    plan.bytes[t] = offset;
  }
  return plan;
}

PrecisionPlan make_precision_plan(const core::PrecisionConfig& config, StorageMode mode, int batch, int horizon,
                                  int spheres, uint64_t seed) {
  return make_precision_plan({SliceConfig{config, mode}}, batch, horizon, spheres, seed);
}

}  // namespace vapr::planner
