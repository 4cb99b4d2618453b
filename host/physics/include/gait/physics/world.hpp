#pragma once
/// \file
/// The physics world of the check: the robot as a Bullet btMultiBody (double precision), built from the
/// one robot description — the URDF's masses, inertias, joints, joint limits and box collision shapes —
/// on a flat floor with Coulomb friction, stepped at a fixed step. Each joint is moved only by its drive
/// (servos.hpp puts the AX-12A model there): a velocity source behind a damping, solved implicitly with
/// the contacts, so the servo's torque–speed line holds exactly at every step.
///
/// Contact model (Bullet's multibody sequential-impulse solver): rigid boxes on a rigid floor, friction
/// coefficient WorldParameters::friction for every robot box (Bullet multiplies the two bodies'
/// coefficients; the floor's is 1), no restitution, penetration corrected by `contact_erp` per step
/// (Bullet's default 0.2), contact points kept within Bullet's default breaking threshold, each contact's
/// normal impulse warm-started from its last step (Bullet's articulated warm starting). Only the
/// robot's boxes touch the floor (the torso and the feet on the Bioloid model); the links do not touch
/// each other.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "gait/dynamics/spatial.hpp"
#include "gait/robot/robot.hpp"

namespace gait::physics {

struct WorldParameters {
  std::uint32_t step_us = 1000;  ///< fixed physics step: 1 kHz
  double friction = 0.5;         ///< Coulomb coefficient between the robot's boxes and the floor
  double contact_erp = 0.2;      ///< share of a penetration removed per step
  /// Sequential-impulse sweeps per step, the contacts' normal rows warm-started from the last step. Ten
  /// pass every tests/physics tolerance; five let the stock Init page fall within its minute, and ten
  /// without the warm start let standing creep 5.4 mm sideways in a minute (bench/physics).
  int solver_iterations = 10;
  double gravity_m_s2 = 9.81;
};

/// What moves one joint during the next step: torque = damping × (target_velocity − joint velocity),
/// evaluated at the end of the step (implicitly), kept within [min_torque, max_torque]. Not engaged: no
/// torque at all (torque off, or a backlash gap open).
struct JointDrive {
  bool engaged = false;
  double target_velocity_rad_s = 0.0;
  double damping_nm_s_per_rad = 0.0;
  double min_torque_nm = -1e9;
  double max_torque_nm = 1e9;
};

/// One point where the robot touches the floor, after a step.
struct GroundContact {
  int body = 0;                 ///< the multibody body (0: the base)
  Eigen::Vector3d point_m;      ///< on the floor, world frame
  Eigen::Vector3d force_n;      ///< the floor's force on the robot: normal and friction
};

class World {
 public:
  World(const robot::Robot& robot, const WorldParameters& parameters);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  int joint_count() const;
  double step_s() const;
  std::uint64_t time_us() const { return time_us_; }
  const WorldParameters& parameters() const { return parameters_; }

  /// Puts the robot at rest with joint angles q_rad: the base turned so that the right sole is level, then
  /// lowered until the lowest box touches the floor (soles flat for a double-support pose).
  void place_standing(const Eigen::VectorXd& q_rad);
  /// Tilts the placed robot about the world x (roll) and y (pitch) axes through the lowest box corner's
  /// ground point, keeping it on the floor (a perturbation of the start).
  void tilt(double roll_rad, double pitch_rad);

  void set_drive(int joint, const JointDrive& drive);
  /// A force on the base's centre of mass during the next step only (a push: impulse = force × step).
  void push_base(const Eigen::Vector3d& force_n);
  /// Advances one step; drives, limits and contacts are solved together.
  void step();

  double joint_angle_rad(int joint) const;
  double joint_rate_rad_s(int joint) const;
  /// The drive's torque in the last step.
  double drive_torque_nm(int joint) const;
  /// The torso (root link) frame in the world, and its angular velocity in its own frame.
  dynamics::SE3 base_placement() const;
  Eigen::Vector3d base_angular_velocity_local() const;
  Eigen::Vector3d base_linear_velocity() const;
  /// The world placement of a frame of the robot description (e.g. a sole frame).
  dynamics::SE3 frame_placement(int frame) const;
  Eigen::Vector3d center_of_mass_m() const;
  /// A body's placement as Bullet has it (its link transform), for checking the multibody against the
  /// description's own kinematics (frame_placement).
  dynamics::SE3 bullet_body_placement(int body) const;
  /// How far the drives' velocity responses to a unit joint impulse, as step() computes them from the
  /// description's mass matrix, are from Bullet's own (btMultiBody::calcAccelerationDeltasMultiDof) in
  /// the current state: the largest difference relative to the largest entry, over every joint. For
  /// checking that the two routes solve the same dynamics.
  double drive_response_error() const;
  /// Steps `steps` times, each contact row built both by step()'s own route (the response M⁻¹ Jᵀ from
  /// the description's mass matrix) and by Bullet's (convertMultiBodyContact): the largest relative
  /// difference over every field of every row (the velocity responses relative to their row's largest
  /// entry); infinity when no row was compared. Bullet's copy is discarded, so the motion is step()'s.
  double contact_row_error(int steps);
  /// Floor contacts of the last step.
  const std::vector<GroundContact>& ground_contacts() const { return contacts_; }
  double total_mass_kg() const { return total_mass_kg_; }

 private:
  struct Bullet;
  void update_drive_response() const;
  void collect_contacts();

  const robot::Robot& robot_;
  WorldParameters parameters_;
  std::unique_ptr<Bullet> bullet_;
  std::vector<GroundContact> contacts_;
  std::uint64_t time_us_ = 0;
  double total_mass_kg_ = 0.0;
};

}  // namespace gait::physics
