// Fuzzes the converter-timing reader (schema vapr.converter-timing/1, JSON): any text is a
// timing table or a vapr::ConfigError.
#include <cstdint>
#include <string_view>

#include "vapr/core/error.h"
#include "vapr/gpu_model/converter_timing.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    (void)vapr::gpu_model::parse_converter_timing(text, "fuzz.json");
  } catch (const vapr::ConfigError&) {}
  return 0;
}
