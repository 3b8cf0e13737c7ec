// Exhaustive element encode of the block quantiser at a fixed scale (block_exhaustive.h).
#include "vapr/rtl/block_exhaustive.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>

#include "vapr/core/block_convert.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/rtl/models.h"
#include "vapr/verify/chunk_pool.h"

namespace vapr::rtl {

uint32_t block_anchor(int unit, uint32_t scale) {
  if (unit < 0 || unit >= BlockModel::kUnits)
    throw ConfigError(fmt::format("block unit {}: expected 0..{}", unit, BlockModel::kUnits - 1));
  const core::FpFormat& element = BlockModel::units()[static_cast<size_t>(unit)].format.element;
  const uint32_t emax = static_cast<uint32_t>(core::largest_normal_exponent(element));
  // From FP32 input the scale code ranges over 0 .. 254 - emax (block_convert.h).
  if (scale > 254 - emax)
    throw ConfigError(fmt::format("scale {}: FP32 input gives {} scale codes 0..{}", scale,
                                  core::block_format_name(BlockModel::units()[static_cast<size_t>(unit)].format),
                                  254 - emax));
  const uint32_t field = scale == 0 ? emax : scale + emax;
  return (field << 23) | 0x7FFFFFu;
}

BlockEncodeCheck check_block_encode_exhaustive(int unit, uint32_t scale, int threads,
                                               const std::function<void(uint64_t, uint64_t)>& progress,
                                               uint32_t magnitude_limit) {
  const auto started = std::chrono::steady_clock::now();
  BlockEncodeCheck result;
  result.unit = unit;
  result.scale = scale;
  result.anchor = block_anchor(unit, scale);
  const core::FpFormat element = BlockModel::units()[static_cast<size_t>(unit)].format.element;
  const int scale_exp = core::e8m0_exponent(scale);
  const uint64_t magnitudes = static_cast<uint64_t>(std::min(result.anchor, magnitude_limit)) + 1;
  const uint64_t total = 2 * magnitudes;  // both signs
  constexpr int kTests = BlockModel::kBlockSize - 1;
  constexpr uint64_t kChunkBlocks = 8192;
  const uint64_t chunk_values = kChunkBlocks * kTests;
  const uint64_t chunks = (total + chunk_values - 1) / chunk_values;

  std::atomic<uint64_t> done{0}, mismatches{0};
  std::mutex mutex;
  std::vector<uint32_t> first;
  const auto make_worker = [&](int) {
    auto model = std::make_unique<BlockModel>();
    model->reset();
    return [&, model = std::move(model), values = std::vector<uint32_t>(kChunkBlocks * BlockModel::kBlockSize),
            codes = std::vector<uint32_t>(kChunkBlocks * BlockModel::kBlockSize),
            scales = std::vector<uint32_t>(kChunkBlocks)](uint64_t c) mutable {
      const uint64_t begin = c * chunk_values, end = std::min(total, begin + chunk_values);
      // Test value t: magnitude t / 2, sign t % 2.
      uint64_t t = begin;
      size_t blocks = 0;
      for (; t < end; ++blocks) {
        const int anchor_lane = static_cast<int>((c * kChunkBlocks + blocks) % BlockModel::kBlockSize);
        for (int i = 0; i < BlockModel::kBlockSize; ++i) {
          const size_t k = blocks * BlockModel::kBlockSize + static_cast<size_t>(i);
          if (i == anchor_lane) {  // checked like the others, not counted
            values[k] = result.anchor | (((c + blocks) & 1) ? 0x80000000u : 0u);
          } else if (t < end) {
            values[k] = static_cast<uint32_t>(t >> 1) | ((t & 1) ? 0x80000000u : 0u);
            ++t;
          } else {
            values[k] = 0;  // padding of the chunk's last block
          }
        }
      }
      model->quantize(unit, values.data(), blocks, codes.data(), scales.data());
      uint64_t bad = 0;
      for (size_t b = 0; b < blocks; ++b) {
        if (scales[b] != scale) ++bad;
        for (int i = 0; i < BlockModel::kBlockSize; ++i) {
          const size_t k = b * BlockModel::kBlockSize + static_cast<size_t>(i);
          if (codes[k] != core::mx_encode_element(values[k], scale_exp, element)) {
            ++bad;
            std::lock_guard lock(mutex);
            if (first.size() < 16) first.push_back(values[k]);
          }
        }
      }
      mismatches += bad;
      done += end - begin;
    };
  };
  verify::for_each_chunk(chunks, threads, make_worker, [&] {
    if (progress) progress(done.load(), total);
  });
  result.values = done.load();
  result.mismatches = mismatches.load();
  std::sort(first.begin(), first.end());
  result.first_mismatches = first;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace vapr::rtl
