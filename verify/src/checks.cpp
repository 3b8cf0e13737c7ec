// Encoder/decoder checks; see checks.h.
#include "vapr/verify/checks.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <optional>
#include <random>

#include "vapr/core/catalog.h"
#include "vapr/core/convert.h"
#include "vapr/core/format_name.h"
#include "vapr/verify/exhaustive.h"
#include "vapr/verify/oracle.h"

namespace vapr::verify {
namespace {

constexpr size_t kMaxExamples = 8;

class CoreEncoder final : public BatchEncoder {
 public:
  explicit CoreEncoder(core::FpFormat f) : format_(f) {}
  void encode(const uint32_t* in, uint32_t* out, size_t n) override {
    for (size_t i = 0; i < n; ++i) out[i] = core::fp32_to_fpn(in[i], format_);
  }

 private:
  core::FpFormat format_;
};

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Counts and remembers the first few mismatches.
struct Tally {
  uint64_t mismatches = 0;
  std::vector<Mismatch> examples;
  void add(uint32_t input, uint32_t got, uint32_t expected) {
    ++mismatches;
    if (examples.size() < kMaxExamples) examples.push_back({input, got, expected});
  }
};

std::string reference_name(const Reference* reference) { return reference ? reference->name : "oracle"; }

}  // namespace

EncoderFactory core_encoder(const core::FpFormat& format) {
  return [format] { return std::make_unique<CoreEncoder>(format); };
}

std::vector<uint32_t> boundary_inputs(uint64_t seed) {
  constexpr size_t kPerExponent = 8192;
  std::mt19937_64 rng(seed);
  std::vector<uint32_t> inputs;
  inputs.reserve(2 * 256 * kPerExponent);
  std::vector<uint32_t> mantissas;
  for (uint32_t sign = 0; sign < 2; ++sign) {
    for (uint32_t exponent = 0; exponent < 256; ++exponent) {
      mantissas = {0, 1, 2, 0x7FFFFF, 0x7FFFFE, 0x400000, 0x3FFFFF, 0x400001, 0x200000};
      for (int d = 1; d <= 23; ++d) {  // d = number of discarded mantissa bits
        const uint32_t prefix_mask = (1u << (23 - d)) - 1;
        const uint32_t prefixes[] = {prefix_mask,
                                     prefix_mask - 1,
                                     0,
                                     1,
                                     static_cast<uint32_t>(rng()),
                                     static_cast<uint32_t>(rng()),
                                     static_cast<uint32_t>(rng()),
                                     static_cast<uint32_t>(rng())};
        for (uint32_t prefix : prefixes) {
          const uint32_t base = (prefix & prefix_mask) << d;
          const uint32_t half = 1u << (d - 1);
          for (uint32_t low : {half - 1, half, half + 1, 0u, (1u << d) - 1})
            mantissas.push_back((base | (low & ((1u << d) - 1))) & 0x7FFFFF);
        }
      }
      while (mantissas.size() < kPerExponent) mantissas.push_back(static_cast<uint32_t>(rng()) & 0x7FFFFF);
      for (uint32_t m : mantissas) inputs.push_back(sign << 31 | exponent << 23 | m);
    }
  }
  return inputs;
}

bool same_result(uint32_t a, uint32_t b, const core::FpFormat& format) {
  if (a == b) return true;
  if (!format.has_nan()) return false;
  auto is_nan = [&](uint32_t code) {
    const uint32_t magnitude = code & format.magnitude_mask();
    if (format.specials == core::Specials::kNanOnly) return magnitude == format.magnitude_mask();
    return (magnitude >> format.man_bits) == format.exp_field_max() && (magnitude & format.man_mask()) != 0;
  };
  return is_nan(a) && is_nan(b);
}

CheckResult check_encode(const core::FpFormat& format, const Reference* reference, const std::vector<uint32_t>& inputs,
                         const EncoderFactory& encoder) {
  const auto start = std::chrono::steady_clock::now();
  std::optional<FormatOracle> oracle;
  if (!reference) oracle.emplace(format);
  std::vector<uint32_t> got(inputs.size());
  encoder()->encode(inputs.data(), got.data(), inputs.size());
  Tally tally;
  for (size_t i = 0; i < inputs.size(); ++i) {
    const uint32_t expected = reference ? reference->encode(inputs[i]) : oracle->encode(inputs[i]);
    if (!same_result(got[i], expected, format)) tally.add(inputs[i], got[i], expected);
  }
  return {core::format_name(format), reference_name(reference), "encode",      inputs.size(),
          tally.mismatches,          seconds_since(start),      tally.examples};
}

CheckResult check_encode_exhaustive(const core::FpFormat& format, const Reference* reference,
                                    const EncoderFactory& encoder, int threads,
                                    const std::function<void(uint64_t)>& progress) {
  ExhaustiveTarget target;
  target.key = core::format_name(format);
  target.format = format;
  target.expected = reference ? reference_encoder(*reference) : oracle_encoder(format);
  std::vector<ExhaustiveTarget> targets = {std::move(target)};
  ExhaustiveSettings settings;
  settings.threads = threads;
  if (progress) settings.progress = [&](const Progress& p) { progress(p.pairs_done * kExhaustiveChunk); };
  const RunSummary summary = run_exhaustive({single_output_group(encoder)}, targets, settings);
  ExhaustiveTarget& t = targets.front();
  std::sort(t.examples.begin(), t.examples.end(),
            [](const Mismatch& a, const Mismatch& b) { return a.input < b.input; });
  return {core::format_name(format),
          reference_name(reference),
          "encode",
          t.inputs,
          t.mismatches,
          summary.wall_seconds,
          t.examples};
}

CheckResult check_decode(const core::FpFormat& format, const Reference* reference) {
  const auto start = std::chrono::steady_clock::now();
  const uint64_t codes = uint64_t{1} << format.width();
  const FormatOracle oracle_decoder(core::FpFormat{format.exp_bits, format.man_bits, format.specials});
  Tally tally;
  for (uint64_t c = 0; c < codes; ++c) {
    const uint32_t code = static_cast<uint32_t>(c);
    const uint32_t got = core::fpn_to_fp32(code, format);
    float got_value;
    std::memcpy(&got_value, &got, 4);
    bool ok;
    uint32_t expected_bits;
    if (reference) {
      expected_bits = reference->decode(code);
      float e;
      std::memcpy(&e, &expected_bits, 4);
      ok = got == expected_bits || (std::isnan(e) && std::isnan(got_value));
    } else {
      const double expected = oracle_decoder.decode(code);
      const float expected_f = static_cast<float>(expected);
      std::memcpy(&expected_bits, &expected_f, 4);
      // Exact means: same value, same sign of zero, NaN for NaN; and the double is an FP32 value.
      ok = std::isnan(expected)
               ? std::isnan(got_value)
               : (static_cast<double>(got_value) == expected && std::signbit(got_value) == std::signbit(expected) &&
                  static_cast<double>(expected_f) == expected);
    }
    if (!ok) tally.add(code, got, expected_bits);
  }
  return {core::format_name(format), reference_name(reference), "decode",      codes,
          tally.mismatches,          seconds_since(start),      tally.examples};
}

std::vector<VerifiedFormat> formats_to_verify() {
  std::vector<VerifiedFormat> out;
  auto add = [&](std::string name, const core::FpFormat& f) {
    for (VerifiedFormat& v : out)
      if (v.format == f) {
        v.label += " = " + name;
        return;
      }
    out.push_back({std::move(name), f});
  };
  for (const core::NamedFormat& n : core::kPresets) add(std::string(n.name), n.format);
  for (const core::NamedFormat& n : core::kCatalog) add(std::string(n.name), n.format);
  for (const char* variant : {"e4m3fn:nosat", "e5m2:nosat", "e2m3fn:rtz", "e3m2fn:rtz", "e2m1fn:rtz"})
    add(variant, core::parse_format(variant));
  return out;
}

}  // namespace vapr::verify
