// The block converters (OCP MX, NVFP4) clocked by SystemC (sim/block_timing.h): every block
// checked against vapr::core, the latency the unit's pipeline registers, a block a cycle when
// the sink keeps up and half that when it takes a result every other cycle; bad requests named.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/support/config_error.h"
#include "vapr/rtl/models.h"
#include "vapr/sim/block_timing.h"

namespace vapr::sim {
namespace {

TEST(BlockTiming, EveryUnitMatchesCoreAtOneBlockACycleWithItsRegistersAsLatency) {
  const std::vector<std::string> formats = block_unit_formats();
  ASSERT_EQ(formats.size(), rtl::BlockModel::units().size() + 1);
  EXPECT_EQ(formats.back(), "nvfp4");
  for (size_t u = 0; u + 1 < formats.size(); ++u) {
    const BlockUnitTiming t = measure_block_unit(formats[u], 256, false);
    EXPECT_EQ(t.mismatches, 0u) << formats[u];
    EXPECT_EQ(t.values_checked, 256u * (2 * 32 + 1)) << formats[u];
    EXPECT_EQ(t.quant.pipe_regs, rtl::BlockModel::units()[u].quant_regs);
    EXPECT_EQ(t.quant.latency_min, t.quant.pipe_regs) << formats[u];
    EXPECT_EQ(t.quant.latency_max, t.quant.pipe_regs) << formats[u];
    EXPECT_EQ(t.dequant.latency_max, rtl::BlockModel::units()[u].dequant_regs) << formats[u];
    EXPECT_DOUBLE_EQ(t.quant.values_per_cycle, 32.0) << formats[u];
    EXPECT_DOUBLE_EQ(t.dequant.values_per_cycle, 32.0) << formats[u];
    EXPECT_EQ(t.quant.stall_cycles, 0u);
  }
  const BlockUnitTiming nv = measure_block_unit("nvfp4", 256, false);
  EXPECT_EQ(nv.block_size, 16);
  EXPECT_EQ(nv.mismatches, 0u);
  EXPECT_EQ(nv.values_checked, 256u * (2 * 16 + 1));
  EXPECT_EQ(nv.quant.latency_max, rtl::Nvfp4Model::kLatency);
  EXPECT_EQ(nv.dequant.latency_max, rtl::Nvfp4Model::kLatency);
  EXPECT_DOUBLE_EQ(nv.quant.values_per_cycle, 16.0);
  EXPECT_DOUBLE_EQ(nv.dequant.values_per_cycle, 16.0);
}

TEST(BlockTiming, ASinkReadyEveryOtherCycleHalvesTheRateAndLosesNothing) {
  const BlockUnitTiming t = measure_block_unit("mxfp4", 256, true);
  EXPECT_EQ(t.mismatches, 0u);
  EXPECT_NEAR(t.quant.values_per_cycle, 16.0, 0.2);
  EXPECT_NEAR(t.dequant.values_per_cycle, 16.0, 0.2);
  EXPECT_GT(t.quant.stall_cycles, 200u);  // blocks waited at the input
  EXPECT_GE(t.quant.latency_max, t.quant.pipe_regs);
}

TEST(BlockTiming, BadRequestsAreNamed) {
  EXPECT_EQ(test::config_error_of([] { measure_block_unit("mxfp9", 1, false); }),
            "sim --block 'mxfp9': the block units are mxfp8e4m3, mxfp8e5m2, mxfp6e2m3, mxfp6e3m2, mxfp4, nvfp4");
  EXPECT_EQ(test::config_error_of([] { measure_block_unit("mxfp4", 0, false); }),
            "sim --blocks 0: expected 1..1048576");
}

TEST(BlockTiming, JsonCarriesEveryRunWithItsProvenance) {
  const std::vector<BlockUnitTiming> runs = {measure_block_unit("mxfp6e3m2", 16, false)};
  const nlohmann::json j = nlohmann::json::parse(block_timing_json(runs, "vapr sim --block mxfp6e3m2"));
  EXPECT_EQ(j["schema"], kBlockTimingSchema);
  ASSERT_EQ(j["runs"].size(), 1u);
  EXPECT_EQ(j["runs"][0]["format"], "mxfp6e3m2");
  EXPECT_EQ(j["runs"][0]["quant"]["cycles"].get<uint64_t>(), 16u + runs[0].quant.latency_max);
  EXPECT_EQ(j["provenance"]["command"], "vapr sim --block mxfp6e3m2");
  EXPECT_EQ(j["runs"][0]["block_size"], 32);
  EXPECT_NE(block_timing_markdown(runs, "c").find("| mxfp6e3m2 | 32 | 16 | no |"), std::string::npos);
}

}  // namespace
}  // namespace vapr::sim
