// Uses the installed library: a name, an encode, a decode and packing. Prints one line and
// exits non-zero when a result is not the known one.
#include <cstdio>
#include <vector>

#include "vapr/core/convert.h"
#include "vapr/core/format_name.h"
#include "vapr/core/pack.h"

int main() {
  const vapr::core::FpFormat f = vapr::core::parse_format("e4m3fn");
  const uint32_t code = vapr::core::encode(1.0f, f);  // 1.0 is 0x38 in OCP E4M3
  const float back = vapr::core::decode(code, f);
  std::vector<uint32_t> codes = {code, code, code, code}, words(1);
  vapr::core::pack_codes(codes.data(), codes.size(), f, words.data());
  std::printf("e4m3fn(1.0) = 0x%02x -> %g, packed 0x%08x\n", code, back, words[0]);
  return code == 0x38u && back == 1.0f && words[0] == 0x38383838u ? 0 : 1;
}
