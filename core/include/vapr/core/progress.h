// One wording for the progress lines of long commands: k of N, the time so far and a linear
// estimate of the rest, so that every command's stderr reads the same way.
#pragma once

#include <fmt/format.h>

#include <cstdint>
#include <string>

namespace vapr::core {

/// "k of N, E s, about R s left" with `unit` after N ("values", "problems"); R assumes the rest
/// goes at the rate so far and is left out until the first item is done.
inline std::string progress_text(uint64_t done, uint64_t total, double elapsed_s, const std::string& unit = "") {
  std::string text = fmt::format("{} of {}{}{}, {:.0f} s", done, total, unit.empty() ? "" : " ", unit, elapsed_s);
  if (done > 0 && total >= done)
    text +=
        fmt::format(", about {:.0f} s left", elapsed_s / static_cast<double>(done) * static_cast<double>(total - done));
  return text;
}

}  // namespace vapr::core
