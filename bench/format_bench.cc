// Throughput of the format library on the CPU: encode, decode, encode+pack, unpack+decode
// (values per second), one benchmark per representative format, all in one run so that
// ratios compare like with like.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "vapr/core/catalog.h"
#include "vapr/core/format_name.h"
#include "vapr/core/pack.h"

namespace {

using vapr::core::FpFormat;

constexpr size_t kCount = 1 << 16;

const std::vector<float>& values() {
  static const std::vector<float> v = [] {
    std::mt19937 rng(1);
    std::normal_distribution<float> normal(0.0f, 3.0f);
    std::vector<float> out(kCount);
    for (float& x : out) x = normal(rng);
    return out;
  }();
  return v;
}

FpFormat format_arg(const benchmark::State& state) {
  return vapr::core::kCatalog[static_cast<size_t>(state.range(0))].format;
}

void set_label(benchmark::State& state) {
  state.SetLabel(std::string(vapr::core::kCatalog[static_cast<size_t>(state.range(0))].name));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * kCount);
}

void BM_Encode(benchmark::State& state) {
  const FpFormat f = format_arg(state);
  std::vector<uint32_t> codes(kCount);
  for (auto _ : state) {
    for (size_t i = 0; i < kCount; ++i) codes[i] = vapr::core::encode(values()[i], f);
    benchmark::DoNotOptimize(codes.data());
  }
  set_label(state);
}

void BM_Decode(benchmark::State& state) {
  const FpFormat f = format_arg(state);
  std::vector<uint32_t> codes(kCount);
  for (size_t i = 0; i < kCount; ++i) codes[i] = vapr::core::encode(values()[i], f);
  std::vector<float> out(kCount);
  for (auto _ : state) {
    for (size_t i = 0; i < kCount; ++i) out[i] = vapr::core::decode(codes[i], f);
    benchmark::DoNotOptimize(out.data());
  }
  set_label(state);
}

void BM_EncodePacked(benchmark::State& state) {
  const FpFormat f = format_arg(state);
  std::vector<uint32_t> words(vapr::core::packed_word_count(kCount, f));
  for (auto _ : state) {
    vapr::core::encode_packed(values().data(), kCount, f, nullptr, words.data());
    benchmark::DoNotOptimize(words.data());
  }
  set_label(state);
}

void BM_DecodePacked(benchmark::State& state) {
  const FpFormat f = format_arg(state);
  std::vector<uint32_t> words(vapr::core::packed_word_count(kCount, f));
  vapr::core::encode_packed(values().data(), kCount, f, nullptr, words.data());
  std::vector<float> out(kCount);
  for (auto _ : state) {
    vapr::core::decode_packed(words.data(), kCount, f, out.data());
    benchmark::DoNotOptimize(out.data());
  }
  set_label(state);
}

// Catalog indices: E2M1, E3M2, E4M3, E5M2, E5M4, E5M10, E8M7.
void Representative(benchmark::internal::Benchmark* b) {
  for (int index : {0, 4, 8, 9, 14, 18, 19}) b->Arg(index);
}

BENCHMARK(BM_Encode)->Apply(Representative);
BENCHMARK(BM_Decode)->Apply(Representative);
BENCHMARK(BM_EncodePacked)->Apply(Representative);
BENCHMARK(BM_DecodePacked)->Apply(Representative);

}  // namespace

BENCHMARK_MAIN();
