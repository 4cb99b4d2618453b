// The simulated AX-12A servos on the physics joints: powered, they hold the robot up for a minute and the
// floor carries its weight; unpowered, it collapses; and a servo holding a known load sags by what the
// compliance model predicts, the load coming from the description's own inverse dynamics.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "gait/dxl.h"
#include "gait/dynamics/rnea.hpp"
#include "gait/physics/servos.hpp"
#include "physics_test_support.hpp"

namespace {

using gait::physics::ServoRig;
using gait::physics::World;
using gait::physics::WorldParameters;

// The robot on the floor in the zero pose with its 18 servos on the bus.
struct Rig {
  const gait::robot::Robot& robot = physics_test::bioloid();
  WorldParameters parameters;
  World world{robot, parameters};
  std::vector<std::uint8_t> ids;
  gait::simbus::Bus bus{ids_of(robot)};
  ServoRig servos{robot, gait::simbus::Ax12Motor{}};

  static std::vector<std::uint8_t> ids_of(const gait::robot::Robot& robot) {
    std::vector<std::uint8_t> out;
    for (const auto& channel : robot.servos.channels) out.push_back(channel.dxl_id);
    return out;
  }
  Rig() {
    ids = ids_of(robot);
    world.place_standing(Eigen::VectorXd::Zero(world.joint_count()));
    servos.power_up(world, bus);
  }
  // WRITE of one word to one servo, as a controller would send it.
  void write_word(std::uint8_t id, std::uint8_t address, std::uint16_t value) {
    const std::uint8_t params[3] = {address, dxl_lo(value), dxl_hi(value)};
    std::array<std::uint8_t, 16> packet{};
    const std::size_t n = dxl_encode(packet.data(), packet.size(), id, DXL_INST_WRITE, params, 3);
    bus.feed(packet.data(), n);
  }
  void hold_zero_pose() {
    for (const auto& channel : robot.servos.channels)
      write_word(channel.dxl_id, AX_GOAL_POSITION, static_cast<std::uint16_t>(std::lround(channel.units_from_rad(0.0))));
  }
  void step() {
    servos.command(world, bus);
    world.step();
    servos.sense(world, bus);
    bus.step(parameters.step_us);
  }
  double normal_force() const {
    double fz = 0.0;
    for (const auto& contact : world.ground_contacts()) fz += contact.force_n.z();
    return fz;
  }
};

// Torque on and holding the zero pose, the robot stands for 60 s: the torso stays upright and at its
// height, and the floor's normal force averages m·g within 0.5 %.
TEST(PhysicsServos, PoweredRobotStandsForAMinuteAndTheFloorCarriesItsWeight) {
  Rig rig;
  rig.hold_zero_pose();
  const double start_height = rig.world.base_placement().translation.z();
  const double weight = rig.world.total_mass_kg() * rig.parameters.gravity_m_s2;
  double force_sum = 0.0;
  int force_samples = 0;
  const int steps = 60 * 1000;
  for (int n = 0; n < steps; ++n) {
    rig.step();
    if (n >= 2000 && n < 4000) {
      force_sum += rig.normal_force();
      ++force_samples;
    }
  }
  const auto base = rig.world.base_placement();
  EXPECT_GT(base.rotation(2, 2), std::cos(0.05)) << "the torso leans";
  EXPECT_GT(base.translation.z(), 0.97 * start_height);
  EXPECT_NEAR(force_sum / force_samples / weight, 1.0, 0.005);
}

// Torque off, the same robot folds at the joints and the torso drops below 70 % of its height.
TEST(PhysicsServos, TorqueOffRobotCollapses) {
  Rig rig;
  const double start_height = rig.world.base_placement().translation.z();
  for (int n = 0; n < 3000; ++n) rig.step();
  EXPECT_LT(rig.world.base_placement().translation.z(), 0.7 * start_height);
}

// A servo holding a known static load sags by the compliance the model predicts: the right shoulder
// holds the arm straight out backward; its load is the gravity torque the description's inverse dynamics give for
// the pose reached; the AX-12A model's steady state is error = slope × load / (stall × V / 12 V) servo
// units, within the sensor's one-unit quantisation and the margin.
TEST(PhysicsServos, ShoulderHoldingTheArmOutSagsByTheCompliance) {
  Rig rig;
  rig.hold_zero_pose();
  const auto& robot = rig.robot;
  const gait::robot::ServoChannel& shoulder = robot.servos.channels.front();  // ID 1, right shoulder pitch
  ASSERT_EQ(shoulder.dxl_id, 1);
  const double goal_rad = gait::kPi / 2;  // arm straight back (pitch axes +y: positive swings backward)
  const auto goal_units = static_cast<std::uint16_t>(std::lround(shoulder.units_from_rad(goal_rad)));
  // The softest slope, so that the sag is several units against the sensor's one-unit steps.
  constexpr std::uint8_t kSlope = 128;
  rig.write_word(shoulder.dxl_id, AX_CW_COMPLIANCE_SLOPE, kSlope | (kSlope << 8));
  rig.write_word(shoulder.dxl_id, AX_GOAL_POSITION, goal_units);
  for (int n = 0; n < 3000; ++n) rig.step();
  // Near its goal the servo hunts between sensor steps, as AX-12As do: the figures are averages.
  const int joint = robot.coordinate_of(shoulder);
  double q_sum = 0.0, torque_sum = 0.0;
  constexpr int kSamples = 2000;
  for (int n = 0; n < kSamples; ++n) {
    rig.step();
    q_sum += rig.world.joint_angle_rad(joint);
    torque_sum += rig.servos.torque_nm(rig.world, 0);
  }
  const double q_rad = q_sum / kSamples;
  const double torque_nm = torque_sum / kSamples;
  EXPECT_NEAR(q_rad, goal_rad, 0.1) << "the arm reached its goal";
  // The load: the static torque on the joint for the configuration the world has.
  const gait::dynamics::Model& model = robot.biped.model;
  gait::dynamics::Data data(model);
  Eigen::VectorXd q = gait::dynamics::neutralConfiguration(model);
  const auto base = rig.world.base_placement();
  q.head<3>() = base.translation;
  const Eigen::Quaterniond orientation(base.rotation);
  q.segment<4>(3) << orientation.x(), orientation.y(), orientation.z(), orientation.w();
  for (int j = 0; j < rig.world.joint_count(); ++j) q[7 + j] = rig.world.joint_angle_rad(j);
  q[7 + joint] = q_rad;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.nv);
  const Eigen::VectorXd& tau = gait::dynamics::rnea(model, data, q, zero, zero);
  const double load_nm = tau[6 + joint];
  EXPECT_GT(std::abs(load_nm), 0.05) << "the arm is a real load";
  EXPECT_NEAR(torque_nm, load_nm, 0.02 * std::abs(load_nm)) << "the drive carries the arm's weight, as the inverse dynamics say";

  const gait::simbus::Ax12Motor motor;
  const double volts = rig.bus.servo(1)->drive(shoulder.units_from_rad(q_rad)).supply_volts;
  const double slope = kSlope;
  const double predicted_error_units = slope * std::abs(load_nm) / (motor.stall_torque_nm * volts / motor.kReferenceVolts);
  const double sag_units = std::abs(goal_units - shoulder.units_from_rad(q_rad));
  EXPECT_GT(predicted_error_units, 4.0) << "a visible sag";
  EXPECT_NEAR(sag_units, predicted_error_units, 1.0);
}

}  // namespace
