// Checking an encoder or decoder against the oracle and the external references.
//
// The encoder under test is anything that converts batches of FP32 bit patterns: vapr::core
// itself, a Verilated RTL model, a GPU kernel's dumped output. Each worker thread gets its
// own instance from a factory, because simulation models are not thread-safe.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vapr/core/fp_format.h"
#include "vapr/verify/reference.h"

namespace vapr::verify {

class BatchEncoder {
 public:
  virtual ~BatchEncoder() = default;
  /// out[i] = code of FP32 bits in[i], for i < n.
  virtual void encode(const uint32_t* in, uint32_t* out, size_t n) = 0;
};
using EncoderFactory = std::function<std::unique_ptr<BatchEncoder>()>;

/// The encoder of vapr::core for `format` (round-to-nearest/zero formats only).
EncoderFactory core_encoder(const core::FpFormat& format);

struct Mismatch {
  uint32_t input = 0;
  uint32_t got = 0;
  uint32_t expected = 0;
};

struct CheckResult {
  std::string format;     ///< canonical name
  std::string reference;  ///< "oracle" or an external reference's name
  std::string check;      ///< "encode" or "decode"
  uint64_t inputs = 0;
  uint64_t mismatches = 0;
  double seconds = 0;
  std::vector<Mismatch> examples;  ///< the first few mismatches
};

/// The sampled input set of the CI suite: 2^22 FP32 bit patterns, both signs of every FP32
/// exponent, each with the mantissas around every possible rounding position (tie - 1, tie,
/// tie + 1, exact, just below the next step, for all-ones, all-ones - 1, 0, 1 and random kept
/// prefixes), so that every format's rounding boundaries, ties, subnormal range and overflow
/// threshold are hit, plus Inf, NaNs (quiet and signalling) and random fill. Deterministic.
std::vector<uint32_t> boundary_inputs(uint64_t seed = 0x5EEDF00Dull);

/// True when `a` and `b` are the same code, or both NaN codes of `format`.
bool same_result(uint32_t a, uint32_t b, const core::FpFormat& format);

/// Encoder vs the oracle (reference == nullptr) or an external reference, on `inputs`.
CheckResult check_encode(const core::FpFormat& format, const Reference* reference, const std::vector<uint32_t>& inputs,
                         const EncoderFactory& encoder);

/// Encoder vs oracle or reference over all 2^32 FP32 inputs, on `threads` threads;
/// `progress(done_inputs)` is called now and then from one thread.
CheckResult check_encode_exhaustive(const core::FpFormat& format, const Reference* reference,
                                    const EncoderFactory& encoder, int threads,
                                    const std::function<void(uint64_t)>& progress = {});

/// vapr::core's decode of every code vs the oracle's exact value (reference == nullptr) or an
/// external decoder.
CheckResult check_decode(const core::FpFormat& format, const Reference* reference);

/// Formats the exhaustive report covers: presets, catalog, and the option variants that have
/// an external reference (nosat FP8, round-toward-zero FP6/FP4). Duplicates removed; each
/// entry carries every name it is known by ("E4M3 = e4m3fn").
struct VerifiedFormat {
  std::string label;
  core::FpFormat format;
};
std::vector<VerifiedFormat> formats_to_verify();

}  // namespace vapr::verify
