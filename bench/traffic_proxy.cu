// traffic_proxy: the model's validation without converter hardware (issue 8).
//
// A producer kernel writes a tensor of N values and a consumer kernel reads it back and
// reduces it, as forward kinematics writes out_spheres and the collision kernels read it.
// At FP32 each value is a float. The narrow proxies move only the bytes a `width`-bit format
// would: floor(32 / width) codes a 32-bit word (core/pack.h's packing, so a 10-bit format
// moves one word for every three FP32 values). Each value also pays `alu` dependent integer
// operations on both sides, standing in for the conversion done in SM instructions.
//
// For every tensor size, the FP32 pair is written as a vapr.trace/1 trace (what the model
// calibrates on), and every run's measured kernel times go to a JSON file. `vapr
// validate-model` then compares the model's prediction for each width (Placement::kSm
// instructions, `alu` issue slots a value) with these measurements.
//
//   traffic_proxy --out DIR [--repeats R] [--alu K]
// writes DIR/proxy_measured.json and DIR/proxy_<N>_fp32.trace.json, and prints a table.
#include <cuda_runtime.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vapr/core/atomic_file.h"
#include "vapr/core/provenance.h"
#include "vapr/core/trace.h"

namespace {

#define PROXY_CHECK(call)                                                                       \
  do {                                                                                          \
    const cudaError_t err_ = (call);                                                            \
    if (err_ != cudaSuccess) {                                                                  \
      std::fprintf(stderr, "traffic_proxy: %s: %s\n", #call, cudaGetErrorString(err_));         \
      std::exit(1);                                                                             \
    }                                                                                           \
  } while (0)

__device__ __forceinline__ float value_at(uint64_t i, float seed) {
  return static_cast<float>(i & 1023u) * 0.001f + seed;
}

// `alu` dependent integer operations on a code (the stand-in for one conversion).
__device__ __forceinline__ uint32_t convert_work(uint32_t code, int alu) {
  for (int a = 0; a < alu; ++a) code = (code ^ (code >> 3)) + 0x9e37u;
  return code;
}

__global__ void produce_fp32(float* out, uint64_t n, float seed) {
  for (uint64_t i = blockIdx.x * static_cast<uint64_t>(blockDim.x) + threadIdx.x; i < n;
       i += static_cast<uint64_t>(gridDim.x) * blockDim.x)
    out[i] = value_at(i, seed);
}

__global__ void produce_packed(uint32_t* out, uint64_t words, int width, int per_word, int alu, float seed) {
  const uint32_t mask = (1u << width) - 1u;
  for (uint64_t w = blockIdx.x * static_cast<uint64_t>(blockDim.x) + threadIdx.x; w < words;
       w += static_cast<uint64_t>(gridDim.x) * blockDim.x) {
    uint32_t word = 0;
    for (int lane = 0; lane < per_word; ++lane) {
      const uint32_t bits = __float_as_uint(value_at(w * per_word + lane, seed));
      word |= (convert_work(bits >> (32 - width), alu) & mask) << (lane * width);
    }
    out[w] = word;
  }
}

// One atomic per block (warp shuffles, then the block's warps through shared memory), so the
// reduction's atomics stay negligible next to the tensor traffic at every size.
__device__ __forceinline__ void block_sum(float v, float* result) {
  __shared__ float warp_sums[32];
  for (int offset = 16; offset > 0; offset /= 2) v += __shfl_down_sync(0xffffffffu, v, offset);
  if ((threadIdx.x & 31) == 0) warp_sums[threadIdx.x / 32] = v;
  __syncthreads();
  if (threadIdx.x < 32) {
    v = threadIdx.x < blockDim.x / 32 ? warp_sums[threadIdx.x] : 0.f;
    for (int offset = 16; offset > 0; offset /= 2) v += __shfl_down_sync(0xffffffffu, v, offset);
    if (threadIdx.x == 0) atomicAdd(result, v);
  }
}

__global__ void consume_fp32(const float* in, uint64_t n, float* result) {
  float sum = 0.f;
  for (uint64_t i = blockIdx.x * static_cast<uint64_t>(blockDim.x) + threadIdx.x; i < n;
       i += static_cast<uint64_t>(gridDim.x) * blockDim.x)
    sum += in[i];
  block_sum(sum, result);
}

__global__ void consume_packed(const uint32_t* in, uint64_t words, int width, int per_word, int alu, float* result) {
  const uint32_t mask = (1u << width) - 1u;
  float sum = 0.f;
  for (uint64_t w = blockIdx.x * static_cast<uint64_t>(blockDim.x) + threadIdx.x; w < words;
       w += static_cast<uint64_t>(gridDim.x) * blockDim.x) {
    const uint32_t word = in[w];
    for (int lane = 0; lane < per_word; ++lane)
      sum += __uint_as_float(convert_work((word >> (lane * width)) & mask, alu) << (32 - width));
  }
  block_sum(sum, result);
}

struct Timing {
  double produce_us = 0, consume_us = 0;
};

// Mean kernel times over `repeats` producer/consumer pairs (after two untimed pairs).
Timing run_pair(uint64_t n, int width, int alu, int repeats, void* buffer, float* result, int sms) {
  const int per_word = width == 32 ? 1 : 32 / width;
  const uint64_t words = (n + per_word - 1) / per_word;
  const unsigned block = 256;
  const uint64_t wanted = (words + block - 1) / block;
  const unsigned grid = static_cast<unsigned>(wanted < static_cast<uint64_t>(sms) * 32 ? wanted : sms * 32ull);
  cudaEvent_t e[3];
  for (cudaEvent_t& x : e) PROXY_CHECK(cudaEventCreate(&x));
  Timing t;
  for (int r = -2; r < repeats; ++r) {
    const float seed = 0.5f + static_cast<float>(r) * 1e-3f;
    PROXY_CHECK(cudaEventRecord(e[0]));
    if (width == 32)
      produce_fp32<<<grid, block>>>(static_cast<float*>(buffer), n, seed);
    else
      produce_packed<<<grid, block>>>(static_cast<uint32_t*>(buffer), words, width, per_word, alu, seed);
    PROXY_CHECK(cudaEventRecord(e[1]));
    if (width == 32)
      consume_fp32<<<grid, block>>>(static_cast<const float*>(buffer), n, result);
    else
      consume_packed<<<grid, block>>>(static_cast<const uint32_t*>(buffer), words, width, per_word, alu, result);
    PROXY_CHECK(cudaEventRecord(e[2]));
    PROXY_CHECK(cudaEventSynchronize(e[2]));
    PROXY_CHECK(cudaGetLastError());
    float a = 0, b = 0;
    PROXY_CHECK(cudaEventElapsedTime(&a, e[0], e[1]));
    PROXY_CHECK(cudaEventElapsedTime(&b, e[1], e[2]));
    if (r >= 0) {
      t.produce_us += a * 1000.0 / repeats;
      t.consume_us += b * 1000.0 / repeats;
    }
  }
  for (cudaEvent_t& x : e) PROXY_CHECK(cudaEventDestroy(x));
  return t;
}

// The FP32 pair as trace records: the producer writes out_spheres, the consumer reads it.
vapr::core::Trace fp32_trace(uint64_t n, const Timing& t, int repeats, const std::string& gpu) {
  vapr::core::Trace trace;
  trace.source_json = nlohmann::json{{"gpu", gpu},
                                     {"storage", "fp32"},
                                     {"proxy", "traffic_proxy"},
                                     {"values", std::to_string(n)},
                                     {"git_revision", vapr::git_revision()},
                                     {"date", vapr::utc_timestamp()}}
                          .dump();
  for (int side = 0; side < 2; ++side) {
    vapr::core::KernelInvocation k;
    k.kernel = side == 0 ? "proxy_produce" : "proxy_consume";
    k.phase = vapr::core::Phase::kOther;
    k.repeat = 1;
    k.loop_id = 1;
    k.loop_count = static_cast<uint32_t>(repeats);
    k.time_us = side == 0 ? t.produce_us : t.consume_us;
    k.tensors.push_back({vapr::core::Tensor::kOutSpheres,
                         side == 0 ? vapr::core::Access::kWrite : vapr::core::Access::kRead, n, n * 4, 1.0});
    trace.invocations.push_back(k);
  }
  return trace;
}

}  // namespace

constexpr const char* kUsage = "usage: traffic_proxy --out DIR [--repeats R (1..10000)] [--alu K (0..64)]\n";

int main(int argc, char** argv) {
  std::filesystem::path out;
  int repeats = 50, alu = 4;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) out = argv[++i];
    else if (a == "--repeats" && i + 1 < argc) repeats = std::atoi(argv[++i]);
    else if (a == "--alu" && i + 1 < argc) alu = std::atoi(argv[++i]);
    else {
      std::fputs(kUsage, stderr);
      return 2;
    }
  }
  if (out.empty() || repeats < 1 || repeats > 10000 || alu < 0 || alu > 64) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  cudaDeviceProp prop{};
  PROXY_CHECK(cudaGetDeviceProperties(&prop, 0));
  const std::string gpu = prop.name;
  const std::vector<uint64_t> sizes = {1ull << 18, 1ull << 20, 1ull << 22, 1ull << 24, 1ull << 26};
  const std::vector<int> widths = {32, 16, 10, 8, 6, 5, 4};
  void* buffer = nullptr;
  float* result = nullptr;
  PROXY_CHECK(cudaMalloc(&buffer, sizes.back() * 4));
  PROXY_CHECK(cudaMalloc(&result, sizeof(float)));
  nlohmann::ordered_json j;
  j["schema"] = "vapr.traffic-proxy/1";
  j["gpu"] = gpu;
  j["repeats"] = repeats;
  j["alu_ops_per_value"] = alu;
  j["command"] = "traffic_proxy --out " + out.string() + " --repeats " + std::to_string(repeats) +
                 " --alu " + std::to_string(alu);
  j["git_revision"] = vapr::git_revision();
  j["date"] = vapr::utc_timestamp();
  std::printf("%12s %6s %12s %12s %10s\n", "values", "width", "produce us", "consume us", "vs fp32");
  for (uint64_t n : sizes) {
    Timing fp32;
    for (int width : widths) {
      const Timing t = run_pair(n, width, alu, repeats, buffer, result, prop.multiProcessorCount);
      if (width == 32) {
        fp32 = t;
        const std::string name = "proxy_" + std::to_string(n) + "_fp32.trace.json";
        vapr::write_file_atomically(out / name, vapr::core::trace_to_json(fp32_trace(n, t, repeats, gpu)));
      }
      j["runs"].push_back({{"values", n}, {"width", width}, {"produce_us", t.produce_us}, {"consume_us", t.consume_us}});
      std::printf("%12llu %6d %12.2f %12.2f %9.3fx\n", static_cast<unsigned long long>(n), width, t.produce_us,
                  t.consume_us, (fp32.produce_us + fp32.consume_us) / (t.produce_us + t.consume_us));
    }
  }
  vapr::write_file_atomically(out / "proxy_measured.json", j.dump(1) + "\n");
  cudaFree(buffer);
  cudaFree(result);
  return 0;
}
