// Device profiles: every shipped file loads and carries the published facts; every malformed
// file is rejected with a message that names the file, the line and the key.
#include "vapr/gpu_model/device_profile.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "vapr/core/error.h"

namespace vapr::gpu_model {
namespace {

TEST(DeviceProfile, EveryShippedProfileLoads) {
  const auto names = shipped_device_names();
  ASSERT_EQ(names.size(), 5u);
  for (const std::string& name : names) {
    const DeviceProfile p = find_device_profile(name);
    EXPECT_EQ(p.name, name);
    EXPECT_GT(p.dram_bytes_per_sm_cycle(), 0.0);
  }
}

TEST(DeviceProfile, PublishedFacts) {
  const DeviceProfile h100 = find_device_profile("h100_sxm5_80gb");
  EXPECT_EQ(h100.sms.value, 132);
  EXPECT_EQ(h100.l2_bytes(), 50.0 * 1024 * 1024);
  EXPECT_EQ(h100.dram_bandwidth_gbps.value, 3350);
  ASSERT_TRUE(h100.measured_copy_bandwidth_gbps.has_value());
  EXPECT_EQ(h100.measured_copy_bandwidth_gbps->value, 3030);
  // 3.35e12 B/s / (1.98e9 cycles/s * 132 SMs)
  EXPECT_NEAR(h100.dram_bytes_per_sm_cycle(), 3.35e12 / (1.98e9 * 132), 1e-9);
  EXPECT_LT(h100.dram_bytes_per_sm_cycle(true), h100.dram_bytes_per_sm_cycle(false));
  const DeviceProfile orin = find_device_profile("jetson_agx_orin_15w");
  EXPECT_EQ(orin.sms.value, 6);
  EXPECT_EQ(orin.sm_clock_mhz.value, 421);
  EXPECT_FALSE(orin.measured_copy_bandwidth_gbps.has_value());
  EXPECT_EQ(find_device_profile("rtx_2080_ti").sms.value, 68);
  // The chip facts of synth's share report: optional, absent where unpublished.
  ASSERT_TRUE(h100.die_area_mm2 && h100.die_sms && h100.board_power_w);
  EXPECT_EQ(h100.die_area_mm2->value, 814);
  EXPECT_EQ(h100.die_sms->value, 144);
  EXPECT_EQ(h100.board_power_w->value, 700);
  EXPECT_EQ(h100.process.rfind("TSMC 4N", 0), 0u);
  EXPECT_FALSE(orin.die_area_mm2.has_value());
  ASSERT_TRUE(orin.board_power_w.has_value());
  EXPECT_EQ(orin.board_power_w->value, 15);
}

class BadProfile : public ::testing::Test {
 protected:
  std::string write(const std::string& text) {
    // CTest runs every test in its own process, several at once: the pid keeps their files apart.
    const auto path = std::filesystem::temp_directory_path() /
                      ("vapr_device_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++) + ".yaml");
    std::ofstream(path) << text;
    paths_.push_back(path);
    return path.string();
  }
  void TearDown() override {
    for (const auto& p : paths_) std::filesystem::remove(p);
  }
  std::string good() {
    std::ifstream in(shipped_devices_dir() / "rtx_2080_ti.yaml");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  std::string replace(std::string text, const std::string& from, const std::string& to) {
    const auto pos = text.find(from);
    EXPECT_NE(pos, std::string::npos) << from;
    return text.replace(pos, from.size(), to);
  }
  void expect_error(const std::string& text, const std::string& needle) {
    const std::string path = write(text);
    try {
      load_device_profile(path);
      ADD_FAILURE() << "accepted: " << needle;
    } catch (const ConfigError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path), std::string::npos) << msg;
      EXPECT_NE(msg.find(needle), std::string::npos) << msg;
    }
  }
  int counter_ = 0;
  std::vector<std::filesystem::path> paths_;
};

TEST_F(BadProfile, UnknownKey) {
  expect_error(good() + "l3_size_mib: {value: 1, source: x}\n", ":21: key 'l3_size_mib': unknown key");
}
TEST_F(BadProfile, UnknownSubKey) {
  expect_error(replace(good(), "sms: {value: 68,", "sms: {unit: SM, value: 68,"), "key 'sms.unit': unknown key");
}
TEST_F(BadProfile, MissingField) {
  std::string text = good();
  const auto pos = text.find("sm_clock_mhz:");
  text.erase(pos, text.find('\n', pos) - pos + 1);
  expect_error(text, "key 'sm_clock_mhz': missing");
}
TEST_F(BadProfile, MissingSource) {
  expect_error(replace(good(), "sms: {value: 68, source: \"Turing architecture whitepaper: RTX 2080 Ti, 68 SMs\"}",
                       "sms: {value: 68}"),
               "key 'sms.source': missing");
}
TEST_F(BadProfile, NonPositiveAndNonFinite) {
  expect_error(replace(good(), "{value: 68,", "{value: 0,"),
               ":5: key 'sms.value': 0 is not a finite whole number in [1, 1024]");
  expect_error(replace(good(), "{value: 68,", "{value: -3,"), "key 'sms.value': -3 is not");
  expect_error(replace(good(), "{value: 68,", "{value: .inf,"), "key 'sms.value': .inf is not");
  expect_error(replace(good(), "{value: 68,", "{value: .nan,"), "key 'sms.value': .nan is not");
  expect_error(replace(good(), "{value: 68,", "{value: many,"), "key 'sms.value': 'many' is not a number");
}
// Values that once loaded and gave "inf ms" or a simulation that never ended.
TEST_F(BadProfile, ImplausibleValues) {
  expect_error(replace(good(), "{value: 68,", "{value: 0.5,"),
               "key 'sms.value': 0.5 is not a finite whole number in [1, 1024]");
  const std::string text = good();
  const size_t clock = text.find("sm_clock_mhz: {value: ");
  ASSERT_NE(clock, std::string::npos);
  const size_t start = clock + std::string("sm_clock_mhz: {value: ").size();
  expect_error(text.substr(0, start) + "1e-300" + text.substr(text.find(',', start)),
               "key 'sm_clock_mhz.value': 1e-300 is not a finite number in [50, 10000]");
}
TEST_F(BadProfile, ChipFacts) {
  expect_error(replace(good(), "die_sms: {value: 72,", "die_sms: {value: 64,"),
               "key 'die_sms': 64 is fewer than the 68 SMs in use (sms)");
  expect_error(replace(good(), "board_power_w: {value: 250,", "board_power_w: {value: .nan,"),
               "key 'board_power_w.value': .nan is not");
  expect_error(replace(good(), "die_area_mm2: {value: 754,", "die_area_mm2: {value: 0,"),
               "key 'die_area_mm2.value': 0 is not");
}
TEST_F(BadProfile, DuplicateKey) {
  expect_error(good() + "sms: {value: 68, source: \"again\"}\n", "key 'sms' appears twice in one mapping");
}
TEST_F(BadProfile, Folder) {
  try {
    load_device_profile(std::filesystem::temp_directory_path());
    ADD_FAILURE() << "a folder was accepted as a device profile";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("is a folder, expected a file"), std::string::npos) << e.what();
  }
}
TEST_F(BadProfile, WrongSchema) {
  expect_error(replace(good(), "vapr.device/1", "vapr.device/2"), ":2: key 'schema': 'vapr.device/2'");
}
TEST_F(BadProfile, MalformedYaml) { expect_error(good() + "sms: [1,\n", "malformed YAML"); }
TEST(DeviceProfileLookup, UnknownName) {
  try {
    find_device_profile("a100");
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("device 'a100': no such profile (shipped: h100_sxm5_80gb"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace vapr::gpu_model
