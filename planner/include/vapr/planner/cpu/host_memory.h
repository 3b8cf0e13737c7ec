// The memory half of the CPU motion backend (vapr/planner/motion/device_motion_backend.h) on plain
// host memory.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>

#include "vapr/planner/kernels/quant_check.h"

namespace vapr::planner::cpu {

/// Backend must derive from KernelBackend. Buffers are 256-byte aligned, zero-filled, and
/// padded by 256 bytes so that vectorised kernels may read a little past the end.
template <class Backend>
class HostMemory : public Backend {
 public:
  bool is_device() const override { return false; }
  void* allocate(size_t bytes) override {
    const size_t size = (bytes + 255) / 256 * 256 + 256;
    void* p = std::aligned_alloc(256, size);
    if (p == nullptr) throw std::bad_alloc();
    std::memset(p, 0, size);
    return p;
  }
  void release(void* ptr) override { std::free(ptr); }
  void upload(void* dst, const void* src, size_t bytes) override { std::memcpy(dst, src, bytes); }
  void download(void* dst, const void* src, size_t bytes) override { std::memcpy(dst, src, bytes); }
  void fill_zero(void* dst, size_t bytes) override { std::memset(dst, 0, bytes); }
  void copy(void* dst, const void* src, size_t bytes) override { std::memcpy(dst, src, bytes); }
  void synchronize() override {}
  uint64_t count_nonzero(const void* data, uint64_t values, int bytes_per_value) override {
    const auto* bytes = static_cast<const unsigned char*>(data);
    uint64_t nonzero = 0;
    for (uint64_t i = 0; i < values; ++i) {
      // Little-endian value i: its top byte carries the sign bit, which a zero may have set.
      const unsigned char* v = bytes + i * static_cast<uint64_t>(bytes_per_value);
      unsigned any = v[bytes_per_value - 1] & 0x7fu;
      for (int b = 0; b + 1 < bytes_per_value; ++b) any |= v[b];
      nonzero += any != 0;
    }
    return nonzero;
  }
  void fake_quantize(const uint32_t* in, uint32_t* out, size_t count, const core::FpFormat& format) override {
    for (size_t i = 0; i < count; ++i) out[i] = quant_check_output(in[i], format);
  }
};

}  // namespace vapr::planner::cpu
