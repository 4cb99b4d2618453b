// The Bioloid-specific part of the dynamics library: joint names, sole frames, support-mode names.
#include <algorithm>
#include <string>

#include "gait/dynamics/contact.hpp"

namespace gait::dynamics {

const char* supportName(Support support) {
  switch (support) {
    case Support::kRight: return "right";
    case Support::kLeft: return "left";
    case Support::kDouble: return "double";
  }
  return "?";
}

Support parseSupport(const std::string& text) {
  for (Support s : {Support::kRight, Support::kLeft, Support::kDouble})
    if (text == supportName(s)) return s;
  throw std::invalid_argument("unknown support mode '" + text + "' (expected right, left or double)");
}

const std::array<const char*, 18>& bioloidJointNames() {
  // Dynamixel IDs 1..18: odd = right, even = left (models/bioloid_typea/servo_map.csv).
  static const std::array<const char*, 18> names = {
      "r_shoulder_swing_joint", "l_shoulder_swing_joint", "r_shoulder_lateral_joint", "l_shoulder_lateral_joint",
      "r_elbow_joint",          "l_elbow_joint",          "r_hip_twist_joint",        "l_hip_twist_joint",
      "r_hip_lateral_joint",    "l_hip_lateral_joint",    "r_hip_swing_joint",        "l_hip_swing_joint",
      "r_knee_joint",           "l_knee_joint",           "r_ankle_swing_joint",      "l_ankle_swing_joint",
      "r_ankle_lateral_joint",  "l_ankle_lateral_joint"};
  return names;
}

Biped loadBioloid(const std::string& urdf_path, const std::string& right_sole_link, const std::string& left_sole_link) {
  Biped biped{buildModelFromUrdf(urdf_path), -1, -1};
  const Model& model = biped.model;
  for (const char* name : bioloidJointNames())
    if (model.bodyIndex(name) < 0) throw ModelError(urdf_path + ": joint '" + name + "' is missing");
  const auto& names = bioloidJointNames();
  for (std::size_t i = 1; i < model.bodies.size(); ++i)
    if (std::find(names.begin(), names.end(), model.bodies[i].joint_name) == names.end())
      throw ModelError(urdf_path + ": joint '" + model.bodies[i].joint_name + "' is not one of the 18 Bioloid joints");
  biped.right_sole = model.frameIndex(right_sole_link);
  biped.left_sole = model.frameIndex(left_sole_link);
  if (biped.right_sole < 0) throw ModelError(urdf_path + ": sole link '" + right_sole_link + "' is missing");
  if (biped.left_sole < 0) throw ModelError(urdf_path + ": sole link '" + left_sole_link + "' is missing");
  return biped;
}

}  // namespace gait::dynamics
