#pragma once
// One robot leg solved onto three target points by projected Levenberg–Marquardt over host/dynamics'
// forward kinematics: the solver behind the marker IK (eq. 18, marker_ik.cpp) and the task-space
// reference (task_space.cpp), which differ only in the points they aim at. Internal to gait_capture.

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "gait/capture/ik_result.hpp"
#include "gait/common/error.hpp"
#include "gait/dynamics/kinematics.hpp"
#include "gait/robot/robot.hpp"

namespace gait::capture::detail {

constexpr std::size_t kSides = 2;
constexpr int kLegJoints = static_cast<int>(robot::kLegJointCount);
constexpr int kLegTargets = 3;  // three points fix a foot; the marker IK aims knee, ankle and toe
constexpr int kResiduals = 3 * kLegTargets;
constexpr const char* kSideNames[kSides] = {"right", "left"};
// Levenberg–Marquardt damping (m², the units of the cost): start small (Gauss–Newton), grow on a rejected
// step, give up when a step of any useful size no longer lowers the cost.
constexpr double kInitialDamping = 1e-9;
constexpr double kDampingGrowth = 10.0;
constexpr double kMaxDamping = 1e3;
// The leg joints that LegSolverOptions::twist_roll_weight_m2_per_rad2 pulls towards 0: hip twist (first of
// the six) and ankle roll (last).
constexpr std::array<bool, kLegJoints> kTwistOrRoll = {true, false, false, false, false, true};

using Vector3 = Eigen::Vector3d;
using LegVector = Eigen::Matrix<double, kLegJoints, 1>;
using ResidualVector = Eigen::Matrix<double, kResiduals, 1>;
using LegJacobian = Eigen::Matrix<double, kResiduals, kLegJoints>;

struct RobotLeg {
  std::array<int, kLegJoints> q_index{}, v_index{};
  LegVector lower_rad, upper_rad;
  int hip_frame = -1, knee_frame = -1, ankle_frame = -1, sole_frame = -1;
  std::array<int, kLegTargets> frame{};          // the frames of the three target points
  std::array<Vector3, kLegTargets> offset_m{};   // each target point in its frame
  // Each point's distance counts this many times in the residual (1: metres, as eq. 18 has it).
  std::array<double, kLegTargets> target_scale{1.0, 1.0, 1.0};
};

// The leg's joints and frames (from the robot description: hip, knee and ankle at the origins of the hip
// roll's, the knee's and the ankle roll's links); its three target points start at the knee, ankle and sole.
inline RobotLeg robot_leg(const robot::Robot& robot, std::size_t side) {
  const dynamics::Model& multibody = robot.biped.model;
  const robot::Leg& description = robot.legs[side];
  RobotLeg leg;
  for (std::size_t j = 0; j < robot::kLegJointCount; ++j) {
    const auto& body = multibody.bodies[static_cast<std::size_t>(description.joint[j]) + 1];
    leg.q_index[j] = body.idx_q;
    leg.v_index[j] = body.idx_v;
    leg.lower_rad[static_cast<int>(j)] = body.lower_rad;
    leg.upper_rad[static_cast<int>(j)] = body.upper_rad;
  }
  // A body's link is its first frame: the joint's own frame.
  const auto link_frame = [&](robot::LegJoint joint) {
    return multibody.frame_index(multibody.bodies[static_cast<std::size_t>(description.joint[joint]) + 1].link_name);
  };
  leg.hip_frame = link_frame(robot::kHipRoll);
  leg.frame = {link_frame(robot::kKnee), link_frame(robot::kAnkleRoll), description.sole_frame};
  leg.knee_frame = leg.frame[0];
  leg.ankle_frame = leg.frame[1];
  leg.sole_frame = leg.frame[2];
  leg.offset_m = {Vector3::Zero(), Vector3::Zero(), Vector3::Zero()};  // Eigen leaves a default vector unset
  return leg;
}

inline std::array<RobotLeg, kSides> robot_legs(const robot::Robot& robot) {
  return {robot_leg(robot, robot::kRightLeg), robot_leg(robot, robot::kLeftLeg)};
}

// Solves one leg at one frame. The robot's base stays at the identity, so world = robot pelvis frame.
class LegSolver {
 public:
  LegSolver(const dynamics::Model& robot, const RobotLeg& leg, const LegSolverOptions& options)
      : robot_(robot), data_(robot), leg_(leg), options_(options), jacobian_(6, robot.nv) {}

  // The target points' positions at q (whole configuration, only this leg's joints set).
  void evaluate(const LegVector& q, Eigen::VectorXd& q_full, const std::array<Vector3, kLegTargets>& targets, ResidualVector& r,
                LegJacobian* J) {
    for (int j = 0; j < kLegJoints; ++j) q_full[leg_.q_index[static_cast<std::size_t>(j)]] = q[j];
    dynamics::forwardKinematics(robot_, data_, q_full);
    for (int t = 0; t < kLegTargets; ++t) {
      const int frame = leg_.frame[static_cast<std::size_t>(t)];
      const dynamics::SE3Tpl<double> placement = dynamics::framePlacement(robot_, data_, frame);
      const Vector3 offset_world = placement.rotation * leg_.offset_m[static_cast<std::size_t>(t)];
      const double scale = leg_.target_scale[static_cast<std::size_t>(t)];
      r.segment<3>(3 * t) = scale * (placement.translation + offset_world - targets[static_cast<std::size_t>(t)]);
      if (!J) continue;
      dynamics::frameJacobianWorldAligned(robot_, data_, frame, jacobian_);
      // A point fixed at offset_world from the frame origin moves by v + ω × offset_world.
      const Eigen::Matrix3d offset_cross = dynamics::skew(offset_world);
      for (int j = 0; j < kLegJoints; ++j) {
        const int col = leg_.v_index[static_cast<std::size_t>(j)];
        J->block<3, 1>(3 * t, j) = scale * (jacobian_.block<3, 1>(0, col) - offset_cross * jacobian_.block<3, 1>(3, col));
      }
    }
  }

  // Projected Levenberg–Marquardt on |r|² + w |q − q_warm|² + Σ p_j q_j², q clamped into the joint limits.
  LegVector solve(const LegVector& q_warm, Eigen::VectorXd& q_full, const std::array<Vector3, kLegTargets>& targets,
                  std::size_t& iterations) {
    using LegMatrix = Eigen::Matrix<double, kLegJoints, kLegJoints>;
    const double w = options_.warm_start_weight_m2_per_rad2;
    LegVector p = LegVector::Zero();
    for (int j = 0; j < kLegJoints; ++j)
      if (kTwistOrRoll[static_cast<std::size_t>(j)]) p[j] = options_.twist_roll_weight_m2_per_rad2;
    const auto cost_of = [&](const ResidualVector& r, const LegVector& q) {
      return r.squaredNorm() + w * (q - q_warm).squaredNorm() + (p.array() * q.array().square()).sum();
    };
    LegVector q = q_warm.cwiseMax(leg_.lower_rad).cwiseMin(leg_.upper_rad);
    ResidualVector r;
    LegJacobian J;
    evaluate(q, q_full, targets, r, &J);
    double cost = cost_of(r, q);
    double damping = kInitialDamping;
    for (std::size_t it = 0; it < options_.max_iterations && damping < kMaxDamping; ++it) {
      ++iterations;
      const LegVector gradient = J.transpose() * r + w * (q - q_warm) + p.cwiseProduct(q);
      const LegMatrix H = J.transpose() * J + LegMatrix(p.asDiagonal()) + (w + damping) * LegMatrix::Identity();
      const LegVector q_try = (q - H.ldlt().solve(gradient)).cwiseMax(leg_.lower_rad).cwiseMin(leg_.upper_rad);
      ResidualVector r_try;
      evaluate(q_try, q_full, targets, r_try, nullptr);
      const double cost_try = cost_of(r_try, q_try);
      if (!(cost_try < cost)) {
        damping *= kDampingGrowth;
        continue;
      }
      const double step = (q_try - q).cwiseAbs().maxCoeff();
      q = q_try;
      cost = cost_try;
      damping = std::max(kInitialDamping, damping / kDampingGrowth);
      evaluate(q, q_full, targets, r, &J);
      if (step < options_.step_tolerance_rad) break;
    }
    evaluate(q, q_full, targets, r, nullptr);
    last_residual_ = r;
    return q;
  }

  const ResidualVector& last_residual() const { return last_residual_; }

 private:
  const dynamics::Model& robot_;
  dynamics::Data data_;
  const RobotLeg& leg_;
  const LegSolverOptions& options_;
  Eigen::MatrixXd jacobian_;
  ResidualVector last_residual_ = ResidualVector::Zero();
};

// Fills a MarkerIkResult frame by frame: joint names and target names up front, then each frame's two
// solved legs, and the per-target rms once every frame is in.
class IkResultRecorder {
 public:
  IkResultRecorder(MarkerIkResult& result, const robot::Robot& robot,
                   const std::array<const char*, kLegTargets>& target_names)
      : result_(result) {
    for (const robot::Leg& leg : robot.legs)
      for (int coordinate : leg.joint) result_.joint_names.push_back(robot.coordinate_name(coordinate));
    result_.frames_at_limit.assign(result_.joint_names.size(), 0);
    for (std::size_t s = 0; s < kSides; ++s)
      for (const char* target : target_names) result_.targets.push_back({std::string(kSideNames[s]) + " " + target, 0.0, 0.0, 0});
    sum_squares_.assign(result_.targets.size(), 0.0);
  }

  // Leg `s` of frame `k` (right first): its solution and the (scaled) residual it left.
  void add_leg(std::size_t s, std::size_t k, const RobotLeg& leg, const LegVector& q, const ResidualVector& r) {
    for (int t = 0; t < kLegTargets; ++t) {
      const double distance_m = r.segment<3>(3 * t).norm() / leg.target_scale[static_cast<std::size_t>(t)];
      const std::size_t i = s * kLegTargets + static_cast<std::size_t>(t);
      TargetResidual& target = result_.targets[i];
      sum_squares_[i] += distance_m * distance_m;
      if (distance_m > target.max_m) {
        target.max_m = distance_m;
        target.max_frame = k;
      }
      frame_squares_ += distance_m * distance_m;
    }
    for (int j = 0; j < kLegJoints; ++j) {
      q_frame_.push_back(q[j]);
      if (q[j] <= leg.lower_rad[j] + kOnLimit_rad || q[j] >= leg.upper_rad[j] - kOnLimit_rad)
        ++result_.frames_at_limit[s * kLegJoints + static_cast<std::size_t>(j)];
    }
    if (s + 1 < kSides) return;
    result_.q_rad.push_back(std::move(q_frame_));
    q_frame_.clear();
    result_.rms_residual_m.push_back(std::sqrt(frame_squares_ / static_cast<double>(kSides * kLegTargets)));
    frame_squares_ = 0.0;
  }

  void finish() {
    const double frames = static_cast<double>(result_.q_rad.size());
    for (std::size_t i = 0; i < result_.targets.size(); ++i)
      result_.targets[i].rms_m = frames == 0.0 ? 0.0 : std::sqrt(sum_squares_[i] / frames);
  }

 private:
  // A joint this close to a limit counts as on it.
  static constexpr double kOnLimit_rad = 1e-9;
  MarkerIkResult& result_;
  std::vector<double> sum_squares_, q_frame_;
  double frame_squares_ = 0.0;
};

}  // namespace gait::capture::detail
