// The NVFP4 quantiser on random blocks against vapr::core (nvfp4_check.h).
#include "vapr/rtl/nvfp4_check.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <memory>

#include "vapr/core/block_convert.h"
#include "vapr/core/convert.h"
#include "vapr/core/error.h"
#include "vapr/rtl/models.h"
#include "vapr/verify/chunk_pool.h"

namespace vapr::rtl {
namespace {

constexpr int kB = Nvfp4Model::kBlockSize;

float float_of(uint32_t b) { return std::bit_cast<float>(b); }
uint32_t bits_of(float f) { return std::bit_cast<uint32_t>(f); }

std::vector<float> floats_of(const uint32_t* bits, int n) {
  std::vector<float> out(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) out[static_cast<size_t>(i)] = float_of(bits[i]);
  return out;
}

// Elements at (or one ulp beside) D times E2M1 values and decision points; element 0 keeps
// the block's largest magnitude, so the block scale is that of the random block it starts from.
Nvfp4TestBlock tie_block(std::mt19937_64& rng, float tensor_scale) {
  Nvfp4TestBlock t = nvfp4_test_block(rng, 0, tensor_scale);
  uint32_t codes[kB];
  const std::vector<float> v = floats_of(t.values.data(), kB);
  const uint32_t scale = core::nvfp4_encode_block(v.data(), kB, t.tensor_scale, codes);
  const float d = core::decode(scale, core::kE4M3Fn) * t.tensor_scale;
  static constexpr float kPoints[] = {0.25f, 0.5f, 0.75f, 1.0f, 1.25f, 1.5f, 1.75f,  2.0f,
                                      2.5f,  3.0f, 3.5f,  4.0f, 5.0f,  6.0f, 0.0625f};
  uint32_t largest = 0;
  for (uint32_t x : t.values) largest = std::max(largest, x & 0x7FFFFFFFu);
  for (int i = 1; i < kB; ++i) {
    uint32_t x = bits_of(kPoints[rng() % std::size(kPoints)] * d);
    x = static_cast<uint32_t>(static_cast<int64_t>(x) + static_cast<int64_t>(rng() % 3) - 1);
    if (rng() % 2) x ^= 0x80000000u;
    t.values[static_cast<size_t>(i)] = std::min(x & 0x7FFFFFFFu, largest) | (x & 0x80000000u);
  }
  t.values[0] = largest;
  return t;
}

uint64_t batch_seed(uint64_t seed, uint64_t batch) {  // splitmix64 of the pair
  uint64_t z = seed + 0x9E3779B97F4A7C15ull * (batch + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

Nvfp4TestBlock nvfp4_test_block(std::mt19937_64& rng, int family, float tensor_scale) {
  if (family == 4) return tie_block(rng, tensor_scale);
  Nvfp4TestBlock t;
  t.values.resize(kB);
  const int binade = static_cast<int>(rng() % 254) + 1;
  for (uint32_t& v : t.values) {
    v = static_cast<uint32_t>(rng());
    if (family <= 1) {
      const int e = std::clamp(binade + static_cast<int>(rng() % 13) - 6, 0, 254);
      v = (v & 0x807FFFFFu) | (static_cast<uint32_t>(e) << 23);
    }
    if (family == 3 && rng() % 3 == 0) v &= 0x807FFFFFu;
    if (family == 3 && rng() % 40 == 0) v = (rng() % 2) ? 0x7F800000u : 0xFFC00001u;
  }
  if (tensor_scale != 0) {
    t.tensor_scale = tensor_scale;
    return t;
  }
  const std::vector<float> v = floats_of(t.values.data(), kB);
  const float derived = core::nvfp4_tensor_scale(v.data(), v.size());
  switch (family) {
    case 1: t.tensor_scale = derived * float_of(static_cast<uint32_t>((rng() % 41) + 107) << 23); break;
    case 2: {
      uint32_t s = static_cast<uint32_t>(rng()) & 0x7FFFFFFFu;
      if (rng() % 6 == 0) s &= 0x007FFFFFu;
      if (rng() % 20 == 0) s = static_cast<uint32_t>(rng());  // negative, Inf, NaN
      if (rng() % 40 == 0) s = 0;
      t.tensor_scale = float_of(s);
      break;
    }
    default: t.tensor_scale = derived; break;
  }
  return t;
}

uint32_t nvfp4_single_rounding_code(uint32_t value_bits, float decode_scale) {
  const double q = static_cast<double>(float_of(value_bits)) / static_cast<double>(decode_scale);
  static constexpr double kValues[] = {0, 0.5, 1, 1.5, 2, 3, 4, 6};
  const double m = std::fabs(q);
  uint32_t best = 0;
  for (uint32_t c = 1; c < 8; ++c) {
    const double here = std::fabs(m - kValues[c]), there = std::fabs(m - kValues[best]);
    if (here < there || (here == there && c % 2 == 0)) best = c;
  }
  return (std::signbit(q) ? 8u : 0u) | best;
}

Nvfp4RandomCheck check_nvfp4_random(uint64_t blocks, int threads, uint64_t seed,
                                    const std::function<void(uint64_t, uint64_t)>& progress) {
  if (threads < 1) throw ConfigError(fmt::format("check_nvfp4_random: {} threads", threads));
  const auto started = std::chrono::steady_clock::now();
  const uint64_t batches = (blocks + kNvfp4BatchBlocks - 1) / kNvfp4BatchBlocks;
  std::vector<Nvfp4RandomCheck> per_worker(static_cast<size_t>(threads));
  std::atomic<uint64_t> done{0};
  const auto make_worker = [&](int w) {
    auto model = std::make_unique<Nvfp4Model>();
    model->reset();
    return
        [&, model = std::move(model), &mine = per_worker[static_cast<size_t>(w)],
         values = std::vector<uint32_t>(kNvfp4BatchBlocks * kB), codes = std::vector<uint32_t>(kNvfp4BatchBlocks * kB),
         scales = std::vector<uint32_t>(kNvfp4BatchBlocks)](uint64_t k) mutable {
          std::mt19937_64 rng(batch_seed(seed, k));
          const int family = static_cast<int>(k % kNvfp4Families.size());
          float tensor_scale = 0;
          for (int b = 0; b < kNvfp4BatchBlocks; ++b) {
            const Nvfp4TestBlock t = nvfp4_test_block(rng, family, tensor_scale);
            tensor_scale = t.tensor_scale;
            std::copy(t.values.begin(), t.values.end(), values.begin() + b * kB);
          }
          model->set_tensor_scale(bits_of(tensor_scale));
          model->quantize(values.data(), kNvfp4BatchBlocks, codes.data(), scales.data());
          for (int b = 0; b < kNvfp4BatchBlocks; ++b) {
            const std::vector<float> v = floats_of(&values[static_cast<size_t>(b * kB)], kB);
            uint32_t expected[kB];
            const uint32_t scale = core::nvfp4_encode_block(v.data(), kB, tensor_scale, expected);
            bool same = scales[static_cast<size_t>(b)] == scale;
            for (int i = 0; i < kB; ++i) same = same && codes[static_cast<size_t>(b * kB + i)] == expected[i];
            if (!same) {
              ++mine.mismatches;
              if (mine.first_mismatches.size() < 8) {
                std::string what =
                    fmt::format("tensor scale 0x{:08x}, scale rtl 0x{:02x} core 0x{:02x}:", bits_of(tensor_scale),
                                scales[static_cast<size_t>(b)], scale);
                for (int i = 0; i < kB; ++i)
                  what += fmt::format(" {:08x}->{:x}/{:x}", values[static_cast<size_t>(b * kB + i)],
                                      codes[static_cast<size_t>(b * kB + i)], expected[i]);
                mine.first_mismatches.push_back(std::move(what));
              }
            }
            if (family == 4) {
              const float d = core::decode(scale, core::kE4M3Fn) * tensor_scale;
              if (d > 0 && std::isfinite(d))
                for (int i = 0; i < kB; ++i, ++mine.tie_elements)
                  mine.single_rounding_differs +=
                      nvfp4_single_rounding_code(values[static_cast<size_t>(b * kB + i)], d) != expected[i];
            }
          }
          mine.blocks += kNvfp4BatchBlocks;
          mine.family_blocks[static_cast<size_t>(family)] += kNvfp4BatchBlocks;
          done.fetch_add(kNvfp4BatchBlocks);
        };
  };
  verify::for_each_chunk(batches, threads, make_worker, [&] {
    if (progress) progress(done.load(), batches * kNvfp4BatchBlocks);
  });
  Nvfp4RandomCheck total;
  for (Nvfp4RandomCheck& mine : per_worker) {
    total.blocks += mine.blocks;
    total.mismatches += mine.mismatches;
    for (size_t f = 0; f < total.family_blocks.size(); ++f) total.family_blocks[f] += mine.family_blocks[f];
    total.tie_elements += mine.tie_elements;
    total.single_rounding_differs += mine.single_rounding_differs;
    for (std::string& m : mine.first_mismatches)
      if (total.first_mismatches.size() < 8) total.first_mismatches.push_back(std::move(m));
  }
  total.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return total;
}

}  // namespace vapr::rtl
