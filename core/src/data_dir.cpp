#include "vapr/core/data_dir.h"

#include <cstdlib>

#ifndef VAPR_DEFAULT_DATA_DIR
#define VAPR_DEFAULT_DATA_DIR "data"
#endif

namespace vapr {

std::filesystem::path data_dir() {
  if (const char* env = std::getenv("VAPR_DATA_DIR"); env != nullptr && *env != '\0') return env;
  return VAPR_DEFAULT_DATA_DIR;
}

}  // namespace vapr
