// Fuzzes the precision-configuration parsers (YAML and JSON): any text is either a valid
// configuration or a vapr::ConfigError; crashes, other exceptions and leaks are bugs.
#include <cstdint>
#include <string_view>

#include "vapr/core/error.h"
#include "vapr/core/precision_config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  // The first byte picks the syntax ('J': JSON, anything else: YAML), the rest is the text.
  const auto syntax = data[0] == 'J' ? vapr::core::ConfigSyntax::kJson : vapr::core::ConfigSyntax::kYaml;
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    const vapr::core::PrecisionConfig c = vapr::core::parse_precision_config(text, syntax, "fuzz");
    for (const auto& f : c.formats)
      if (!f.is_valid()) __builtin_trap();
  } catch (const vapr::ConfigError&) {}
  return 0;
}
