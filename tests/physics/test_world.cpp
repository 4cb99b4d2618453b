// The Bullet world is the robot description, not a second model of it: its links sit where the
// description's kinematics put them, it weighs what the URDF says, and standing still the floor carries
// exactly that weight.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "gait/dynamics/kinematics.hpp"
#include "gait/physics/world.hpp"
#include "physics_test_support.hpp"

namespace {

using gait::physics::World;
using gait::physics::WorldParameters;

// Bullet's link transforms after placing a pose agree with the description's forward kinematics for
// random joint angles: the multibody was assembled with the URDF's joint frames, axes and signs.
TEST(PhysicsWorld, BulletLinksSitWhereTheDescriptionsKinematicsPutThem) {
  const auto& robot = physics_test::bioloid();
  World world(robot, WorldParameters{});
  std::mt19937 random(7);
  std::uniform_real_distribution<double> angle(-0.6, 0.6);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd q(world.joint_count());
    for (int j = 0; j < q.size(); ++j) q[j] = angle(random);
    world.place_standing(q);
    for (std::size_t body = 0; body < robot.biped.model.bodies.size(); ++body) {
      const gait::dynamics::SE3 bullet = world.bullet_body_placement(static_cast<int>(body));
      // The description's placement of the body: its frame of the same link.
      const int frame = robot.biped.model.frame_index(robot.biped.model.bodies[body].link_name);
      const gait::dynamics::SE3 ours = world.frame_placement(frame);
      EXPECT_LT((bullet.translation - ours.translation).norm(), 1e-9) << "body " << body << " trial " << trial;
      EXPECT_LT((bullet.rotation - ours.rotation).norm(), 1e-9) << "body " << body << " trial " << trial;
    }
  }
}

// The drives' velocity response to a unit joint impulse, which the world computes from the description's
// mass matrix for all joints at once, is Bullet's own articulated-body response, for random joint angles
// and torso orientations: the drives are solved on Bullet's dynamics, only by a shorter route.
TEST(PhysicsWorld, DriveResponseIsBulletsOwn) {
  const auto& robot = physics_test::bioloid();
  World world(robot, WorldParameters{});
  std::mt19937 random(11);
  std::uniform_real_distribution<double> angle(-0.6, 0.6);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd q(world.joint_count());
    for (int j = 0; j < q.size(); ++j) q[j] = angle(random);
    world.place_standing(q);
    world.tilt(angle(random), angle(random));
    EXPECT_LT(world.drive_response_error(), 1e-12) << "trial " << trial;
  }
}

// The world weighs what the URDF says, and placing the zero pose puts both soles flat on the floor.
TEST(PhysicsWorld, ZeroPoseStandsFlatOnTheFloor) {
  const auto& robot = physics_test::bioloid();
  World world(robot, WorldParameters{});
  EXPECT_NEAR(world.total_mass_kg(), robot.biped.model.total_mass(), 1e-12);
  world.place_standing(Eigen::VectorXd::Zero(world.joint_count()));
  for (const auto& leg : robot.legs) {
    const gait::dynamics::SE3 sole = world.frame_placement(leg.sole_frame);
    EXPECT_NEAR(sole.translation.z(), 0.0, 1e-9);
    EXPECT_NEAR(sole.rotation(2, 2), 1.0, 1e-12);
  }
}

}  // namespace
namespace {

// Weightless and off the floor's reach, every joint's drive turns it at its target velocity: the drive is
// a velocity source behind a damping (torque = damping x (target - velocity)), solved for every joint of
// the tree, not only those whose links carry a collision box.
TEST(PhysicsWorld, EveryJointsDriveTurnsItAtItsTargetVelocity) {
  const auto& robot = physics_test::bioloid();
  WorldParameters parameters;
  parameters.gravity_m_s2 = 0.0;
  World world(robot, parameters);
  world.place_standing(Eigen::VectorXd::Zero(world.joint_count()));
  gait::physics::JointDrive drive;
  drive.engaged = true;
  drive.damping_nm_s_per_rad = 0.243;  // the AX-12A's stall torque over its no-load speed
  drive.target_velocity_rad_s = 0.2;
  for (int n = 0; n < 300; ++n) {
    for (int j = 0; j < world.joint_count(); ++j) world.set_drive(j, drive);
    world.step();
  }
  for (int j = 0; j < world.joint_count(); ++j) {
    EXPECT_NEAR(world.joint_rate_rad_s(j), drive.target_velocity_rad_s, 0.01) << robot.coordinate_name(j);
    EXPECT_LT(std::abs(world.drive_torque_nm(j)), 0.01) << robot.coordinate_name(j);
  }
}

}  // namespace
namespace {

// The contact rows that step() builds with the description's mass matrix (M⁻¹ Jᵀ) are Bullet's own
// (convertMultiBodyContact: Jacobians, responses, rhs, limits, warm start) for random poses, tilted
// or not, over a few steps of settling and rocking on the floor.
TEST(PhysicsWorld, ContactRowsAreBulletsOwn) {
  const auto& robot = physics_test::bioloid();
  World world(robot, WorldParameters{});
  std::mt19937 random(13);
  std::uniform_real_distribution<double> angle(-0.4, 0.4);
  for (int trial = 0; trial < 6; ++trial) {
    Eigen::VectorXd q(world.joint_count());
    for (int j = 0; j < q.size(); ++j) q[j] = trial == 0 ? 0.0 : angle(random);
    world.place_standing(q);
    if (trial % 2 == 1) world.tilt(0.3 * angle(random), 0.3 * angle(random));
    EXPECT_LT(world.contact_row_error(40), 1e-12) << "trial " << trial;
  }
}

}  // namespace
