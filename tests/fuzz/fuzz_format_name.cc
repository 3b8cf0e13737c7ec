// Fuzzes parse_format(): any text either parses to a valid format whose canonical name parses
// back to the same format, or raises vapr::ConfigError. Anything else is a bug.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "vapr/core/error.h"
#include "vapr/core/format_name.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const vapr::core::FpFormat f = vapr::core::parse_format(text);
    if (!f.is_valid()) std::abort();
    if (!(vapr::core::parse_format(vapr::core::format_name(f)) == f)) std::abort();
  } catch (const vapr::ConfigError&) {}
  return 0;
}
