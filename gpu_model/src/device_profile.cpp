// Device profile loader (schema vapr.device/1): YAML -> DeviceProfile, with every error
// naming the file, the line and the key, so a typo in a profile never yields a silent default.
#include "vapr/gpu_model/device_profile.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "vapr/core/document.h"
#include "vapr/core/error.h"

namespace vapr::gpu_model {
namespace {

// Each fact with the range a real GPU can have (wide: from a 1-SM embedded part to well past
// today's largest), so that a typo (sms: 0.5, a clock of 1e-300) is an error naming the key,
// never an "inf ms" prediction or a simulation that does not end.
struct FactField {
  std::string_view key;
  DeviceFact DeviceProfile::*member;
  double lo, hi;
  bool whole;  ///< a count: must be a whole number
};

// GB/s, for the published DRAM bandwidth and the optional measured copy bandwidth alike.
constexpr double kBandwidthLo = 1, kBandwidthHi = 100000;

constexpr FactField kRequired[] = {
    {"sms", &DeviceProfile::sms, 1, 1024, true},
    {"sm_clock_mhz", &DeviceProfile::sm_clock_mhz, 50, 10000, false},
    {"memory_clock_mhz", &DeviceProfile::memory_clock_mhz, 50, 100000, false},
    {"l2_size_mib", &DeviceProfile::l2_size_mib, 0.0625, 4096, false},
    {"dram_bandwidth_gbps", &DeviceProfile::dram_bandwidth_gbps, kBandwidthLo, kBandwidthHi, false},
    {"lsu_lanes_per_sm", &DeviceProfile::lsu_lanes_per_sm, 1, 1024, true},
    {"warp_schedulers_per_sm", &DeviceProfile::warp_schedulers_per_sm, 1, 64, true},
    {"max_warps_per_sm", &DeviceProfile::max_warps_per_sm, 1, 256, true},
    {"l2_bytes_per_cycle_per_sm", &DeviceProfile::l2_bytes_per_cycle_per_sm, 1, 4096, false},
    {"l2_hit_latency_cycles", &DeviceProfile::l2_hit_latency_cycles, 1, 100000, false},
    {"dram_latency_ns", &DeviceProfile::dram_latency_ns, 1, 100000, false},
};
struct OptionalFactField {
  std::string_view key;
  std::optional<DeviceFact> DeviceProfile::*member;
  double lo, hi;
  bool whole;
};
constexpr OptionalFactField kOptional[] = {
    {"measured_copy_bandwidth_gbps", &DeviceProfile::measured_copy_bandwidth_gbps, kBandwidthLo, kBandwidthHi, false},
    {"die_area_mm2", &DeviceProfile::die_area_mm2, 1, 10000, false},
    {"die_sms", &DeviceProfile::die_sms, 1, 1024, true},
    {"board_power_w", &DeviceProfile::board_power_w, 0.1, 10000, false},
};

[[noreturn]] void fail(const std::string& file, const YAML::Node& node, std::string_view key, const std::string& what) {
  const int line = node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
  throw ConfigError(fmt::format("{}:{}: key '{}': {}", file, line, key, what));
}

std::string read_string(const std::string& file, const YAML::Node& root, std::string_view key) {
  const YAML::Node node = root[std::string(key)];
  if (!node) fail(file, root, key, "missing (expected a string)");
  if (!node.IsScalar()) fail(file, node, key, "expected a string");
  return node.as<std::string>();
}

DeviceFact read_fact(const std::string& file, const YAML::Node& node, std::string_view key, double lo, double hi,
                     bool whole) {
  if (!node.IsMap()) fail(file, node, key, "expected a mapping {value: <positive number>, source: <text>}");
  for (const auto& item : node) {
    const std::string sub = item.first.as<std::string>();
    if (sub != "value" && sub != "source")
      fail(file, item.first, fmt::format("{}.{}", key, sub), "unknown key (expected value, source)");
  }
  const YAML::Node value = node["value"];
  const YAML::Node source = node["source"];
  if (!value) fail(file, node, fmt::format("{}.value", key), "missing");
  if (!source) fail(file, node, fmt::format("{}.source", key), "missing (every number needs one)");
  DeviceFact fact;
  try {
    fact.value = value.as<double>();
  } catch (const YAML::Exception&) {
    fail(file, value, fmt::format("{}.value", key),
         fmt::format("'{}' is not a number", value.IsScalar() ? value.Scalar() : "<non-scalar>"));
  }
  if (!std::isfinite(fact.value) || fact.value < lo || fact.value > hi ||
      (whole && fact.value != std::floor(fact.value)))
    fail(file, value, fmt::format("{}.value", key),
         fmt::format("{} is not a finite {} in [{}, {}]", value.Scalar(), whole ? "whole number" : "number", lo, hi));
  if (!source.IsScalar() || source.Scalar().empty())
    fail(file, source, fmt::format("{}.source", key), "expected a non-empty string");
  fact.source = source.Scalar();
  return fact;
}

}  // namespace

double DeviceProfile::dram_bytes_per_sm_cycle(bool measured) const {
  const double gbps =
      measured && measured_copy_bandwidth_gbps ? measured_copy_bandwidth_gbps->value : dram_bandwidth_gbps.value;
  return gbps * 1e9 / (sm_clock_mhz.value * 1e6 * sms.value);
}

DeviceProfile load_device_profile(const std::filesystem::path& path) {
  return parse_device_profile(vapr::read_text_file(path), path.string());
}

DeviceProfile parse_device_profile(std::string_view text, std::string_view source) {
  const std::string file(source);
  const YAML::Node root = vapr::parse_yaml(text, source);
  if (!root.IsMap()) throw ConfigError(fmt::format("{}:1: expected a mapping of device facts", file));

  std::set<std::string, std::less<>> known = {"schema", "name", "description", "process"};
  for (const FactField& f : kRequired) known.insert(std::string(f.key));
  for (const OptionalFactField& f : kOptional) known.insert(std::string(f.key));
  for (const auto& item : root) {
    const std::string key = item.first.as<std::string>();
    if (!known.count(key)) fail(file, item.first, key, "unknown key");
  }
  const std::string schema = read_string(file, root, "schema");
  if (schema != kDeviceSchema)
    fail(file, root["schema"], "schema", fmt::format("'{}' (expected '{}')", schema, kDeviceSchema));

  DeviceProfile profile;
  profile.file = file;
  profile.name = read_string(file, root, "name");
  profile.description = root["description"] ? read_string(file, root, "description") : profile.name;
  for (const FactField& f : kRequired) {
    const YAML::Node node = root[std::string(f.key)];
    if (!node) fail(file, root, f.key, "missing");
    profile.*f.member = read_fact(file, node, f.key, f.lo, f.hi, f.whole);
  }
  for (const OptionalFactField& f : kOptional)
    if (const YAML::Node node = root[std::string(f.key)])
      profile.*f.member = read_fact(file, node, f.key, f.lo, f.hi, f.whole);
  if (root["process"]) profile.process = read_string(file, root, "process");
  if (profile.die_sms && profile.die_sms->value < profile.sms.value)
    fail(file, root["die_sms"], "die_sms",
         fmt::format("{} is fewer than the {} SMs in use (sms)", profile.die_sms->value, profile.sms.value));
  return profile;
}

std::filesystem::path shipped_devices_dir() { return VAPR_DEVICES_DIR; }

std::vector<std::string> shipped_device_names() {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(shipped_devices_dir()))
    if (entry.path().extension() == ".yaml") names.push_back(entry.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

DeviceProfile find_device_profile(std::string_view name_or_path) {
  const std::filesystem::path shipped = shipped_devices_dir() / (std::string(name_or_path) + ".yaml");
  if (std::filesystem::exists(shipped)) return load_device_profile(shipped);
  if (std::filesystem::exists(std::filesystem::path(name_or_path)))
    return load_device_profile(std::filesystem::path(name_or_path));
  std::string names;
  for (const std::string& n : shipped_device_names()) names += (names.empty() ? "" : ", ") + n;
  throw ConfigError(fmt::format("device '{}': no such profile (shipped: {}; or a YAML path)", name_or_path, names));
}

}  // namespace vapr::gpu_model
