// Fuzzes the device-profile reader (schema vapr.device/1, YAML): any text is a profile whose
// facts all lie in their stated ranges, or a vapr::ConfigError.
#include <cmath>
#include <cstdint>
#include <string_view>

#include "vapr/core/error.h"
#include "vapr/gpu_model/device_profile.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const vapr::gpu_model::DeviceProfile p = vapr::gpu_model::parse_device_profile(text, "fuzz.yaml");
    if (!(p.sms.value >= 1) || !std::isfinite(p.sm_clock_mhz.value) || !(p.dram_bandwidth_gbps.value > 0))
      __builtin_trap();
    if (!std::isfinite(p.dram_bytes_per_sm_cycle(true))) __builtin_trap();
  } catch (const vapr::ConfigError&) {}
  return 0;
}
