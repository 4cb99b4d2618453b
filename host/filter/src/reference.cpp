#include "gait/filter/reference.hpp"

#include <stdexcept>

namespace gait::filter {

RetargetReference::RetargetReference(const retarget::RobotTrajectory& trajectory, const robot::Robot& robot,
                                     double step_s, double crouch_rad)
    : step_s_(step_s), time_scale_(trajectory.period_s / (2.0 * step_s)), leg_model_index_(filteredCoordinates(robot)) {
  const dynamics::Model& model = robot.biped.model;
  if (!(step_s > 0.0)) throw std::invalid_argument("the step time must be positive");
  splines_.resize(model.bodies.size() - 1, nullptr);
  for (std::size_t i = 1; i < model.bodies.size(); ++i) {
    for (const retarget::JointTrajectory& joint : trajectory.joints)
      if (joint.joint == model.bodies[i].joint_name) splines_[i - 1] = &joint.spline;
    if (splines_[i - 1] == nullptr)
      throw std::invalid_argument("the retarget of " + trajectory.source + " has no trajectory for " +
                                  model.bodies[i].joint_name);
  }
  offset_rad_.assign(splines_.size(), 0.0);
  for (int j = 0; j < kFilteredJointCount; ++j) offset_rad_[leg_model_index_[j]] = crouchOffset(legJointOf(j)) * crouch_rad;
}

double crouchOffset(robot::LegJoint joint) {
  switch (joint) {
    case robot::kHipPitch:
    case robot::kAnklePitch: return -0.5;
    case robot::kKnee: return 1.0;
    default: return 0.0;
  }
}

double RetargetReference::leg(int leg_joint, double t_s) const {
  const int m = leg_model_index_[leg_joint];
  return splines_[m]->position(t_s * time_scale_) + offset_rad_[m];
}

ReferenceFn RetargetReference::step_function() const {
  return [this](int leg_joint, double t_s) { return leg(leg_joint, t_s); };
}

void RetargetReference::state(double t_s, double* q_b, double* qd_b, double* qdd_b) const {
  const double u = t_s * time_scale_;
  for (std::size_t m = 0; m < splines_.size(); ++m) {
    q_b[m] = splines_[m]->position(u) + offset_rad_[m];
    qd_b[m] = splines_[m]->velocity(u) * time_scale_;
    qdd_b[m] = splines_[m]->acceleration(u) * time_scale_ * time_scale_;
  }
}

}  // namespace gait::filter
