// The message of the vapr::ConfigError a call throws, or "(no error)": lets a test compare the
// whole message an error path gives (the style guide: every error path tests its message).
#pragma once

#include <string>

#include "vapr/core/error.h"

namespace vapr::test {

template <class Call>
std::string config_error_of(Call&& call) {
  try {
    call();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace vapr::test
