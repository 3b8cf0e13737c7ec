// The CI verification suite: vapr::core against the oracle and every external reference,
// encode on the 2^22-input boundary set, decode on every code, for every preset, catalog
// format and referenced option variant. And proof that the suite can fail: an encoder with a
// wrong tie rule (ties away from zero) must be caught.
#include <gtest/gtest.h>

#include "vapr/core/catalog.h"
#include "vapr/core/convert.h"
#include "vapr/core/format_name.h"
#include "vapr/verify/checks.h"
#include "vapr/verify/oracle.h"

namespace vapr::verify {
namespace {

const std::vector<uint32_t>& inputs() {
  static const std::vector<uint32_t> set = boundary_inputs();
  return set;
}

std::string describe(const CheckResult& r) {
  std::string s = r.format + " vs " + r.reference + ":";
  for (const Mismatch& m : r.examples) {
    char buf[96];
    std::snprintf(buf, sizeof buf, " [in %08x got %x want %x]", m.input, m.got, m.expected);
    s += buf;
  }
  return s;
}

class FormatSuite : public ::testing::TestWithParam<VerifiedFormat> {};

TEST_P(FormatSuite, DecodeEveryCode) {
  const core::FpFormat& f = GetParam().format;
  if (f.width() <= 16) {
    const CheckResult r = check_decode(f, nullptr);
    EXPECT_EQ(r.inputs, uint64_t{1} << f.width());
    EXPECT_EQ(r.mismatches, 0u) << describe(r);
  }
  for (const Reference& ref : external_references(f)) {
    const CheckResult r = check_decode(f, &ref);
    EXPECT_EQ(r.mismatches, 0u) << describe(r);
  }
}

TEST_P(FormatSuite, EncodeBoundarySetAgainstOracle) {
  const CheckResult r = check_encode(GetParam().format, nullptr, inputs(), core_encoder(GetParam().format));
  EXPECT_EQ(r.inputs, size_t{1} << 22);
  EXPECT_EQ(r.mismatches, 0u) << describe(r);
}

TEST_P(FormatSuite, EncodeBoundarySetAgainstExternalReferences) {
  for (const Reference& ref : external_references(GetParam().format)) {
    const CheckResult r = check_encode(GetParam().format, &ref, inputs(), core_encoder(GetParam().format));
    EXPECT_EQ(r.mismatches, 0u) << describe(r);
  }
}

INSTANTIATE_TEST_SUITE_P(AllFormats, FormatSuite, ::testing::ValuesIn(formats_to_verify()),
                         [](const ::testing::TestParamInfo<VerifiedFormat>& param_info) {
                           std::string name = core::format_name(param_info.param.format);
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

TEST(FormatSuiteCoverage, ReferencesExistWhereTheDesignNamesThem) {
  EXPECT_EQ(external_references(core::kFp16).size(),
            (have_cuda_host_references() ? 1u : 0u) + (have_compiler_float16() ? 1u : 0u));
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
  EXPECT_TRUE(have_compiler_float16());  // GCC on x86-64 always has it: don't lose it silently
#endif
  if (!have_cuda_host_references()) return;
  for (const char* name : {"e4m3fn", "e4m3fn:nosat", "e5m2", "e5m2:nosat", "e2m3fn", "e2m3fn:rtz", "e3m2fn",
                           "e3m2fn:rtz", "e2m1fn", "e2m1fn:rtz", "bf16"})
    EXPECT_EQ(external_references(core::parse_format(name)).size(), 1u) << name;
}

TEST(FormatSuiteCoverage, BoundarySetCoversSpecialInputs) {
  const std::vector<uint32_t>& in = inputs();
  auto has = [&](uint32_t bits) { return std::find(in.begin(), in.end(), bits) != in.end(); };
  for (uint32_t bits : {0x00000000u, 0x80000000u, 0x7F800000u, 0xFF800000u, 0x7FC00000u, 0x7F800001u, 0x00000001u,
                        0x807FFFFFu, 0x7F7FFFFFu, 0x43E80000u /*464*/, 0x477FF000u /*65520*/})
    EXPECT_TRUE(has(bits)) << std::hex << bits;
}

// The same converter with ties rounded away from zero: must not pass.
struct TiesAway {
  static constexpr bool round_up_on_tie(bool) { return true; }
};
class TiesAwayEncoder final : public BatchEncoder {
 public:
  explicit TiesAwayEncoder(core::FpFormat f) : f_(f) {}
  void encode(const uint32_t* in, uint32_t* out, size_t n) override {
    for (size_t i = 0; i < n; ++i) out[i] = core::fp32_to_fpn<TiesAway>(in[i], f_);
  }

 private:
  core::FpFormat f_;
};

TEST(FormatSuiteCanFail, WrongTieRuleIsCaughtForEveryFormat) {
  for (const VerifiedFormat& v : formats_to_verify()) {
    if (v.format.rounding != core::Rounding::kNearestEven || v.format.is_fp32()) continue;
    const EncoderFactory mutant = [f = v.format] { return std::make_unique<TiesAwayEncoder>(f); };
    const CheckResult r = check_encode(v.format, nullptr, inputs(), mutant);
    EXPECT_GT(r.mismatches, 0u) << v.label << ": the suite did not notice ties away from zero";
    for (const Reference& ref : external_references(v.format))
      EXPECT_GT(check_encode(v.format, &ref, inputs(), mutant).mismatches, 0u) << ref.name;
  }
}

}  // namespace
}  // namespace vapr::verify
