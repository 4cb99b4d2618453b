#include "gait/robot/robot_model.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <exception>
#include <sstream>

#include "gait/common/error.hpp"
#include "gait/common/file_io.hpp"
#include "multibody.hpp"

namespace gait::robot {
namespace {

// A URDF axis shorter than this cannot be normalised into a direction.
constexpr double kAxisNormMin = 1e-9;

// urdfdom reports why a URDF is invalid only through console_bridge log messages. While a URDF is parsed
// this handler keeps the first error instead of printing it, so the reason can go into the one-line
// InputError; the previous handler comes back when the parse is over.
class CapturedUrdfLog : public console_bridge::OutputHandler {
 public:
  CapturedUrdfLog() { console_bridge::useOutputHandler(this); }
  ~CapturedUrdfLog() override { console_bridge::restorePreviousOutputHandler(); }
  CapturedUrdfLog(const CapturedUrdfLog&) = delete;
  CapturedUrdfLog& operator=(const CapturedUrdfLog&) = delete;

  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error_.empty()) first_error_ = text;
  }
  const std::string& first_error() const { return first_error_; }

 private:
  std::string first_error_;
};

Eigen::Quaterniond rotation_of(const urdf::Pose& pose) {
  return Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z).normalized();
}

// Orientation of `link`'s frame in the root link's frame with every joint at q = 0: the product of the
// joint origins from the root down to the link.
Eigen::Quaterniond root_rotation_of_link(const urdf::LinkConstSharedPtr& link) {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  for (urdf::LinkConstSharedPtr current = link; current && current->parent_joint; current = current->getParent())
    rotation = rotation_of(current->parent_joint->parent_to_joint_origin_transform) * rotation;
  return rotation;
}

std::string format_rad(double value_rad) {
  std::ostringstream text;
  text << value_rad << " rad";
  return text.str();
}

RobotJoint checked_joint(const urdf::ModelInterface& urdf_model, const urdf::Joint& joint,
                         const std::string& urdf_path) {
  RobotJoint robot_joint;
  robot_joint.name = joint.name;
  // urdfdom refuses a revolute joint without <limit>, so limits is set here.
  robot_joint.limits.lower_rad = joint.limits->lower;
  robot_joint.limits.upper_rad = joint.limits->upper;
  robot_joint.limits.velocity_rad_s = joint.limits->velocity;
  robot_joint.limits.effort_nm = joint.limits->effort;
  if (!(robot_joint.limits.lower_rad < robot_joint.limits.upper_rad))
    throw InputError(urdf_path, "joint " + joint.name + ": lower limit " + format_rad(robot_joint.limits.lower_rad) +
                                    " is not below upper limit " + format_rad(robot_joint.limits.upper_rad));
  if (!(robot_joint.limits.velocity_rad_s > 0.0))
    throw InputError(urdf_path, "joint " + joint.name + ": velocity limit must be positive, found " +
                                    std::to_string(robot_joint.limits.velocity_rad_s));

  const Eigen::Vector3d axis(joint.axis.x, joint.axis.y, joint.axis.z);
  if (axis.norm() < kAxisNormMin) throw InputError(urdf_path, "joint " + joint.name + ": axis is zero");
  const Eigen::Quaterniond joint_frame_in_root =
      root_rotation_of_link(urdf_model.getLink(joint.parent_link_name)) *
      rotation_of(joint.parent_to_joint_origin_transform);
  robot_joint.axis_in_root = joint_frame_in_root * axis.normalized();
  return robot_joint;
}

}  // namespace

const RobotJoint* RobotModel::find_joint(std::string_view joint_name) const {
  const auto found = std::find_if(joints.begin(), joints.end(),
                                  [&](const RobotJoint& joint) { return joint.name == joint_name; });
  return found == joints.end() ? nullptr : &*found;
}

UrdfRobot load_urdf(const std::string& urdf_path) {
  const std::string xml = read_text_file(urdf_path);
  urdf::ModelInterfaceSharedPtr urdf_model;
  std::string parse_error;
  {
    CapturedUrdfLog log;
    try {
      urdf_model = urdf::parseURDF(xml);
    } catch (const std::exception& error) {
      parse_error = error.what();
    }
    if (parse_error.empty()) parse_error = log.first_error();
  }
  if (!urdf_model)
    throw InputError(urdf_path, "not a valid URDF: " + (parse_error.empty() ? std::string("urdfdom refused it") : parse_error));

  UrdfRobot robot;
  RobotModel& model = robot.model;
  model.source = urdf_path;
  model.name = urdf_model->getName();
  model.root_link = urdf_model->getRoot()->name;
  // joints_ is a std::map, so the joints come out sorted by name and the model is deterministic.
  for (const auto& [joint_name, joint] : urdf_model->joints_) {
    if (joint->type == urdf::Joint::REVOLUTE) model.joints.push_back(checked_joint(*urdf_model, *joint, urdf_path));
  }
  if (model.joints.empty()) throw InputError(urdf_path, "has no revolute joints");
  // links_ is a std::map too.
  for (const auto& [link_name, link] : urdf_model->links_) {
    for (const urdf::CollisionSharedPtr& collision : link->collision_array) {
      if (!collision || !collision->geometry || collision->geometry->type != urdf::Geometry::BOX) continue;
      const auto& box = static_cast<const urdf::Box&>(*collision->geometry);
      const urdf::Pose& origin = collision->origin;
      CollisionBox shape;
      shape.link = link_name;
      shape.size_m = Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z);
      shape.placement = dynamics::SE3(rotation_of(origin).toRotationMatrix(),
                                      Eigen::Vector3d(origin.position.x, origin.position.y, origin.position.z));
      if (!shape.size_m.allFinite() || !(shape.size_m.minCoeff() > 0.0) || !shape.placement.translation.allFinite())
        throw InputError(urdf_path, "link " + link_name + ": a collision box needs positive, finite sizes and origin");
      model.boxes.push_back(shape);
    }
  }
  robot.multibody = build_multibody(*urdf_model, urdf_path);
  return robot;
}

}  // namespace gait::robot
