// Fuzzes the search state reader (schema vapr.search-state/1, vapr/planner/search/evaluator.h)
// through a file, as `vapr search --state` reads it: any bytes load as a state whose every
// evaluation is consistent (successes within problems, finite times), or a vapr::ConfigError.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "vapr/planner/search/evaluator.h"
#include "vapr/core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("vapr_fuzz_search_state_" + std::to_string(getpid()) + ".json");
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    // The seeds' settings: a state made with other settings is refused, also a case worth fuzzing.
    const vapr::planner::search::EvaluationCache cache(path, nlohmann::json{{"problems", 1}});
    const vapr::planner::search::Genome fp32 = vapr::planner::search::fp32_genome();
    if (const auto* e = cache.find("box_panda", fp32))
      if (e->successes < 0 || e->successes > e->problems || !std::isfinite(e->seconds)) __builtin_trap();
  } catch (const vapr::ConfigError&) {}
  return 0;
}
