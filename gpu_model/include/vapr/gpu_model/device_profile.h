// Device profiles: the published (or measured) facts of one GPU that the models need, read
// from a YAML file of schema `vapr.device/1` (gpu_model/devices/README.md documents it).
//
// Shared by sim/ (clock, bandwidth and latency of one SM's memory path) and gpu_model/ (the
// whole-GPU traffic model). Every number in a profile carries a `source:` note, so a
// prediction can always say where its inputs came from.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace vapr::gpu_model {

/// One number of a profile and where it came from.
struct DeviceFact {
  double value = 0.0;
  std::string source;
};

/// A GPU as the models see it. Units are in the field names.
struct DeviceProfile {
  std::string file;                                        ///< where it was read from
  std::string name;                                        ///< short identifier, e.g. "h100_sxm5_80gb"
  std::string description;                                 ///< human-readable name
  DeviceFact sms;                                          ///< streaming multiprocessors in use
  DeviceFact sm_clock_mhz;                                 ///< SM (graphics) clock
  DeviceFact memory_clock_mhz;                             ///< DRAM clock
  DeviceFact l2_size_mib;                                  ///< L2 capacity, MiB
  DeviceFact dram_bandwidth_gbps;                          ///< peak DRAM bandwidth, 1e9 bytes/s
  std::optional<DeviceFact> measured_copy_bandwidth_gbps;  ///< measured d2d copy, 1e9 B/s
  DeviceFact lsu_lanes_per_sm;                             ///< load/store lanes (32-bit accesses per cycle)
  DeviceFact warp_schedulers_per_sm;                       ///< instructions issued per SM cycle, at most
  DeviceFact max_warps_per_sm;                             ///< resident warps per SM
  DeviceFact l2_bytes_per_cycle_per_sm;                    ///< L2 bandwidth one SM sees, bytes per SM cycle
  DeviceFact l2_hit_latency_cycles;                        ///< L2 hit latency, SM cycles
  DeviceFact dram_latency_ns;                              ///< DRAM access latency beyond L2, ns
  // The chip, for the converter-cost share of an SM and of the die (synth's share report);
  // optional, since not every vendor publishes them (Jetson Orin's die area is not).
  std::optional<DeviceFact> die_area_mm2;   ///< the whole die as published, mm^2
  std::optional<DeviceFact> die_sms;        ///< SMs on the full die (a product may enable fewer)
  std::optional<DeviceFact> board_power_w;  ///< TDP / power limit of this product or power mode, W
  std::string process;                      ///< foundry process as published ("" = not given)

  /// L2 capacity in bytes.
  double l2_bytes() const { return l2_size_mib.value * 1024.0 * 1024.0; }
  /// DRAM bandwidth one SM gets when all SMs stream, bytes per SM cycle (`measured`: use the
  /// measured copy bandwidth when the profile has one).
  double dram_bytes_per_sm_cycle(bool measured = false) const;
  /// DRAM latency in SM cycles.
  double dram_latency_cycles() const { return dram_latency_ns.value * sm_clock_mhz.value / 1e3; }
};

/// The schema identifier this loader reads.
inline constexpr std::string_view kDeviceSchema = "vapr.device/1";

/// Reads and validates a profile; throws vapr::ConfigError naming the file, line and key
/// (unknown or missing keys, wrong schema, values that are not finite positive numbers).
DeviceProfile load_device_profile(const std::filesystem::path& file);
/// The same from text; `source` names it in errors (the file for load_device_profile).
DeviceProfile parse_device_profile(std::string_view text, std::string_view source);

/// The folder of the shipped profiles (gpu_model/devices/ of the source tree).
std::filesystem::path shipped_devices_dir();

/// Names of the shipped profiles (file stems), sorted.
std::vector<std::string> shipped_device_names();

/// `name_or_path`: a shipped profile's name or a path to a YAML file.
DeviceProfile find_device_profile(std::string_view name_or_path);

}  // namespace vapr::gpu_model
