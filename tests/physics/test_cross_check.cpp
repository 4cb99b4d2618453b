// The physics against the project's own contact-constrained inverse dynamics (the library behind
// `gaitc dynamics`), on the same trajectory: a slow lateral sway, both feet flat. Quasi-static, the floor's
// total force and the centre of pressure the physics measures must be what the inverse dynamics computes
// from the joint angles the physics realised: ZMP within 2 mm, ground reaction within 2 %.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "gait/dynamics/contact.hpp"
#include "gait/dynamics/kinematics.hpp"
#include "gait/physics/check.hpp"
#include "gait/table/writer.hpp"
#include "physics_test_support.hpp"

namespace {

constexpr double kSwayPeriodS = 5.0;   // 0.2 Hz
constexpr double kSwayAmplitudeRad = 0.1;
constexpr double kKeyStepS = 0.25;
constexpr int kDerivativeHalfWindow = 3;  // samples at 125 Hz
constexpr int kCompareHalfWindow = 31;    // +-0.25 s

// Hip roll and ankle roll of both legs turned together: the legs lean as a parallelogram, the torso
// stays upright and moves sideways over flat feet. Positive roll moves a leg outward on both sides
// (the URDF's mirror convention), so the left leg leans the way the right one does with the opposite sign.
gait::table::Table sway_table(const gait::robot::Robot& robot) {
  std::vector<gait::table::Key> keys;
  const double omega = 2.0 * gait::kPi / kSwayPeriodS;
  for (double t = 0.0; t < kSwayPeriodS - 1e-9; t += kKeyStepS) {
    gait::table::Key key;
    key.time_us = static_cast<std::uint32_t>(std::lround(t * 1e6));
    key.q_rad.assign(robot.servos.channels.size(), 0.0);
    key.qd_rad_s.assign(robot.servos.channels.size(), 0.0);
    const double phi = kSwayAmplitudeRad * std::sin(omega * t), phid = kSwayAmplitudeRad * omega * std::cos(omega * t);
    for (std::size_t k = 0; k < robot.servos.channels.size(); ++k) {
      const int m = robot.coordinate_of(robot.servos.channels[k]);
      for (std::size_t side = 0; side < gait::robot::kLegCount; ++side) {
        const double sign = side == gait::robot::kRightLeg ? -1.0 : 1.0;
        if (m == robot.legs[side].joint[gait::robot::kHipRoll]) {
          key.q_rad[k] = sign * phi;
          key.qd_rad_s[k] = sign * phid;
        }
        if (m == robot.legs[side].joint[gait::robot::kAnkleRoll]) {
          key.q_rad[k] = -sign * phi;
          key.qd_rad_s[k] = -sign * phid;
        }
      }
    }
    keys.push_back(key);
  }
  return gait::table::Table(gait::table::write_looping_table(keys, static_cast<std::uint32_t>(kSwayPeriodS * 1e6),
                                                             robot.servos, {8000, "sway"}),
                            "sway.gtbl");
}

TEST(PhysicsCrossCheck, QuasiStaticSwayMatchesTheInverseDynamics) {
  const auto& robot = physics_test::bioloid();
  gait::physics::CheckOptions options;
  options.strides = 1;
  options.hold_after_s = 0.0;
  const auto result = gait::physics::run_open_loop_check(robot, sway_table(robot), options);
  ASSERT_TRUE(result.walked()) << result.fall_reason;

  const auto& trace = result.trace;
  const double dt = 1.0 / options.trace_rate_hz;
  const gait::dynamics::Model& model = robot.biped.model;
  const int nj = robot.joint_count();
  // The realised joint angles, smoothed over a short window (the servos hunt by a sensor step), and
  // their central differences.
  auto smoothed_q = [&](std::size_t i) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(nj);
    for (int d = -kDerivativeHalfWindow; d <= kDerivativeHalfWindow; ++d)
      q += Eigen::Map<const Eigen::VectorXd>(trace[i + d].q_rad.data(), nj);
    return Eigen::VectorXd(q / (2 * kDerivativeHalfWindow + 1));
  };

  // The inverse dynamics at every sample, from the realised motion. The inputs are measured, not
  // planned: the soles are flat and still within 2 mm, 0.02 rad and 0.02 m/s.
  gait::dynamics::ContactData contact(model);
  gait::dynamics::Data data(model);
  const gait::dynamics::ContactTolerances tolerances{2e-3, 2e-2, 2e-2, 1.0};
  std::vector<Eigen::Vector3d> computed_force(trace.size(), Eigen::Vector3d::Zero());
  std::vector<Eigen::Vector2d> computed_zmp(trace.size(), Eigen::Vector2d::Zero());
  for (std::size_t i = kDerivativeHalfWindow + 1; i + kDerivativeHalfWindow + 1 < trace.size(); ++i) {
    const Eigen::VectorXd q = smoothed_q(i);
    const Eigen::VectorXd qd = (smoothed_q(i + 1) - smoothed_q(i - 1)) / (2 * dt);
    const Eigen::VectorXd qdd = (smoothed_q(i + 1) - 2 * q + smoothed_q(i - 1)) / (dt * dt);
    // Where the physics has the right sole: the world frame of both.
    Eigen::VectorXd full = gait::dynamics::neutralConfiguration(model);
    const gait::physics::TraceSample& s = trace[i];
    full.head<3>() = s.base.translation;
    const Eigen::Quaterniond orientation(s.base.rotation);
    full.segment<4>(3) << orientation.x(), orientation.y(), orientation.z(), orientation.w();
    full.tail(nj) = q;
    gait::dynamics::forwardKinematics(model, data, full);
    gait::dynamics::SE3 right_sole = gait::dynamics::framePlacement(model, data, robot.biped.right_sole);
    right_sole.translation.z() = 0.0;
    const auto& solution = gait::dynamics::contactInverseDynamics(robot.biped, contact, gait::dynamics::Support::kDouble,
                                                                  right_sole, q, qd, qdd, tolerances);
    computed_force[i] = solution.right.wrench_world.head<3>() + solution.left.wrench_world.head<3>();
    computed_zmp[i] = solution.zmp_world_m.head<2>();
  }

  // Both sides averaged over the same +-0.25 s: the servos' hunting shakes the robot (a real vibration,
  // absent from the smooth motion the inverse dynamics is given), and a 0.2 Hz sway barely changes over
  // that window (its amplitude shrinks by 1.6 %).
  const double weight = model.total_mass() * options.world.gravity_m_s2;
  double worst_zmp_m = 0.0, worst_force = 0.0;
  int compared = 0;
  constexpr int w = kCompareHalfWindow;
  for (std::size_t i = w + kDerivativeHalfWindow + 1; i + w + kDerivativeHalfWindow + 1 < trace.size(); ++i) {
    if (trace[i].t_s < 0.5 || trace[i].t_s > kSwayPeriodS - 0.5) continue;
    Eigen::Vector3d measured_force = Eigen::Vector3d::Zero(), force = Eigen::Vector3d::Zero();
    Eigen::Vector2d measured_zmp = Eigen::Vector2d::Zero(), zmp = Eigen::Vector2d::Zero();
    for (int d = -w; d <= w; ++d) {
      const gait::physics::TraceSample& s = trace[i + d];
      ASSERT_TRUE(s.zmp_valid);
      measured_force += s.floor_force_n;
      measured_zmp += s.zmp_m;
      force += computed_force[i + d];
      zmp += computed_zmp[i + d];
    }
    const double n = 2 * w + 1;
    worst_zmp_m = std::max(worst_zmp_m, ((measured_zmp - zmp) / n).norm());
    worst_force = std::max(worst_force, ((measured_force - force) / n).norm() / weight);
    ++compared;
  }
  EXPECT_GT(compared, 300);
  std::printf("sway: worst ZMP difference %.2f mm, worst ground-reaction difference %.2f %% of the weight\n",
              1e3 * worst_zmp_m, 100.0 * worst_force);
  EXPECT_LT(worst_zmp_m, 0.002);
  EXPECT_LT(worst_force, 0.02);
  // And the sway is real: the centre of pressure crosses most of the way between the feet.
  double zmp_min = 1.0, zmp_max = -1.0;
  for (const auto& s : trace)
    if (s.t_s > 0.0 && s.zmp_valid) zmp_min = std::min(zmp_min, s.zmp_m.y()), zmp_max = std::max(zmp_max, s.zmp_m.y());
  EXPECT_GT(zmp_max - zmp_min, 0.02);
}

}  // namespace
