#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "gait/crc32.h"
#include "gait/table.h"

namespace {

constexpr uint8_t kJoints = 3;
constexpr uint16_t kKeys = 5;
constexpr uint16_t kTickUs = 8000;
const uint8_t kIds[kJoints] = {11, 12, 13};
const uint32_t kTimesUs[kKeys] = {0, 40000, 100000, 180000, 240000};
// Positions in Q4 servo units and velocities in Q2 units/s; the last key repeats the first (LOOP).
const int16_t kPosQ[kKeys][kJoints] = {
    {512 * 16, 300 * 16, 700 * 16}, {530 * 16, 320 * 16, 690 * 16}, {560 * 16 + 5, 350 * 16, 650 * 16},
    {540 * 16, 310 * 16 + 9, 680 * 16}, {512 * 16, 300 * 16, 700 * 16}};
const int16_t kVelQ[kKeys][kJoints] = {
    {100 * 4, 0, -50 * 4}, {600 * 4, 500 * 4, -300 * 4}, {0, 100 * 4, 0}, {-400 * 4, -600 * 4, 400 * 4},
    {100 * 4, 0, -50 * 4}};

std::vector<uint8_t> make_image(uint16_t flags = GT_FLAG_LOOP) {
  gt_layout_t layout{kJoints, kKeys, kTickUs, flags, kIds, "unit-test"};
  std::vector<uint8_t> image(gt_image_bytes(kJoints, kKeys));
  EXPECT_EQ(gt_image_init(image.data(), image.size(), &layout), image.size());
  for (uint16_t k = 0; k < kKeys; ++k) gt_image_set_key(image.data(), k, kTimesUs[k], kPosQ[k], kVelQ[k]);
  gt_image_seal(image.data());
  return image;
}

gt_status_t open_status(const std::vector<uint8_t> &image) {
  gt_table_t table;
  return gt_table_open(&table, image.data(), image.size());
}

// Hermite reference in double precision, the second route for the integer interpolator.
double hermite_units(uint16_t key, uint8_t joint, double t_us) {
  double t0 = kTimesUs[key], t1 = kTimesUs[key + 1];
  double h = (t1 - t0) * 1e-6;
  double s = (t_us - t0) / (t1 - t0);
  double p0 = kPosQ[key][joint] / 16.0, p1 = kPosQ[key + 1][joint] / 16.0;
  double m0 = kVelQ[key][joint] / 4.0 * h, m1 = kVelQ[key + 1][joint] / 4.0 * h;
  double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * m1;
}

}  // namespace

// A table written by the shared writer opens and reports its layout.
TEST(GaitTable, WriterOutputOpens) {
  auto image = make_image();
  gt_table_t table;
  ASSERT_EQ(gt_table_open(&table, image.data(), image.size()), GT_OK);
  EXPECT_EQ(table.joint_count, kJoints);
  EXPECT_EQ(table.key_count, kKeys);
  EXPECT_EQ(table.tick_us, kTickUs);
  EXPECT_EQ(table.duration_us, kTimesUs[kKeys - 1]);
  EXPECT_EQ(table.total_bytes, GT_HEADER_BYTES + kKeys * GT_KEY_BYTES(kJoints));
  EXPECT_EQ(std::memcmp(table.dxl_id, kIds, kJoints), 0);
}

// The stored CRC is the zlib CRC-32 of the image with the CRC field zeroed, as the format document says.
TEST(GaitTable, CrcIsZlibCrcWithFieldZeroed) {
  auto image = make_image();
  uint32_t stored = image[GT_OFF_CRC32] | image[GT_OFF_CRC32 + 1] << 8 | image[GT_OFF_CRC32 + 2] << 16 |
                    static_cast<uint32_t>(image[GT_OFF_CRC32 + 3]) << 24;
  auto zeroed = image;
  std::memset(zeroed.data() + GT_OFF_CRC32, 0, 4);
  EXPECT_EQ(stored, gait_crc32(zeroed.data(), zeroed.size()));
}

// Any flipped bit in the keys is caught by the CRC: a corrupted upload never plays.
TEST(GaitTable, RejectsCorruptedKeys) {
  auto image = make_image();
  image[GT_HEADER_BYTES + 7] ^= 0x10;
  EXPECT_EQ(open_status(image), GT_ERR_CRC);
}

// Each structural rule has its own status, so error messages can say what is wrong.
TEST(GaitTable, RejectsEachMalformedHeaderField) {
  auto base = make_image();
  auto resealed = [](std::vector<uint8_t> img) {
    gt_image_seal(img.data());
    return img;
  };
  {
    auto img = base;
    img[0] = 'X';
    EXPECT_EQ(open_status(img), GT_ERR_MAGIC);
  }
  {
    auto img = base;
    img[GT_OFF_VERSION] = 2;
    EXPECT_EQ(open_status(img), GT_ERR_VERSION);
  }
  {
    auto img = base;
    img[GT_OFF_POS_FRAC] = 5;
    EXPECT_EQ(open_status(img), GT_ERR_HEADER);
  }
  {
    auto img = base;
    img[GT_OFF_JOINT_COUNT] = 0;
    EXPECT_EQ(open_status(img), GT_ERR_JOINT_COUNT);
  }
  {
    auto img = base;
    img[GT_OFF_KEY_COUNT] = kKeys + 1;
    EXPECT_EQ(open_status(img), GT_ERR_KEY_COUNT);
  }
  {
    auto img = base;
    img[GT_OFF_TICK_US] = 0x10;  // 16 us: far faster than any servo bus allows
    img[GT_OFF_TICK_US + 1] = 0;
    EXPECT_EQ(open_status(img), GT_ERR_TICK);
  }
  {
    auto img = base;
    img[GT_OFF_FLAGS] |= 0x80;
    EXPECT_EQ(open_status(img), GT_ERR_FLAGS);
  }
  {
    auto img = base;
    img[GT_OFF_DXL_IDS + 1] = kIds[0];
    EXPECT_EQ(open_status(img), GT_ERR_DXL_ID);
  }
  {
    auto img = base;
    img[GT_OFF_DXL_IDS + kJoints] = 40;  // an ID beyond joint_count
    EXPECT_EQ(open_status(img), GT_ERR_DXL_ID);
  }
  {
    auto img = base;
    img.resize(img.size() - 1);
    EXPECT_EQ(open_status(img), GT_ERR_TRUNCATED);
  }
  {
    auto img = base;
    img.resize(GT_HEADER_BYTES - 1);
    EXPECT_EQ(open_status(img), GT_ERR_TRUNCATED);
  }
  {
    // Second key at the same time as the first.
    auto img = base;
    std::memset(img.data() + GT_HEADER_BYTES + GT_KEY_BYTES(kJoints), 0, 4);
    EXPECT_EQ(open_status(resealed(img)), GT_ERR_KEY_TIME);
  }
  {
    // A position beyond 1023 servo units.
    auto img = base;
    uint8_t *pos = img.data() + GT_HEADER_BYTES + GT_KEY_BYTES(kJoints) + GT_KEY_TIME_BYTES;
    pos[0] = 0xFF;
    pos[1] = 0x7F;
    EXPECT_EQ(open_status(resealed(img)), GT_ERR_POSITION);
  }
  {
    // The loop seam: last key differs from the first.
    auto img = base;
    img[img.size() - 1] ^= 0x01;
    EXPECT_EQ(open_status(resealed(img)), GT_ERR_LOOP_SEAM);
  }
}

// A table larger than a flash bank is refused by the writer.
TEST(GaitTable, WriterRefusesOversizedLayouts) {
  EXPECT_EQ(gt_image_bytes(GT_MAX_JOINTS + 1, 10), 0u);
  EXPECT_EQ(gt_image_bytes(18, 1), 0u);
  EXPECT_EQ(gt_image_bytes(18, 1000), 0u);
  EXPECT_GT(gt_image_bytes(18, 200), 0u);
}

// At a key time the interpolator returns the key's position exactly.
TEST(GaitInterp, PassesThroughEveryKey) {
  auto image = make_image();
  gt_table_t table;
  ASSERT_EQ(gt_table_open(&table, image.data(), image.size()), GT_OK);
  gt_interp_t interp;
  gt_interp_init(&interp);
  int32_t pos[GT_MAX_JOINTS];
  for (uint16_t k = 0; k + 1 < kKeys; ++k) {
    gt_interp_sample(&interp, &table, kTimesUs[k], pos);
    for (uint8_t j = 0; j < kJoints; ++j) EXPECT_EQ(pos[j], kPosQ[k][j]) << "key " << k << " joint " << int(j);
  }
}

// Between keys the integer curve stays within a quarter servo unit of the exact Hermite cubic.
TEST(GaitInterp, MatchesDoublePrecisionHermite) {
  auto image = make_image();
  gt_table_t table;
  ASSERT_EQ(gt_table_open(&table, image.data(), image.size()), GT_OK);
  gt_interp_t interp;
  gt_interp_init(&interp);
  int32_t pos[GT_MAX_JOINTS];
  double worst_units = 0;
  for (uint32_t t = 0; t < table.duration_us; t += 250) {
    gt_interp_sample(&interp, &table, t, pos);
    uint16_t key = 0;
    while (kTimesUs[key + 1] <= t) ++key;
    for (uint8_t j = 0; j < kJoints; ++j)
      worst_units = std::max(worst_units, std::fabs(pos[j] / 16.0 - hermite_units(key, j, t)));
  }
  EXPECT_LT(worst_units, 0.25);
}

// A looping table repeats itself: t and t + duration give the same positions, and the end meets the start.
TEST(GaitInterp, LoopWrapsAtTheDuration) {
  auto image = make_image();
  gt_table_t table;
  ASSERT_EQ(gt_table_open(&table, image.data(), image.size()), GT_OK);
  gt_interp_t interp;
  gt_interp_init(&interp);
  int32_t a[GT_MAX_JOINTS], b[GT_MAX_JOINTS];
  for (uint32_t t : {0u, 1234u, 99999u, 239999u}) {
    gt_interp_sample(&interp, &table, t, a);
    gt_interp_sample(&interp, &table, t + 3 * table.duration_us, b);
    for (uint8_t j = 0; j < kJoints; ++j) EXPECT_EQ(a[j], b[j]);
  }
  gt_interp_sample(&interp, &table, table.duration_us - 1, a);
  gt_interp_sample(&interp, &table, 0, b);
  for (uint8_t j = 0; j < kJoints; ++j) EXPECT_LE(std::abs(a[j] - b[j]), 1);
}

// A non-looping table holds its last key after the end.
TEST(GaitInterp, OneShotHoldsTheLastKey) {
  auto image = make_image(0);
  gt_table_t table;
  ASSERT_EQ(gt_table_open(&table, image.data(), image.size()), GT_OK);
  gt_interp_t interp;
  gt_interp_init(&interp);
  int32_t pos[GT_MAX_JOINTS];
  gt_interp_sample(&interp, &table, table.duration_us + 500000, pos);
  for (uint8_t j = 0; j < kJoints; ++j) EXPECT_EQ(pos[j], kPosQ[kKeys - 1][j]);
}

// The segment cache never changes the answer: random-order sampling equals a fresh interpolator.
TEST(GaitInterp, CacheIsTransparentToSeekOrder) {
  auto image = make_image();
  gt_table_t table;
  ASSERT_EQ(gt_table_open(&table, image.data(), image.size()), GT_OK);
  gt_interp_t warm;
  gt_interp_init(&warm);
  std::mt19937 rng(42);
  std::uniform_int_distribution<uint32_t> when(0, 2 * table.duration_us);
  for (int i = 0; i < 2000; ++i) {
    uint32_t t = when(rng);
    gt_interp_t cold;
    gt_interp_init(&cold);
    int32_t a[GT_MAX_JOINTS], b[GT_MAX_JOINTS];
    gt_interp_sample(&warm, &table, t, a);
    gt_interp_sample(&cold, &table, t, b);
    for (uint8_t j = 0; j < kJoints; ++j) ASSERT_EQ(a[j], b[j]) << "t=" << t;
  }
}

// Goal positions round to the nearest unit and never leave 0..1023.
TEST(GaitInterp, GoalPositionRoundsAndClamps) {
  EXPECT_EQ(gt_goal_position(512 * 16 + 7), 512);
  EXPECT_EQ(gt_goal_position(512 * 16 + 8), 513);
  EXPECT_EQ(gt_goal_position(-40), 0);
  EXPECT_EQ(gt_goal_position(1100 * 16), 1023);
}
