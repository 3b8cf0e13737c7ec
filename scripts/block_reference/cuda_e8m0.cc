// CUDA's host-side E8M0 conversions (cuda_fp8.h, CUDA 12.8+) as a reference for vapr's e8m0.h.
// Reads FP32 bit patterns (hex, one per line) on stdin; prints per input
// "bits rz_nosat rz_sat rp_nosat rp_sat" as hex. Built and run by make_block_reference.py.
#include <cuda_fp8.h>

#include <cstdint>
#include <cstdio>
#include <cstring>

int main() {
  unsigned bits = 0;
  while (std::scanf("%x", &bits) == 1) {
    float x;
    std::memcpy(&x, &bits, sizeof x);
    std::printf("%08x %02x %02x %02x %02x\n", bits, unsigned(__nv_cvt_float_to_e8m0(x, __NV_NOSAT, cudaRoundZero)),
                unsigned(__nv_cvt_float_to_e8m0(x, __NV_SATFINITE, cudaRoundZero)),
                unsigned(__nv_cvt_float_to_e8m0(x, __NV_NOSAT, cudaRoundPosInf)),
                unsigned(__nv_cvt_float_to_e8m0(x, __NV_SATFINITE, cudaRoundPosInf)));
  }
  return 0;
}
