// The five tensors' precision on the CPU: fake-quant stores equal the format library bit for
// bit, native FP16/FP8 storage equals fake-quant with its format, several configurations run
// in one launch, plans reject what they cannot store, and the counter-based generator.
#include <gtest/gtest.h>

#include <algorithm>
#include <optional>
#include <random>

#include "vapr/planner/kernels/kinematics.h"
#include "vapr/planner/kernels/rng.h"
#include "vapr/planner/precision_plan.h"
#include "vapr/planner/motion/motion_backend.h"
#include "vapr/planner/workspace.h"
#include "tests/planner/test_support.h"
#include "vapr/core/block_convert.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"

namespace vapr::planner {
namespace {

using core::Tensor;

std::vector<float> wide_values(int n, uint32_t seed) {
  std::mt19937 gen(seed);
  std::vector<float> v;
  for (int i = 0; i < n; ++i) {
    const uint32_t bits = gen();
    float f = core::detail::float_from_bits(bits);
    if (!std::isfinite(f) || (i % 3))
      f = std::ldexp(std::uniform_real_distribution<float>(-2.f, 2.f)(gen), int(gen() % 40) - 25);
    v.push_back(f);
  }
  return v;
}

PrecisionPlan single_tensor_plan(const TensorCodec& codec, int rows) {
  PrecisionPlan plan;
  plan.rows_per_batch[0] = rows;
  plan.codec[0][0] = codec;
  return plan;
}

bool same_bits(float a, float b) {
  return core::detail::bits_from_float(a) == core::detail::bits_from_float(b) || (std::isnan(a) && std::isnan(b));
}

TEST(Precision, FakeQuantStoreEqualsFormatLibrary) {
  const std::vector<float> v = wide_values(4096, 1);
  const int rows = int(v.size()) / 4;
  std::vector<core::NamedFormat> formats(core::kCatalog.begin(), core::kCatalog.end());
  formats.insert(formats.end(), core::kPresets.begin(), core::kPresets.end());
  for (const core::NamedFormat& f : formats) {
    const PrecisionPlan plan = single_tensor_plan({Storage::kFp32, f.format}, rows);
    std::vector<Row4> buf(rows);
    for (int r = 0; r < rows; ++r)
      store_row(plan, Tensor::kOutSpheres, buf.data(), 0, r, {v[4 * r], v[4 * r + 1], v[4 * r + 2], v[4 * r + 3]}, 0);
    for (int r = 0; r < rows; ++r) {
      const Row4 got = load_row(plan, Tensor::kOutSpheres, buf.data(), 0, r);
      const float vals[4] = {got.x, got.y, got.z, got.w};
      for (int k = 0; k < 4; ++k)
        ASSERT_TRUE(same_bits(vals[k], core::round_trip(v[4 * r + k], f.format)))
            << f.name << " value " << v[4 * r + k];
    }
  }
}

TEST(Precision, NativeStorageEqualsFakeQuantOnHost) {
  const std::vector<float> v = wide_values(8192, 2);
  const int rows = int(v.size()) / 4;
  for (Storage s : {Storage::kFp16, Storage::kFp8E4M3, Storage::kFp8E5M2}) {
    const PrecisionPlan plan = single_tensor_plan({s, native_format(s)}, rows);
    std::vector<uint32_t> buf(rows * 4);
    for (int r = 0; r < rows; ++r)
      store_row(plan, Tensor::kOutSpheres, buf.data(), 0, r, {v[4 * r], v[4 * r + 1], v[4 * r + 2], v[4 * r + 3]}, 0);
    for (int r = 0; r < rows; ++r) {
      const Row4 got = load_row(plan, Tensor::kOutSpheres, buf.data(), 0, r);
      const float vals[4] = {got.x, got.y, got.z, got.w};
      for (int k = 0; k < 4; ++k) ASSERT_TRUE(same_bits(vals[k], core::round_trip(v[4 * r + k], native_format(s))));
    }
    // Lane order: value 0 in the low bits of the first word.
    if (s == Storage::kFp16)
      EXPECT_EQ(buf[0] & 0xFFFFu, core::encode(v[0], core::kFp16));
    else
      EXPECT_EQ(buf[0] & 0xFFu, core::encode(v[0], native_format(s)));
  }
}

TEST(Precision, SeveralConfigurationsInOneLaunch) {
  const Robot& robot = test::panda();
  core::PrecisionConfig fp16 = {"fp16", {core::kFp16, core::kFp16, core::kFp16, core::kFp16, core::kFp16}};
  core::PrecisionConfig fp8 = {"e4m3", {core::kE4M3Fn, core::kE4M3Fn, core::kE4M3Fn, core::kE4M3Fn, core::kE4M3Fn}};
  core::PrecisionConfig e3m2 = {"e3m2",
                                {core::parse_format("E3M2"), core::kFp32, core::kFp32, core::kFp32, core::kFp32}};
  const std::vector<SliceConfig> slices = {{core::PrecisionConfig{}, StorageMode::kFakeQuant},
                                           {fp16, StorageMode::kNative},
                                           {fp8, StorageMode::kNative},
                                           {e3m2, StorageMode::kFakeQuant}};
  constexpr int kBatch = 10;  // slices of 3, 3, 3, 1
  const PrecisionPlan plan = make_precision_plan(slices, kBatch, 1, robot.spheres());
  EXPECT_EQ(plan.batch_per_slice, 3);
  EXPECT_EQ(plan.slice_count, 4);
  EXPECT_LT(plan.bytes[0], uint64_t(kBatch) * 59 * 16);
  auto backend = motion::make_cpu_motion_backend();
  Workspace ws(*backend, robot.model, kBatch, 1);
  ws.set_shape(kBatch, 1, plan);
  ws.upload_q(test::random_q(kBatch, 3));
  ws.evaluate({}, false);
  const std::vector<Row4> rows = ws.download_rows(Tensor::kOutSpheres);
  const std::vector<Transform> poses = ws.download_poses();
  for (int b = 0; b < kBatch; ++b) {
    const core::FpFormat f = plan.codec[plan.slice_of(b)][0].format;
    for (int s = 0; s < robot.spheres(); ++s) {
      const Row4 exact = fk_sphere_row(robot.model, &poses[b * 8], s);
      const Row4 got = rows[b * robot.spheres() + s];
      EXPECT_TRUE(same_bits(got.x, core::round_trip(exact.x, f))) << "b " << b << " s " << s;
      EXPECT_TRUE(same_bits(got.w, core::round_trip(exact.w, f))) << "b " << b << " s " << s;
    }
  }
}

TEST(Precision, BlockFormatsRoundEveryBlockOfASliceAfterItsProducer) {
  const Robot& robot = test::panda();
  const int S = robot.spheres();
  core::PrecisionConfig mxfp4, mxfp8, nvfp4;
  mxfp4.name = "mxfp4";
  mxfp4.format(Tensor::kOutSpheres) = core::kMxfp4.element;
  mxfp4.blocks[static_cast<int>(Tensor::kOutSpheres)] = core::kMxfp4;
  mxfp8.name = "mxfp8";
  mxfp8.format(Tensor::kOutSpheres) = core::kMxfp8E4M3.element;
  mxfp8.blocks[static_cast<int>(Tensor::kOutSpheres)] = core::kMxfp8E4M3;
  nvfp4.name = "nvfp4";
  nvfp4.format(Tensor::kOutSpheres) = core::kNvfp4.element;
  nvfp4.blocks[static_cast<int>(Tensor::kOutSpheres)] = core::kNvfp4;
  // Slices of 3, 3, 3 and 1 batch indices: 3 x 59 rows x 4 = 708 values, 22 whole blocks of 32
  // and a short one of 4, so blocks cross batch indices and the last one of a slice is partial.
  const std::vector<SliceConfig> slices = {{mxfp4, StorageMode::kFakeQuant},
                                           {core::PrecisionConfig{}, StorageMode::kFakeQuant},
                                           {nvfp4, StorageMode::kFakeQuant},
                                           {mxfp8, StorageMode::kFakeQuant}};
  constexpr int kBatch = 10;
  const PrecisionPlan plan = make_precision_plan(slices, kBatch, 1, S);
  EXPECT_EQ(plan.codec[0][0].block_size, 32);
  EXPECT_EQ(plan.codec[1][0].block_size, 0);
  EXPECT_EQ(slice_block_count(plan, Tensor::kOutSpheres, kBatch, 0), 23u);
  EXPECT_EQ(slice_block_count(plan, Tensor::kOutSpheres, kBatch, 1), 0u);
  EXPECT_EQ(slice_block_count(plan, Tensor::kOutSpheres, kBatch, 2), 45u);  // 708 / 16
  EXPECT_TRUE(plan.codec[2][0].tensor_scale);
  EXPECT_EQ(slice_block_count(plan, Tensor::kOutSpheres, kBatch, 3), 8u);  // 236 values
  auto backend = motion::make_cpu_motion_backend();
  Workspace ws(*backend, robot.model, kBatch, 1);
  ws.set_shape(kBatch, 1, plan);
  ws.upload_q(test::random_q(kBatch, 5));
  ws.evaluate({}, false);
  const std::vector<Row4> rows = ws.download_rows(Tensor::kOutSpheres);
  const std::vector<Transform> poses = ws.download_poses();
  for (int k = 0; k < 4; ++k) {
    const int first = 3 * k, last = std::min(kBatch, first + 3);
    std::vector<float> exact, got;
    for (int b = first; b < last; ++b)
      for (int s = 0; s < S; ++s) {
        const Row4 e = fk_sphere_row(robot.model, &poses[b * 8], s), g = rows[b * S + s];
        exact.insert(exact.end(), {e.x, e.y, e.z, e.w});
        got.insert(got.end(), {g.x, g.y, g.z, g.w});
      }
    const std::optional<core::BlockFormat>& block = slices[k].config.block(Tensor::kOutSpheres);
    int changed = 0;
    const size_t size = block ? static_cast<size_t>(block->block_size) : 32;
    // NVFP4's tensor scale: over the slice's exact values.
    const float tensor_scale = core::nvfp4_tensor_scale(exact.data(), exact.size());
    for (size_t i = 0; i < exact.size(); i += size) {
      const int n = static_cast<int>(std::min<size_t>(size, exact.size() - i));
      std::vector<float> want(exact.begin() + i, exact.begin() + i + n);
      if (block) {
        uint32_t codes[32];
        const uint32_t scale = core::encode_block(want.data(), n, *block, tensor_scale, codes);
        core::decode_block(scale, codes, n, *block, tensor_scale, want.data());
      }
      for (int j = 0; j < n; ++j) {
        ASSERT_TRUE(same_bits(got[i + j], want[j])) << "slice " << k << " value " << i + j;
        changed += got[i + j] != exact[i + j];
      }
    }
    if (block)
      EXPECT_GT(changed, 100) << "slice " << k;  // the pass ran
    else
      EXPECT_EQ(changed, 0);
  }
}

TEST(Precision, StochasticRoundingIsReproducibleAndMovesWithTheStep) {
  const core::FpFormat sr = core::parse_format("e4m3fn:sr");
  const PrecisionPlan plan = single_tensor_plan({Storage::kFp32, sr}, 256);
  std::vector<Row4> a(256), b(256), c(256);
  for (int r = 0; r < 256; ++r) {
    const Row4 v{1.01f + r * 1e-3f, 0.3f, -2.7f, 0.05f};
    store_row(plan, Tensor::kOutSpheres, a.data(), 0, r, v, 0);
    store_row(plan, Tensor::kOutSpheres, b.data(), 0, r, v, 0);
    store_row(plan, Tensor::kOutSpheres, c.data(), 0, r, v, 1);
  }
  int differ = 0;
  for (int r = 0; r < 256; ++r) {
    EXPECT_EQ(a[r].x, b[r].x);
    differ += a[r].x != c[r].x;
    const float down = core::round_trip(1.01f + r * 1e-3f, core::parse_format("e4m3fn:rtz"));
    EXPECT_TRUE(a[r].x == down || a[r].x > down);
  }
  EXPECT_GT(differ, 10);
}

TEST(Precision, PlanErrorsNameTheTensor) {
  core::PrecisionConfig cfg;
  cfg.format(Tensor::kOutVec) = core::parse_format("E3M2");
  try {
    make_precision_plan(cfg, StorageMode::kNative, 4, 1, 59);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("tensor out_vec: native storage supports"), std::string::npos) << e.what();
  }
  cfg.format(Tensor::kOutVec) = core::parse_format("fp16:sat");  // differs from __floats2half2_rn on overflow
  EXPECT_THROW(make_precision_plan(cfg, StorageMode::kNative, 4, 1, 59), ConfigError);
  EXPECT_THROW(make_precision_plan(std::vector<SliceConfig>(17), 100, 1, 59), ConfigError);
  EXPECT_THROW(make_precision_plan(std::vector<SliceConfig>(4), 3, 1, 59), ConfigError);
  // Block formats by fake quantisation only.
  core::PrecisionConfig block;
  block.format(Tensor::kOutSpheres) = core::kE2M1Fn;
  block.blocks[static_cast<int>(Tensor::kOutSpheres)] = core::kMxfp4;
  EXPECT_NO_THROW(make_precision_plan(block, StorageMode::kFakeQuant, 4, 1, 59));
  try {
    make_precision_plan(block, StorageMode::kNative, 4, 1, 59);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("tensor out_spheres: mxfp4 is a block-scaled format; the planner stores it by "
                                         "fake quantisation only"),
              std::string::npos)
        << e.what();
  }
  block.blocks[static_cast<int>(Tensor::kOutSpheres)] = core::kNvfp4;
  EXPECT_NO_THROW(make_precision_plan(block, StorageMode::kFakeQuant, 4, 1, 59));
}

TEST(Rng, PhiloxKnownAnswers) {
  // Random123 kat_vectors, philox4x32_10.
  Philox4 z = philox4x32_10({{0, 0, 0, 0}}, 0, 0);
  EXPECT_EQ(z.v[0], 0x6627e8d5u);
  EXPECT_EQ(z.v[1], 0xe169c58du);
  EXPECT_EQ(z.v[2], 0xbc57ac4cu);
  EXPECT_EQ(z.v[3], 0x9b00dbd8u);
  Philox4 pi = philox4x32_10({{0x243f6a88u, 0x85a308d3u, 0x13198a2eu, 0x03707344u}}, 0xa4093822u, 0x299f31d0u);
  EXPECT_EQ(pi.v[0], 0xd16cfe09u);
  EXPECT_EQ(pi.v[1], 0x94fdccebu);
  EXPECT_EQ(pi.v[2], 0x5001e420u);
  EXPECT_EQ(pi.v[3], 0x24126ea1u);
  EXPECT_NE(random_word(1, RandomStream::kSeeds, 0, 0), random_word(2, RandomStream::kSeeds, 0, 0));
  EXPECT_LT(uniform01(0xFFFFFFFFu), 1.0f);
}

}  // namespace
}  // namespace vapr::planner
