// The memory half of a KernelBackend on plain host memory, shared by part 1's CPU backend and
// the motion planner's CPU backend so that both hand out buffers the same way.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <new>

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
};

}  // namespace vapr::planner::cpu
