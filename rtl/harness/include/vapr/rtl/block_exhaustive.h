// The OCP MX block quantiser's element encode, exhaustively over FP32 at a fixed scale: every
// finite FP32 value whose magnitude does not exceed the block's anchor, both signs, through the
// Verilated vapr_block_quant (vapr_verif_block_top), each code and every block's scale compared
// with vapr::core (mx_encode_element at that scale).
//
// How a scale is held fixed: each block carries one anchor, the largest magnitude with the scale
// code's exponent field (2^(emax_elem + scale - 127) with an all-ones mantissa; scale 0 uses the
// field emax_elem, as 2^-127 x 2^emax is below FP32's normal range), in a lane that rotates from
// block to block with alternating sign, and 31 values under test, every magnitude from 0 up to
// the anchor's in order. NaN and Inf are left out: one of them makes the whole block NaN (the
// scale edge cases are the test suite's, tests/rtl/block_quant_test.cc).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

namespace vapr::rtl {

struct BlockEncodeCheck {
  int unit = 0;                            ///< BlockModel unit (its block format)
  uint32_t scale = 127;                    ///< E8M0 scale code held by the anchors
  uint32_t anchor = 0;                     ///< the anchors' magnitude (FP32 bits)
  uint64_t values = 0;                     ///< values under test checked (anchors not counted)
  uint64_t mismatches = 0;                 ///< codes or block scales that differ from vapr::core
  std::vector<uint32_t> first_mismatches;  ///< up to 16 FP32 inputs whose code differed
  double seconds = 0;
};

/// The anchor magnitude holding scale code `scale` for unit `unit`'s element format; throws
/// vapr::ConfigError for a unit out of range or a scale FP32 input cannot produce.
uint32_t block_anchor(int unit, uint32_t scale);

/// Checks every magnitude in [0, min(anchor, magnitude_limit)] with both signs on `threads`
/// models; `progress(done, total)` is called from the calling thread about every second.
BlockEncodeCheck check_block_encode_exhaustive(int unit, uint32_t scale, int threads,
                                               const std::function<void(uint64_t, uint64_t)>& progress = {},
                                               uint32_t magnitude_limit = 0xFFFFFFFFu);

}  // namespace vapr::rtl
