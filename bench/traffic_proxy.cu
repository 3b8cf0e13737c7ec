// traffic_proxy: the model's validation without converter hardware.
//
// A producer kernel writes a tensor of N values and a consumer kernel reads it back and
// reduces it, as forward kinematics writes out_spheres and the collision kernels read it.
// Three paths store the tensor:
//   packed  FP32, or the bytes a `width`-bit format would move: floor(32 / width) codes a
//           32-bit word (core/pack.h's packing), each value paying `alu` dependent integer
//           operations on both sides, standing in for a conversion done in SM instructions;
//   fp16    native half2 stores and loads (hardware F2FP / HADD2.F32 conversions);
//   fp8     native E4M3 x4 stores and loads (hardware cvt.satfinite.e4m3x2 / e4m3x2->f16x2).
// The native paths are what a GPU with converters for a format does today; the packed path
// is what vapr's model predicts for formats no GPU converts.
//
// Every (size, path, width) point is measured `trials` times; a trial is the mean of
// `repeats` producer/consumer pairs after two untimed ones. For every size the FP32 pair is
// written as a vapr.trace/1 trace (what the model calibrates on), and all trials go to
// DIR/proxy_measured.json (schema vapr.traffic-proxy/2).
//
//   traffic_proxy --out DIR [--repeats R] [--alu K] [--trials T] [--log2-sizes LO:HI]
#include <cuda_fp16.h>
#include <cuda_fp8.h>
#include <cuda_runtime.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vapr/core/atomic_file.h"
#include "vapr/core/provenance.h"
#include "vapr/core/trace.h"

namespace {

#define PROXY_CHECK(call)                                                               \
  do {                                                                                  \
    const cudaError_t err_ = (call);                                                    \
    if (err_ != cudaSuccess) {                                                          \
      std::fprintf(stderr, "traffic_proxy: %s: %s\n", #call, cudaGetErrorString(err_)); \
      std::exit(1);                                                                     \
    }                                                                                   \
  } while (0)

enum class Path { kPacked, kNativeFp16, kNativeFp8 };

const char* path_name(Path p) {
  switch (p) {
    case Path::kPacked: return "packed";
    case Path::kNativeFp16: return "fp16";
    case Path::kNativeFp8: return "fp8";
  }
  return "?";
}

__device__ __forceinline__ float value_at(uint64_t i, float seed) {
  return static_cast<float>(i & 1023u) * 0.001f + seed;
}

// `alu` dependent integer operations on a code (the stand-in for one conversion).
__device__ __forceinline__ uint32_t convert_work(uint32_t code, int alu) {
  for (int a = 0; a < alu; ++a) code = (code ^ (code >> 3)) + 0x9e37u;
  return code;
}

__device__ __forceinline__ uint64_t grid_start() {
  return blockIdx.x * static_cast<uint64_t>(blockDim.x) + threadIdx.x;
}
__device__ __forceinline__ uint64_t grid_stride() { return static_cast<uint64_t>(gridDim.x) * blockDim.x; }

__global__ void produce_fp32(float* out, uint64_t n, float seed) {
  for (uint64_t i = grid_start(); i < n; i += grid_stride()) out[i] = value_at(i, seed);
}

__global__ void produce_packed(uint32_t* out, uint64_t words, int width, int per_word, int alu, float seed) {
  const uint32_t mask = (1u << width) - 1u;
  for (uint64_t w = grid_start(); w < words; w += grid_stride()) {
    uint32_t word = 0;
    for (int lane = 0; lane < per_word; ++lane) {
      const uint32_t bits = __float_as_uint(value_at(w * per_word + lane, seed));
      word |= (convert_work(bits >> (32 - width), alu) & mask) << (lane * width);
    }
    out[w] = word;
  }
}

__global__ void produce_fp16(__half2* out, uint64_t words, float seed) {
  for (uint64_t w = grid_start(); w < words; w += grid_stride())
    out[w] = __floats2half2_rn(value_at(2 * w, seed), value_at(2 * w + 1, seed));
}

__global__ void produce_fp8(uint32_t* out, uint64_t words, float seed) {
  for (uint64_t w = grid_start(); w < words; w += grid_stride()) {
    const float2 lo = {value_at(4 * w, seed), value_at(4 * w + 1, seed)};
    const float2 hi = {value_at(4 * w + 2, seed), value_at(4 * w + 3, seed)};
    out[w] = static_cast<uint32_t>(__nv_cvt_float2_to_fp8x2(lo, __NV_SATFINITE, __NV_E4M3)) |
             static_cast<uint32_t>(__nv_cvt_float2_to_fp8x2(hi, __NV_SATFINITE, __NV_E4M3)) << 16;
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
  for (uint64_t i = grid_start(); i < n; i += grid_stride()) sum += in[i];
  block_sum(sum, result);
}

__global__ void consume_packed(const uint32_t* in, uint64_t words, int width, int per_word, int alu, float* result) {
  const uint32_t mask = (1u << width) - 1u;
  float sum = 0.f;
  for (uint64_t w = grid_start(); w < words; w += grid_stride()) {
    const uint32_t word = in[w];
    for (int lane = 0; lane < per_word; ++lane)
      sum += __uint_as_float(convert_work((word >> (lane * width)) & mask, alu) << (32 - width));
  }
  block_sum(sum, result);
}

__global__ void consume_fp16(const __half2* in, uint64_t words, float* result) {
  float sum = 0.f;
  for (uint64_t w = grid_start(); w < words; w += grid_stride()) {
    const float2 f = __half22float2(in[w]);
    sum += f.x + f.y;
  }
  block_sum(sum, result);
}

__global__ void consume_fp8(const uint32_t* in, uint64_t words, float* result) {
  float sum = 0.f;
  for (uint64_t w = grid_start(); w < words; w += grid_stride()) {
    const uint32_t word = in[w];
    for (int half = 0; half < 2; ++half) {
      const __half2_raw raw =
          __nv_cvt_fp8x2_to_halfraw2(static_cast<__nv_fp8x2_storage_t>(word >> (16 * half)), __NV_E4M3);
      const float2 f = __half22float2(__half2(raw));
      sum += f.x + f.y;
    }
  }
  block_sum(sum, result);
}

struct Point {
  Path path = Path::kPacked;
  int width = 32;
};

struct Trial {
  double produce_us = 0, consume_us = 0;
  double total() const { return produce_us + consume_us; }
};

struct Launch {
  unsigned grid = 0, block = 256;
};

int values_per_word(const Point& p) { return p.width == 32 ? 1 : 32 / p.width; }

Launch launch_shape(uint64_t words, int sms) {
  Launch l;
  const uint64_t wanted = (words + l.block - 1) / l.block;
  l.grid = static_cast<unsigned>(std::min<uint64_t>(wanted, static_cast<uint64_t>(sms) * 32));
  return l;
}

void launch_produce(const Point& p, uint64_t n, int alu, const Launch& l, void* buffer, float seed) {
  const uint64_t words = (n + values_per_word(p) - 1) / values_per_word(p);
  switch (p.path) {
    case Path::kNativeFp16: produce_fp16<<<l.grid, l.block>>>(static_cast<__half2*>(buffer), words, seed); break;
    case Path::kNativeFp8: produce_fp8<<<l.grid, l.block>>>(static_cast<uint32_t*>(buffer), words, seed); break;
    case Path::kPacked:
      if (p.width == 32)
        produce_fp32<<<l.grid, l.block>>>(static_cast<float*>(buffer), n, seed);
      else
        produce_packed<<<l.grid, l.block>>>(static_cast<uint32_t*>(buffer), words, p.width, values_per_word(p), alu,
                                            seed);
      break;
  }
}

void launch_consume(const Point& p, uint64_t n, int alu, const Launch& l, const void* buffer, float* result) {
  const uint64_t words = (n + values_per_word(p) - 1) / values_per_word(p);
  switch (p.path) {
    case Path::kNativeFp16:
      consume_fp16<<<l.grid, l.block>>>(static_cast<const __half2*>(buffer), words, result);
      break;
    case Path::kNativeFp8: consume_fp8<<<l.grid, l.block>>>(static_cast<const uint32_t*>(buffer), words, result); break;
    case Path::kPacked:
      if (p.width == 32)
        consume_fp32<<<l.grid, l.block>>>(static_cast<const float*>(buffer), n, result);
      else
        consume_packed<<<l.grid, l.block>>>(static_cast<const uint32_t*>(buffer), words, p.width, values_per_word(p),
                                            alu, result);
      break;
  }
}

// Mean kernel times over `repeats` producer/consumer pairs (after two untimed pairs).
Trial run_trial(const Point& p, uint64_t n, int alu, int repeats, const Launch& l, void* buffer, float* result) {
  cudaEvent_t e[3];
  for (cudaEvent_t& x : e) PROXY_CHECK(cudaEventCreate(&x));
  Trial t;
  for (int r = -2; r < repeats; ++r) {
    const float seed = 0.5f + static_cast<float>(r) * 1e-3f;
    PROXY_CHECK(cudaEventRecord(e[0]));
    launch_produce(p, n, alu, l, buffer, seed);
    PROXY_CHECK(cudaEventRecord(e[1]));
    launch_consume(p, n, alu, l, buffer, result);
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

// The median trial by total time (the point's reported time; min and max show its spread).
Trial median_trial(std::vector<Trial> trials) {
  std::sort(trials.begin(), trials.end(), [](const Trial& a, const Trial& b) { return a.total() < b.total(); });
  return trials[trials.size() / 2];
}

// The FP32 pair as trace records: the producer writes out_spheres, the consumer reads it.
vapr::core::Trace fp32_trace(uint64_t n, const Trial& t, int repeats, const std::string& gpu) {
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

constexpr const char* kUsage =
    "usage: traffic_proxy --out DIR [--repeats R (1..10000, default 50)] [--alu K (0..64, default 4)]\n"
    "                     [--trials T (1..50, default 3)] [--log2-sizes LO:HI (10..28, default 14:26)]\n"
    "Writes DIR/proxy_measured.json and DIR/proxy_<N>_fp32.trace.json; prints a table.\n"
    "Under CUDA MPS, CUDA_MPS_ACTIVE_THREAD_PERCENTAGE is recorded in the JSON.\n";

// A whole decimal in [lo, hi], or exit 2 naming the option.
long parse_int(const char* option, const char* text, long lo, long hi) {
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (errno != 0 || end == text || *end != '\0' || v < lo || v > hi) {
    std::fprintf(stderr, "traffic_proxy: %s: \"%s\" is not a whole number in [%ld, %ld]\n", option, text, lo, hi);
    std::exit(2);
  }
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path out;
  int repeats = 50, alu = 4, trials = 3, log2_lo = 14, log2_hi = 26;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--out" && has_value)
      out = argv[++i];
    else if (a == "--repeats" && has_value)
      repeats = static_cast<int>(parse_int("--repeats", argv[++i], 1, 10000));
    else if (a == "--alu" && has_value)
      alu = static_cast<int>(parse_int("--alu", argv[++i], 0, 64));
    else if (a == "--trials" && has_value)
      trials = static_cast<int>(parse_int("--trials", argv[++i], 1, 50));
    else if (a == "--log2-sizes" && has_value) {
      const std::string v = argv[++i];
      const size_t colon = v.find(':');
      if (colon == std::string::npos) {
        std::fprintf(stderr, "traffic_proxy: --log2-sizes: \"%s\" is not LO:HI\n", v.c_str());
        return 2;
      }
      log2_lo = static_cast<int>(parse_int("--log2-sizes LO", v.substr(0, colon).c_str(), 10, 28));
      log2_hi = static_cast<int>(parse_int("--log2-sizes HI", v.substr(colon + 1).c_str(), log2_lo, 28));
    } else {
      std::fputs(kUsage, stderr);
      return 2;
    }
  }
  if (out.empty()) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  cudaDeviceProp prop{};
  PROXY_CHECK(cudaGetDeviceProperties(&prop, 0));
  const std::string gpu = prop.name;
  const char* mps = std::getenv("CUDA_MPS_ACTIVE_THREAD_PERCENTAGE");
  std::vector<uint64_t> sizes;
  for (int k = log2_lo; k <= log2_hi; ++k) sizes.push_back(1ull << k);
  std::vector<Point> points;
  for (int width : {32, 16, 10, 8, 6, 5, 4}) points.push_back({Path::kPacked, width});
  points.push_back({Path::kNativeFp16, 16});
  points.push_back({Path::kNativeFp8, 8});
  void* buffer = nullptr;
  float* result = nullptr;
  PROXY_CHECK(cudaMalloc(&buffer, sizes.back() * 4));
  PROXY_CHECK(cudaMalloc(&result, sizeof(float)));
  std::string command = "traffic_proxy";
  for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
  nlohmann::ordered_json j;
  j["schema"] = "vapr.traffic-proxy/2";
  j["gpu"] = gpu;
  j["sms"] = prop.multiProcessorCount;
  j["l2_bytes"] = prop.l2CacheSize;
  j["mps_active_thread_percentage"] = mps ? nlohmann::ordered_json(mps) : nlohmann::ordered_json(nullptr);
  j["repeats"] = repeats;
  j["trials"] = trials;
  j["alu_ops_per_value"] = alu;
  j["command"] = command;
  j["git_revision"] = vapr::git_revision();
  j["date"] = vapr::utc_timestamp();
  j["runs"] = nlohmann::ordered_json::array();
  std::printf("# %s, %d SMs, MPS active threads %s%%\n", gpu.c_str(), prop.multiProcessorCount, mps ? mps : "100");
  std::printf("%10s %7s %6s %11s %11s %11s %9s\n", "values", "path", "width", "produce us", "consume us", "spread %",
              "vs fp32");
  for (uint64_t n : sizes) {
    Trial fp32;
    for (const Point& p : points) {
      const uint64_t words = (n + values_per_word(p) - 1) / values_per_word(p);
      const Launch l = launch_shape(words, prop.multiProcessorCount);
      std::vector<Trial> runs;
      for (int t = 0; t < trials; ++t) runs.push_back(run_trial(p, n, alu, repeats, l, buffer, result));
      const Trial mid = median_trial(runs);
      double lo = mid.total(), hi = mid.total();
      nlohmann::ordered_json per_trial = nlohmann::ordered_json::array();
      for (const Trial& t : runs) {
        lo = std::min(lo, t.total());
        hi = std::max(hi, t.total());
        per_trial.push_back({{"produce_us", t.produce_us}, {"consume_us", t.consume_us}});
      }
      if (p.path == Path::kPacked && p.width == 32) {
        fp32 = mid;
        const std::string name = "proxy_" + std::to_string(n) + "_fp32.trace.json";
        vapr::write_file_atomically(out / name, vapr::core::trace_to_json(fp32_trace(n, mid, repeats, gpu)));
      }
      j["runs"].push_back({{"values", n},
                           {"path", path_name(p.path)},
                           {"width", p.width},
                           {"grid", l.grid},
                           {"block", l.block},
                           {"produce_us", mid.produce_us},
                           {"consume_us", mid.consume_us},
                           {"trials", per_trial}});
      std::printf("%10llu %7s %6d %11.2f %11.2f %11.1f %8.3fx\n", static_cast<unsigned long long>(n), path_name(p.path),
                  p.width, mid.produce_us, mid.consume_us, 100.0 * (hi - lo) / mid.total(), fp32.total() / mid.total());
    }
  }
  vapr::write_file_atomically(out / "proxy_measured.json", j.dump(1) + "\n");
  cudaFree(buffer);
  cudaFree(result);
  return 0;
}
