// Fuzzes the MotionBenchMaker problem-set reader (mb_set.json schema, vapr/planner/world.h): any
// text is a list of problems or a vapr::ConfigError.
#include <cstdint>
#include <string_view>

#include "vapr/planner/world.h"
#include "vapr/core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    (void)vapr::planner::parse_mbm(text, "fuzz.json");
  } catch (const vapr::ConfigError&) {}
  return 0;
}
