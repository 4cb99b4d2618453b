#include <gtest/gtest.h>

#include <string>

#include "gait/common/angles.hpp"
#include "gait/common/error.hpp"
#include "gait/common/file_io.hpp"
#include "gait/common/text.hpp"
#include "gait/robot/servo_map.hpp"
#include "test_support.hpp"

namespace {

using gait::robot::ServoChannel;

const gait::robot::RobotModel& project_model() {
  static const gait::robot::RobotModel model =
      gait::robot::load_urdf(test_support::model_file("bioloid_typea.urdf")).model;
  return model;
}

const std::string& project_map_text() {
  static const std::string text = gait::read_text_file(test_support::model_file("servo_map.csv"));
  return text;
}

// The project's servo map with the data line of `joint` replaced by `replacement`.
std::string with_row(const std::string& joint, const std::string& replacement) {
  std::string edited;
  for (std::string_view line : gait::split_lines(project_map_text()))
    edited += (line.rfind(joint + ",", 0) == 0 ? replacement : std::string(line)) + "\n";
  return edited;
}

// The line number of `joint`'s row in the project's servo map.
std::size_t row_line(const std::string& joint) {
  const std::vector<std::string_view> lines = gait::split_lines(project_map_text());
  for (std::size_t i = 0; i < lines.size(); ++i)
    if (lines[i].rfind(joint + ",", 0) == 0) return i + 1;
  return 0;
}

std::string parse_error(const std::string& text) {
  try {
    gait::robot::parse_servo_map(text, "servo_map.csv", project_model());
  } catch (const gait::InputError& error) {
    return error.what();
  }
  return "";
}

}  // namespace

// The project's servo map has IDs 1..18 once each, sorted, each on a URDF revolute joint.
TEST(ServoMap, LoadsTheProjectMapSortedById) {
  const gait::robot::ServoMap map =
      gait::robot::load_servo_map(test_support::model_file("servo_map.csv"), project_model());
  ASSERT_EQ(map.channels.size(), gait::robot::kServoCount);
  for (std::size_t i = 0; i < map.channels.size(); ++i) EXPECT_EQ(map.channels[i].dxl_id, i + 1);
  EXPECT_EQ(map.find_id(13)->joint, "r_knee_joint");
  EXPECT_EQ(map.find_joint("l_knee_joint")->dxl_id, 14);
}

// The conversion is the AX-12A's: 1023 units over 300 deg around 512, with direction and zero offset.
TEST(ServoMap, ConvertsRadiansToServoUnitsAndBack) {
  const ServoChannel channel{"r_knee_joint", 13, -1, 10.0};
  EXPECT_DOUBLE_EQ(channel.units_from_rad(0.0), 522.0);
  EXPECT_NEAR(channel.units_from_rad(gait::rad_from_deg(150.0)), 522.0 - 511.5, 1e-9);
  EXPECT_NEAR(channel.units_per_s_from_rad_per_s(gait::rad_from_deg(300.0)), -1023.0, 1e-9);
  for (double q_rad : {-1.0, 0.0, 0.3, 2.0}) EXPECT_NEAR(channel.rad_from_units(channel.units_from_rad(q_rad)), q_rad, 1e-12);
}

// Every way a servo map can be wrong is refused with its line and reason.
TEST(ServoMap, RefusesMalformedMaps) {
  EXPECT_EQ(parse_error(with_row("r_knee_joint", "r_knee_joint,7,-1,0,right_leg,r_sole_link")),
            "servo_map.csv: line " + std::to_string(row_line("r_knee_joint")) + ": Dynamixel ID 7 is already used (line " +
                std::to_string(row_line("r_hip_twist_joint")) + ")");
  EXPECT_EQ(parse_error(with_row("r_knee_joint", "r_knee_joint,19,-1,0,right_leg,r_sole_link")),
            "servo_map.csv: line " + std::to_string(row_line("r_knee_joint")) + ": dxl_id '19' is not an integer in 1..18");
  EXPECT_EQ(parse_error(with_row("r_knee_joint", "r_knee_joint,13,2,0,right_leg,r_sole_link")),
            "servo_map.csv: line " + std::to_string(row_line("r_knee_joint")) + ": direction must be 1 or -1, found '2'");
  EXPECT_EQ(parse_error(with_row("r_knee_joint", "r_kneee_joint,13,-1,0,right_leg,r_sole_link")),
            "servo_map.csv: line " + std::to_string(row_line("r_knee_joint")) +
                ": joint 'r_kneee_joint' is not a revolute joint of " + test_support::model_file("bioloid_typea.urdf"));
  EXPECT_EQ(parse_error(with_row("r_knee_joint", "l_knee_joint,13,-1,0,left_leg,l_sole_link")),
            "servo_map.csv: line " + std::to_string(row_line("l_knee_joint")) + ": joint l_knee_joint already has a servo (line " +
                std::to_string(row_line("r_knee_joint")) + ")");
  EXPECT_EQ(parse_error(with_row("r_knee_joint", "r_knee_joint,13,-1,0,right_leg")),
            "servo_map.csv: line " + std::to_string(row_line("r_knee_joint")) + ": expected 6 fields, found 5");
  EXPECT_EQ(parse_error(with_row("r_knee_joint", "r_knee_joint,13,-1,0,right_foot,r_sole_link")),
            "servo_map.csv: line " + std::to_string(row_line("r_knee_joint")) +
                ": limb 'right_foot' is not right_leg, left_leg, right_arm, left_arm or empty");
  EXPECT_EQ(parse_error(with_row("r_knee_joint", "")), "servo_map.csv: no servo with Dynamixel ID 13 (IDs 1..18 must each appear once)");
  EXPECT_EQ(parse_error("joint,id\n"), "servo_map.csv: line 1: expected the header 'urdf_joint,dxl_id,direction,zero_offset_units,limb,tip_link', found 2 columns");
}
