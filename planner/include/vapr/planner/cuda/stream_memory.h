// The memory half of the CUDA motion backend (vapr/planner/motion/device_motion_backend.h) on
// device memory and one CUDA stream: every copy and fill is ordered on the backend's stream,
// uploads and downloads wait for it.
#pragma once

#include <cuda_runtime_api.h>

#include <cstddef>
#include <cstdint>

#include "vapr/planner/cuda/cuda_check.h"
#include "vapr/planner/cuda/cuda_kernels.h"

namespace vapr::planner::cuda {

/// Backend must derive from KernelBackend. Owns a non-blocking stream on `device`.
template <class Backend>
class StreamMemory : public Backend {
 public:
  explicit StreamMemory(int device) : stream_(create_stream(device)), stream_device_(device) {}
  ~StreamMemory() override { cudaStreamDestroy(stream_); }
  StreamMemory(const StreamMemory&) = delete;
  StreamMemory& operator=(const StreamMemory&) = delete;

  bool is_device() const override { return true; }
  void bind_thread() override { VAPR_CUDA_CHECK(cudaSetDevice(stream_device_), "cudaSetDevice"); }
  void* allocate(size_t bytes) override {
    void* p = nullptr;
    VAPR_CUDA_CHECK(cudaMalloc(&p, bytes == 0 ? 1 : bytes), "cudaMalloc");
    // The zero fill goes on this backend's stream, ahead of every later use of the buffer. A
    // plain cudaMemset runs on the legacy default stream, which does not wait for or order with
    // a non-blocking stream: on a busy GPU (several MPI ranks, or workers, sharing it) it could
    // land after the first kernel wrote the buffer and zero its results.
    VAPR_CUDA_CHECK(cudaMemsetAsync(p, 0, bytes == 0 ? 1 : bytes, stream_), "cudaMemsetAsync");
    return p;
  }
  void release(void* ptr) override { cudaFree(ptr); }
  void upload(void* dst, const void* src, size_t bytes) override {
    VAPR_CUDA_CHECK(cudaMemcpyAsync(dst, src, bytes, cudaMemcpyHostToDevice, stream_), "upload");
    VAPR_CUDA_CHECK(cudaStreamSynchronize(stream_), "upload");
  }
  void download(void* dst, const void* src, size_t bytes) override {
    VAPR_CUDA_CHECK(cudaMemcpyAsync(dst, src, bytes, cudaMemcpyDeviceToHost, stream_), "download");
    VAPR_CUDA_CHECK(cudaStreamSynchronize(stream_), "download");
  }
  void fill_zero(void* dst, size_t bytes) override {
    VAPR_CUDA_CHECK(cudaMemsetAsync(dst, 0, bytes, stream_), "fill_zero");
  }
  void copy(void* dst, const void* src, size_t bytes) override {
    VAPR_CUDA_CHECK(cudaMemcpyAsync(dst, src, bytes, cudaMemcpyDeviceToDevice, stream_), "copy");
  }
  void synchronize() override { VAPR_CUDA_CHECK(cudaStreamSynchronize(stream_), "synchronize"); }
  uint64_t count_nonzero(const void* data, uint64_t values, int bytes_per_value) override {
    return count_nonzero_values(data, values, bytes_per_value, stream_);
  }
  void fake_quantize(const uint32_t* in, uint32_t* out, size_t count, const core::FpFormat& format) override {
    fake_quantize_bits(in, out, count, format, stream_);
    synchronize();
  }
  /// The stream every launch of this backend goes on.
  cudaStream_t stream() const { return stream_; }

 private:
  cudaStream_t stream_;
  int stream_device_;
  static cudaStream_t create_stream(int device) {
    VAPR_CUDA_CHECK(cudaSetDevice(device), "cudaSetDevice");
    cudaStream_t s = nullptr;
    VAPR_CUDA_CHECK(cudaStreamCreateWithFlags(&s, cudaStreamNonBlocking), "cudaStreamCreate");
    return s;
  }
};

}  // namespace vapr::planner::cuda
