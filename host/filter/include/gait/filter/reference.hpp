#pragma once
/// \file
/// The filter's reference: the kinematic retarget of the human stride, re-timed to the filter's step.
/// The human cycle's phase 0 is the right heel strike and its left leg repeats the right leg half a
/// stride later, so phases [0, ½) of the stride are the right-stance step of the paper's step model and
/// its end is the mirror image of its start, as the step model requires.

#include <array>
#include <vector>

#include "gait/filter/step_problem.hpp"
#include "gait/retarget/retarget.hpp"

namespace gait::filter {

class RetargetReference {
 public:
  /// \param[in] step_s the filter's step T: the retarget's stride is stretched to 2T.
  /// Throws std::invalid_argument if a model joint has no trajectory.
  /// \param[in] crouch_rad knee flexion added to the human's, with the hip and ankle pitch turned back by
  /// half of it each (crouchOffset), so the torso and soles keep their attitude and only the hips sink:
  /// the robot's posture, which the human's straight knees do not give it.
  RetargetReference(const retarget::RobotTrajectory& trajectory, const robot::Robot& robot, double step_s,
                    double crouch_rad = 0.0);

  double step_s() const { return step_s_; }
  /// Retarget time per filter time: retarget stride / (2T).
  double time_scale() const { return time_scale_; }
  /// q_ref of filtered joint j (filteredCoordinates() order) at t in [0, T] of the right-stance step.
  double leg(int leg_joint, double t_s) const;
  ReferenceFn step_function() const;
  /// The whole reference stride (both steps) at stride time t in [0, 2T): q, q̇, q̈ in model order.
  void state(double t_s, double* q_b, double* qd_b, double* qdd_b) const;
  int joint_count() const { return static_cast<int>(splines_.size()); }

 private:
  double step_s_;
  double time_scale_;
  std::vector<const retarget::PeriodicSpline*> splines_;  // model order
  std::array<int, kFilteredJointCount> leg_model_index_{};
  std::vector<double> offset_rad_;  // model order: the crouch
};

/// The crouch direction: a leg joint's share of a crouch of knee flexion c is crouchOffset(joint) · c
/// (hip pitch and ankle pitch −½, knee 1, the rest 0), which keeps the torso and the sole parallel.
double crouchOffset(robot::LegJoint joint);

}  // namespace gait::filter
