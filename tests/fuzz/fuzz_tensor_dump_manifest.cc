// Fuzzes the tensor-dump manifest reader (schema vapr.tensor-dump/1, vapr/planner/motion/tensor_dump.h)
// as `vapr rtl-replay` reads it: any text is a manifest whose files are plain names in the dump's
// folder and whose value count is positive, or a vapr::ConfigError.
#include <cstdint>
#include <string_view>

#include "vapr/planner/motion/tensor_dump.h"
#include "vapr/core/document.h"
#include "vapr/core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const auto m = vapr::planner::motion::parse_tensor_dump_manifest(vapr::parse_json(text, "fuzz.json"), "fuzz.json");
    if (m.values == 0 || m.formats.empty() || m.inputs.empty() || m.inputs.find('/') != std::string::npos)
      __builtin_trap();
    for (const auto& f : m.formats)
      if (f.file.empty() || f.file.find('/') != std::string::npos || f.file == "..") __builtin_trap();
  } catch (const vapr::ConfigError&) {}
  return 0;
}
