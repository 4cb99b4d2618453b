// The robot model's joint limits against the real robot's motions: every step of every page of both
// stock RoboPlus files, through the servo map, lies inside the URDF limits (models/bioloid_typea/README.md
// gives the evidence for each limit).

#include <gtest/gtest.h>

#include "gait/robot/robot.hpp"
#include "gait/roboplus/mtn.hpp"
#include "roboplus_test_support.hpp"

namespace {

// Protects the URDF limits (issue 13 item 9): a limit tighter than what the stock motions command
// would make the filter and the physics check refuse poses the real robot plays.
TEST(StockPoses, EveryStockStepLiesInsideTheUrdfLimits) {
  const gait::robot::Robot robot = gait::robot::load_robot(GAIT_BIOLOID_URDF, GAIT_BIOLOID_SERVO_MAP);
  std::size_t checked = 0;
  for (const char* name : roboplus_test::kStockFiles) {
    const gait::roboplus::MtnFile file = gait::roboplus::read_mtn(roboplus_test::stock_path(name));
    for (const auto& page : file.pages)
      for (const auto& step : page.steps)
        for (const auto& channel : robot.servos.channels) {
          const auto& joint = robot.joint_of(channel);
          const double q = channel.rad_from_units(step.position[channel.dxl_id]);
          EXPECT_GE(q, joint.limits.lower_rad) << name << " page " << page.number << " '" << page.name << "' line "
                                        << step.line << ": " << channel.joint;
          EXPECT_LE(q, joint.limits.upper_rad) << name << " page " << page.number << " '" << page.name << "' line "
                                        << step.line << ": " << channel.joint;
          ++checked;
        }
  }
  EXPECT_EQ(checked, 2u * 202u * 18u);
}

}  // namespace
