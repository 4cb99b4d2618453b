#pragma once
/// \file
/// The servo map: which Dynamixel drives which URDF joint, and the one place where joint angles become
/// AX-12A servo units. Goal position (units) = 512 + direction · q_rad · (1023 / 300°) + zero_offset_units.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "gait/common/angles.hpp"
#include "gait/robot/robot_model.hpp"

namespace gait::robot {

/// AX-12A position encoding (ROBOTIS e-manual, AX-12A control table, Goal Position): 0..1023 spans 300°,
/// and 512 is the middle of the travel.
constexpr double kServoCentreUnits = 512.0;
constexpr double kServoMaxUnits = 1023.0;
constexpr double kServoTravelRad = rad_from_deg(300.0);
constexpr double kServoUnitsPerRad = kServoMaxUnits / kServoTravelRad;

/// The Bioloid Premium Type A has 18 servos with IDs 1..18 (ROBOTIS assembly convention: odd right,
/// even left).
constexpr std::uint8_t kFirstDxlId = 1;
constexpr std::uint8_t kServoCount = 18;

/// The limb a joint belongs to. A limb is one chain of joints from the root link outwards; a right limb
/// and its left namesake are mirror images, joint for joint. The legs are what the compiler walks on.
enum class Limb { kNone, kRightLeg, kLeftLeg, kRightArm, kLeftArm };
/// The servo map's name of a limb: "right_leg", "left_leg", "right_arm", "left_arm", or "" for none.
std::string_view limb_name(Limb limb);

/// One line of the servo map: a URDF joint and the servo that drives it.
struct ServoChannel {
  std::string joint;              ///< URDF joint name
  std::uint8_t dxl_id = 0;        ///< Dynamixel ID, kFirstDxlId .. kFirstDxlId + kServoCount - 1
  int direction = 1;              ///< +1 if servo units grow with q, -1 if they fall
  double zero_offset_units = 0.0; ///< servo position at q = 0, minus kServoCentreUnits
  Limb limb = Limb::kNone;        ///< the limb of the joint
  std::string tip_link;           ///< the URDF link the limb ends in (a leg: its sole frame); may be empty
  std::size_t line = 0;           ///< the line of the servo map that defines it, for messages

  /// Goal position in servo units (fractional) for the joint angle q_rad.
  double units_from_rad(double q_rad) const {
    return kServoCentreUnits + direction * q_rad * kServoUnitsPerRad + zero_offset_units;
  }
  /// Joint angle for a servo position; the inverse of units_from_rad().
  double rad_from_units(double units) const {
    return (units - kServoCentreUnits - zero_offset_units) / (direction * kServoUnitsPerRad);
  }
  /// Servo speed in units per second for the joint speed qdot_rad_s.
  double units_per_s_from_rad_per_s(double qdot_rad_s) const { return direction * qdot_rad_s * kServoUnitsPerRad; }
};

/// The servo map of a robot: every servo ID once, each on a revolute joint of the URDF.
struct ServoMap {
  std::string source;                 ///< the CSV file, as the user named it
  std::vector<ServoChannel> channels; ///< sorted by Dynamixel ID: the joint order of a gait table

  const ServoChannel* find_joint(std::string_view joint_name) const;
  const ServoChannel* find_id(std::uint8_t dxl_id) const;
};

/// Parses servo-map CSV text: '#' comment lines, then the header `urdf_joint,dxl_id,direction,
/// zero_offset_units,limb,tip_link` (any order), then one servo per line. Checks that every ID 1..18
/// appears exactly once, that no joint appears twice, that each direction is +1 or -1, that each limb is
/// one of limb_name()'s and that each joint is a revolute joint of `model`. Throws
/// InputError(source, "line N: ..."). How the limbs fit the URDF is checked by load_robot().
ServoMap parse_servo_map(std::string_view csv_text, const std::string& source, const RobotModel& model);
/// Reads and parses a servo-map file.
ServoMap load_servo_map(const std::string& csv_path, const RobotModel& model);

}  // namespace gait::robot
