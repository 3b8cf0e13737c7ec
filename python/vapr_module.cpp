// The format library in Python (module `vapr`): encode, decode, quantize, dequantize, pack and
// unpack on NumPy arrays, for every format name the CLI accepts (core/format_name.h), with the
// library's own code, so results are bit-exact with `vapr convert` and the C++ API.
//
// Codes come back in the narrowest unsigned dtype that holds the format (uint8 up to 8 bits,
// uint16 up to 16, else uint32), so an 8-bit code array views as an ml_dtypes array
// (`codes.view(ml_dtypes.float8_e4m3fn)`); decode accepts any 1-, 2- or 4-byte array that is not
// a float array (unsigned codes, ml_dtypes arrays). Stochastic rounding takes its random words
// from a uint32 array of the input's size; nothing random happens inside.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <optional>
#include <utility>
#include <string>
#include <vector>

#include "vapr/core/catalog.h"
#include "vapr/core/convert.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/core/pack.h"
#include "vapr/verify/checks.h"

namespace py = pybind11;
using vapr::core::FpFormat;

namespace {

FpFormat format_of(const std::string& name, const std::string& rounding) {
  try {
    return vapr::core::parse_format(rounding.empty() ? name : name + ":" + rounding);
  } catch (const vapr::Error& e) {
    throw py::value_error(e.what());
  }
}

// A C-contiguous array with strides from sizeof(T): pybind11 2.10 takes the item size from the
// dtype descriptor, whose layout NumPy 2 changed (its count constructor then gives stride 0).
template <class T>
py::array_t<T> new_array(const std::vector<py::ssize_t>& shape) {
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t step = sizeof(T);
  for (size_t i = shape.size(); i-- > 0;) {
    strides[i] = step;
    step *= shape[i];
  }
  return py::array_t<T>(shape, strides);
}

using Floats = py::array_t<float, py::array::c_style | py::array::forcecast>;
using Words = py::array_t<uint32_t, py::array::c_style | py::array::forcecast>;

// An array of `count` codes of `format` in its narrowest unsigned dtype, shaped like `shape`.
py::array code_array(const std::vector<py::ssize_t>& shape, const FpFormat& format,
                     const std::vector<uint32_t>& codes) {
  auto fill = [&](auto tag) {
    using T = decltype(tag);
    py::array_t<T> out = new_array<T>(shape);
    T* p = out.mutable_data();
    for (size_t i = 0; i < codes.size(); ++i) p[i] = static_cast<T>(codes[i]);
    return py::array(out);
  };
  if (format.width() <= 8) return fill(uint8_t{});
  if (format.width() <= 16) return fill(uint16_t{});
  return fill(uint32_t{});
}

std::vector<py::ssize_t> shape_of(const py::array& a) { return {a.shape(), a.shape() + a.ndim()}; }

// Calls body(get) where get() returns the format: a compile-time constant when the format is a
// preset or a catalog format (the compiler folds its fields into the conversion, which runs
// several times faster), else the runtime value.
template <FpFormat F>
struct Fixed {
  constexpr FpFormat operator()() const { return F; }
};

template <size_t I = 0, class Body>
void with_format(const FpFormat& format, Body&& body) {
  constexpr size_t kPresets = vapr::core::kPresets.size(), kAll = kPresets + vapr::core::kCatalog.size();
  if constexpr (I == kAll) {
    body([format] { return format; });
  } else {
    constexpr FpFormat known =
        I < kPresets ? vapr::core::kPresets[I].format : vapr::core::kCatalog[I - kPresets].format;
    if (format == known)
      body(Fixed<known>{});
    else
      with_format<I + 1>(format, std::forward<Body>(body));
  }
}

void check_random(const FpFormat& format, const std::optional<Words>& random, size_t n) {
  if (format.rounding == vapr::core::Rounding::kStochastic) {
    if (!random) throw py::value_error("stochastic rounding needs random= (a uint32 array, one word per value)");
    if (static_cast<size_t>(random->size()) != n)
      throw py::value_error("random= has " + std::to_string(random->size()) + " words for " + std::to_string(n) +
                            " values");
  } else if (random) {
    throw py::value_error("random= is only used with rounding=\"sr\"");
  }
}

std::vector<uint32_t> encode_values(const Floats& x, const FpFormat& format, const std::optional<Words>& random) {
  const size_t n = static_cast<size_t>(x.size());
  check_random(format, random, n);
  const float* v = x.data();
  const uint32_t* r = random ? random->data() : nullptr;
  std::vector<uint32_t> codes(n);
  py::gil_scoped_release release;
  with_format(format, [&](auto get) {
    for (size_t i = 0; i < n; ++i) codes[i] = vapr::core::encode(v[i], get(), r ? r[i] : 0u);
  });
  return codes;
}

// Round to nearest even of a value inside the format's normal range, by integer arithmetic on
// its FP32 bits (a mantissa that rounds up carries into the exponent, as it should); nullopt for
// every other value (zero, subnormal, overflow, Inf, NaN, or a result past the largest finite
// value), which takes the library's path. Same results, checked by the module test on the
// boundary set; several times faster, since most values are normal.
struct NormalRange {
  uint32_t min_normal = 0, max_finite = 0;  ///< FP32 magnitude bits
  int shift = 0;                            ///< mantissa bits dropped
  bool saturates = false;                   ///< finite values past the range become +-max_finite
  explicit NormalRange(const FpFormat& f)
      : min_normal(vapr::core::fpn_to_fp32(1u << f.man_bits, f)),
        max_finite(vapr::core::fpn_to_fp32(f.max_finite_magnitude(), f)),
        shift(23 - f.man_bits),
        saturates(f.overflow == vapr::core::Overflow::kSaturate) {}
};

inline float quantize_rne(float v, const FpFormat& f, const NormalRange& range) {
  uint32_t bits;
  std::memcpy(&bits, &v, 4);
  const uint32_t magnitude = bits & 0x7FFFFFFFu;
  uint32_t out = 0;
  if (magnitude >= range.min_normal && magnitude <= range.max_finite) {
    const uint32_t half = (1u << (range.shift - 1)) - 1u + ((magnitude >> range.shift) & 1u);
    out = (magnitude + half) & ~((1u << range.shift) - 1u);
    if (out > range.max_finite) return vapr::core::round_trip(v, f);
  } else if (range.saturates && magnitude > range.max_finite && magnitude < 0x7F800000u) {
    out = range.max_finite;  // saturation: every finite value past the largest rounds to it
  } else {
    return vapr::core::round_trip(v, f);
  }
  out |= bits & 0x80000000u;
  float r;
  std::memcpy(&r, &out, 4);
  return r;
}

// Encode and decode in one pass (quantize).
py::array_t<float> quantize_values(const Floats& x, const FpFormat& format, const std::optional<Words>& random) {
  const size_t n = static_cast<size_t>(x.size());
  check_random(format, random, n);
  py::array_t<float> out = new_array<float>(shape_of(x));
  const float* v = x.data();
  const uint32_t* r = random ? random->data() : nullptr;
  float* o = out.mutable_data();
  py::gil_scoped_release release;
  const bool fast = format.rounding == vapr::core::Rounding::kNearestEven && format.man_bits < 23 &&
                    format.man_bits > 0 && format.exp_bits >= 2;  // E1: its only exponent field is the subnormal one
  with_format(format, [&](auto get) {
    if (fast) {
      const NormalRange range(get());
      for (size_t i = 0; i < n; ++i) o[i] = quantize_rne(v[i], get(), range);
    } else {
      for (size_t i = 0; i < n; ++i) o[i] = vapr::core::round_trip(v[i], get(), r ? r[i] : 0u);
    }
  });
  return out;
}

// Codes from any 1-, 2- or 4-byte non-float array (unsigned codes or an ml_dtypes array).
std::vector<uint32_t> codes_of(const py::array& a, const FpFormat& format) {
  // The dtype through Python attributes: pybind11 2.10 reads the descriptor struct, whose layout
  // NumPy 2 changed.
  const std::string kind = a.attr("dtype").attr("kind").cast<std::string>();
  const size_t size = a.attr("itemsize").cast<size_t>();
  if (kind == "f" && size >= 4)
    throw py::type_error("decode takes codes (unsigned integers or an ml_dtypes array), not a float array");
  const py::array c = py::array::ensure(a, py::array::c_style);
  const size_t n = static_cast<size_t>(c.size());
  if (size != 1 && size != 2 && size != 4) throw py::type_error("codes must be 1, 2 or 4 bytes each");
  std::vector<uint32_t> codes(n);
  const auto* bytes = static_cast<const uint8_t*>(c.data());
  for (size_t i = 0; i < n; ++i) {
    uint32_t code = 0;
    std::memcpy(&code, bytes + i * size, size);  // little-endian hosts: the low bytes
    if (format.width() < 32 && (code >> format.width()) != 0)
      throw py::value_error("code " + std::to_string(code) + " at " + std::to_string(i) + " is wider than " +
                            vapr::core::format_name(format) + "'s " + std::to_string(format.width()) + " bits");
    codes[i] = code;
  }
  return codes;
}

py::array_t<float> decode_codes(const std::vector<uint32_t>& codes, const std::vector<py::ssize_t>& shape,
                                const FpFormat& format) {
  py::array_t<float> out = new_array<float>(shape);
  float* p = out.mutable_data();
  py::gil_scoped_release release;
  with_format(format, [&](auto get) {
    for (size_t i = 0; i < codes.size(); ++i) p[i] = vapr::core::decode(codes[i], get());
  });
  return out;
}

}  // namespace

PYBIND11_MODULE(vapr, m) {
  m.doc() = "vapr: bit-exact FP32 <-> narrow float formats (FP4..FP16 and any EkMj), as the vapr library";
  m.def(
      "formats",
      [] {
        std::vector<std::string> names;
        for (const auto& p : vapr::core::kPresets) names.emplace_back(p.name);
        for (const auto& c : vapr::core::kCatalog) names.emplace_back(c.name);
        return names;
      },
      "Preset and search-catalog format names (any EkMj[:options] name is accepted too).");
  m.def(
      "width", [](const std::string& format) { return format_of(format, "").width(); }, py::arg("format"),
      "Bits of one code of the format.");
  m.def(
      "encode",
      [](const Floats& x, const std::string& format, const std::string& rounding, std::optional<Words> random) {
        const FpFormat f = format_of(format, rounding);
        return code_array(shape_of(x), f, encode_values(x, f, random));
      },
      py::arg("x"), py::arg("format"), py::arg("rounding") = "", py::arg("random") = py::none(),
      "FP32 values -> codes (uint8/uint16/uint32 by width). rounding: rne (default), rtz or sr; sr takes random=.");
  m.def(
      "decode",
      [](const py::array& codes, const std::string& format) {
        const FpFormat f = format_of(format, "");
        return decode_codes(codes_of(codes, f), shape_of(codes), f);
      },
      py::arg("codes"), py::arg("format"), "Codes (or an ml_dtypes array) -> FP32 values, exactly.");
  m.def(
      "quantize",
      [](const Floats& x, const std::string& format, const std::string& rounding, std::optional<Words> random) {
        return quantize_values(x, format_of(format, rounding), random);
      },
      py::arg("x"), py::arg("format"), py::arg("rounding") = "", py::arg("random") = py::none(),
      "FP32 values -> the FP32 values they become when stored in the format (fake quantisation).");
  m.attr("dequantize") = m.attr("decode");
  m.def(
      "pack",
      [](const py::array& codes, const std::string& format) {
        const FpFormat f = format_of(format, "");
        const std::vector<uint32_t> c = codes_of(codes, f);
        py::array_t<uint32_t> words =
            new_array<uint32_t>({static_cast<py::ssize_t>(vapr::core::packed_word_count(c.size(), f))});
        vapr::core::pack_codes(c.data(), c.size(), f, words.mutable_data());
        return words;
      },
      py::arg("codes"), py::arg("format"),
      "Codes -> packed 32-bit words (floor(32 / width) codes a word, core/pack.h).");
  m.def(
      "unpack",
      [](const Words& words, const std::string& format, size_t count) {
        const FpFormat f = format_of(format, "");
        if (static_cast<size_t>(words.size()) < vapr::core::packed_word_count(count, f))
          throw py::value_error(std::to_string(count) + " codes need " +
                                std::to_string(vapr::core::packed_word_count(count, f)) + " words, got " +
                                std::to_string(words.size()));
        std::vector<uint32_t> codes(count);
        vapr::core::unpack_codes(words.data(), count, f, codes.data());
        return code_array({static_cast<py::ssize_t>(count)}, f, codes);
      },
      py::arg("words"), py::arg("format"), py::arg("count"), "Packed words -> `count` codes.");
  m.def(
      "boundary_inputs",
      [] {
        const std::vector<uint32_t> bits = vapr::verify::boundary_inputs();
        py::array_t<uint32_t> out = new_array<uint32_t>({static_cast<py::ssize_t>(bits.size())});
        std::memcpy(out.mutable_data(), bits.data(), bits.size() * 4);
        return out;
      },
      "The 2^22 FP32 bit patterns of the sampled verification (every rounding boundary, tie, subnormal, overflow).");
}
