// A count of the codes a converter under test got wrong, with the first few described, for
// the RTL-against-core tests (gtest prints `examples` beside the failing count).
#pragma once

#include <fmt/format.h>

#include <cstdint>
#include <string>

namespace vapr::test {

struct MismatchTally {
  uint64_t mismatches = 0;
  std::string examples;
  void add(uint32_t in, uint32_t got, uint32_t want) {
    if (++mismatches <= 4) examples += fmt::format(" [in {:08x} got {:x} want {:x}]", in, got, want);
  }
};

}  // namespace vapr::test
