// Fuzzes the kernel-trace reader (schema vapr.trace/1, core/trace.h): any text is a trace or a
// vapr::Error (TraceError, or ConfigError from the document reader); a parsed trace must fold
// and export without failing. Crashes, other exceptions and leaks are bugs.
#include <cstdint>
#include <string_view>

#include "vapr/core/error.h"
#include "vapr/core/trace.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const vapr::core::Trace t = vapr::core::parse_trace(text, "fuzz");
    const vapr::core::Trace folded = vapr::core::fold_repeats(t);
    if (folded.invocations.size() > t.invocations.size()) __builtin_trap();
    (void)vapr::core::trace_to_json(t);
  } catch (const vapr::Error&) {}
  return 0;
}
