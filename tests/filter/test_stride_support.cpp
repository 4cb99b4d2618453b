// The support phase read back from a table (gait/filter/stride_support.hpp): a stride whose second half
// mirrors its first and whose steps start with both soles flat, as the dynamics filter writes it, is
// right single support then left; anything else, such as the kinematic retarget of the human stride,
// has no planned support; a stride whose steps begin with the trailing sole standing still has
// double-support phases. The filter's own tables are checked end to end in tests/gaitc.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "gait/filter/stride_support.hpp"
#include "gait/motion/builtin_walk.hpp"
#include "gait/retarget/retarget.hpp"
#include "gait/robot/robot.hpp"
#include "gait/table/compile.hpp"

namespace {

using gait::filter::StrideSupport;

constexpr std::uint32_t kStepUs = 500000;
constexpr int kSpans = 4;  // keys per step, as the filter's B-spline knot spans
constexpr double kKneeBendRad = 0.3;

struct Inputs {
  gait::robot::Robot robot = gait::robot::load_robot(GAIT_BIOLOID_URDF, GAIT_BIOLOID_SERVO_MAP);
};
const Inputs& inputs() {
  static const Inputs loaded;
  return loaded;
}

// The angle of joint `joint` (servo-map order) at key `key` of the first step: the zero pose (both soles
// flat, side by side) at the step's start, then angles that differ per joint and key, so that a mirror
// that swapped the wrong joints or keys would not match. `bent_start` bends the right knee at t = 0.
double first_step_rad(const std::string& joint, std::size_t joint_index, int key, bool bent_start, bool held_start) {
  if (key == 0 || (held_start && key == 1)) return bent_start && joint == "r_knee_joint" ? kKneeBendRad : 0.0;
  return 0.02 * static_cast<double>(joint_index % 7) - 0.05 * key + 0.005 * static_cast<double>(joint_index);
}

struct StrideShape {
  int perturb_q4 = 0;       // moves one position of the second step by this many Q4 steps
  bool bent_start = false;  // the right knee bent at t = 0 (and so the left one at t = T)
  bool held_start = false;  // the second key repeats the first: the soles stand still (double support)
};

// A looping stride in the filter's layout: 2·kSpans segments, the second step the mirror image E·q of the
// first (each r_ joint at its l_ partner's angle kStepUs earlier, and the reverse).
std::vector<std::uint8_t> stride(const StrideShape& shape) {
  const gait::robot::ServoMap& servos = inputs().robot.servos;
  const std::size_t joints = servos.channels.size();
  std::vector<std::uint8_t> ids(joints);
  for (std::size_t j = 0; j < joints; ++j) ids[j] = servos.channels[j].dxl_id;
  const gt_layout_t layout{static_cast<std::uint8_t>(joints), static_cast<std::uint16_t>(2 * kSpans + 1), GT_TICK_US_MAX,
                           GT_FLAG_LOOP, ids.data(), "mirrored"};
  std::vector<std::uint8_t> image(gt_image_bytes(layout.joint_count, layout.key_count));
  EXPECT_NE(gt_image_init(image.data(), image.size(), &layout), 0u);
  std::vector<std::int16_t> pos(joints), vel(joints, 0), first(joints);
  for (int k = 0; k <= 2 * kSpans; ++k) {
    const bool second_step = k >= kSpans && k < 2 * kSpans;
    for (std::size_t j = 0; j < joints; ++j) {
      std::string source = servos.channels[j].joint;  // the joint whose first-step angle this one plays
      if (second_step && source.rfind("r_", 0) == 0) source = "l_" + source.substr(2);
      else if (second_step && source.rfind("l_", 0) == 0) source = "r_" + source.substr(2);
      std::size_t s = 0;
      while (servos.channels[s].joint != source) ++s;
      const double q = first_step_rad(source, s, k % kSpans, shape.bent_start, shape.held_start);
      pos[j] = static_cast<std::int16_t>(std::lround(servos.channels[j].units_from_rad(q) * GT_POS_ONE));
    }
    if (k == 0) first = pos;
    if (k == 2 * kSpans) pos = first;  // the loop seam
    if (k == kSpans + 1) pos[3] = static_cast<std::int16_t>(pos[3] + shape.perturb_q4);
    gt_image_set_key(image.data(), static_cast<std::uint16_t>(k), static_cast<std::uint32_t>(k) * kStepUs / kSpans,
                     pos.data(), vel.data());
  }
  gt_image_seal(image.data());
  return image;
}

StrideSupport support_of(const std::vector<std::uint8_t>& image) {
  return StrideSupport(image, inputs().robot);
}

}  // namespace

// The filter's stride reads as planned: right on [0, T), left on [T, 2T), and the seam t = 2T (and every
// later stride, taken modulo the duration) right again. Both halves are rounded to Q4 on their own, so
// this also shows that the quantisation of a key and of its mirror is allowed for.
TEST(StrideSupport, MirroredStrideIsRightThenLeft) {
  const StrideSupport plan = support_of(stride({}));
  ASSERT_TRUE(plan.planned()) << plan.why_unplanned();
  EXPECT_STREQ(plan.at(0), "right");
  EXPECT_STREQ(plan.at(kStepUs - 1), "right");
  EXPECT_STREQ(plan.at(kStepUs), "left");
  EXPECT_STREQ(plan.at(2 * kStepUs - 1), "left");
  EXPECT_STREQ(plan.at(2 * kStepUs), "right");
  EXPECT_STREQ(plan.at(3 * kStepUs), "left");
}

// A key three Q4 steps off its mirror (two steps even after the worst rounding, beyond the one-step
// tolerance) is no mirror image: not a filter stride, no planned support, and the reason names it.
TEST(StrideSupport, BrokenMirrorIsUnplanned) {
  const StrideSupport plan = support_of(stride({3, false, false}));
  EXPECT_FALSE(plan.planned());
  EXPECT_STREQ(plan.at(0), "none");
  EXPECT_STREQ(plan.at(kStepUs), "none");
  EXPECT_NE(plan.why_unplanned().find("not the mirror image"), std::string::npos) << plan.why_unplanned();
}

// A mirrored stride whose steps start with one knee bent does not start with both soles flat on the
// ground, as every filter step does: no planned support.
TEST(StrideSupport, StepsThatDoNotStartFlatAreUnplanned) {
  const StrideSupport plan = support_of(stride({0, true, false}));
  EXPECT_FALSE(plan.planned());
  EXPECT_NE(plan.why_unplanned().find("flat on the ground"), std::string::npos) << plan.why_unplanned();
}

// A stride whose trailing sole stands still up to the second key begins each step with a double-support
// phase that ends at that key (the filter puts a key where its phase ends): double, then single support
// on the stance foot, in both steps.
TEST(StrideSupport, HeldStartIsDoubleSupportUpToTheKeyWhereTheSoleStillStands) {
  StrideShape shape;
  shape.held_start = true;
  const StrideSupport plan = support_of(stride(shape));
  ASSERT_TRUE(plan.planned()) << plan.why_unplanned();
  constexpr std::uint32_t kSecondKeyUs = kStepUs / kSpans;
  EXPECT_EQ(plan.double_support_us(), kSecondKeyUs);
  EXPECT_STREQ(plan.at(0), "double");
  EXPECT_STREQ(plan.at(kSecondKeyUs), "double");
  EXPECT_STREQ(plan.at(kSecondKeyUs + 1000), "right");
  EXPECT_STREQ(plan.at(kStepUs), "double");
  EXPECT_STREQ(plan.at(kStepUs + kSecondKeyUs + 1000), "left");
  EXPECT_STREQ(plan.at(2 * kStepUs), "double");
}

// The kinematic retarget of the built-in walk, which is left-right symmetric by construction, is still
// no filter stride: its stride starts at the human's heel strike, not with both soles flat.
TEST(StrideSupport, KinematicTableIsUnplanned) {
  const gait::retarget::RobotTrajectory raw =
      gait::retarget::retarget(gait::motion::builtin_walk().sample(), inputs().robot, {});
  const StrideSupport plan = support_of(gait::table::compile_table(raw, inputs().robot.servos, {}).image);
  EXPECT_FALSE(plan.planned());
  EXPECT_STREQ(plan.at(0), "none");
}
