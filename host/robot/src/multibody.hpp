#pragma once
// Internal to gait_robot: the multibody tree of a parsed URDF (robot_model.cpp parses, this builds).

#include <string>

#include <urdf_model/model.h>

#include "gait/dynamics/model.hpp"

namespace gait::robot {

/// The floating-base tree of `urdf`: the root link floats, revolute and continuous joints move, fixed
/// joints are merged into their parent body; every link becomes a frame. Throws InputError(urdf_path, ...)
/// for an unsupported joint type, a non-finite number or a negative mass.
dynamics::Model build_multibody(const urdf::ModelInterface& urdf, const std::string& urdf_path);

}  // namespace gait::robot
