// Independent reference conversions a format can be checked against, beside FormatOracle:
// CUDA's host conversion functions (compiled with g++ against CUDA's headers, no GPU needed)
// and GCC's _Float16. Which references exist for a format is decided by reference_for().
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vapr/core/fp_format.h"

namespace vapr::verify {

/// One reference implementation of a format's encode and decode.
struct Reference {
  std::string name;                        ///< e.g. "cuda:__nv_cvt_float_to_fp8(E4M3,SATFINITE)"
  uint32_t (*encode)(uint32_t fp32_bits);  ///< FP32 bits -> code
  uint32_t (*decode)(uint32_t code);       ///< code -> FP32 bits (nullptr: none)
};

/// References outside vapr that define `format` bit for bit (empty where none exists).
std::vector<Reference> external_references(const core::FpFormat& format);

/// True when CUDA's conversion headers were found at build time.
bool have_cuda_host_references();
/// True when the compiler has _Float16 (GCC on x86-64; not clang 14).
bool have_compiler_float16();

}  // namespace vapr::verify
