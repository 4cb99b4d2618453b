// The horn's motion model: constant-speed slew toward Goal Position at Moving Speed, capped by the
// AX-12A's no-load speed (59 rpm at 12 V, scaled with the supply), only while torque drives it.
// Expected positions are worked out here in degrees, independently of the model's unit constants.
#include <gtest/gtest.h>

#include <cstdint>

#include "gait/dxl.h"
#include "gait/simbus/ax12.hpp"
#include "gait/simbus/bus.hpp"
#include "simbus_test_support.hpp"

namespace gait::simbus {
namespace {

using test::round_trip;
using test::write_byte;
using test::write_word;

constexpr std::uint8_t kId = 1;
constexpr std::uint8_t kTwelveVoltsDv = 120;
constexpr double kUnitsPerDegree = 1023.0 / 300.0;
// 59 rpm x 360 deg / 60 s.
constexpr double kNoLoadDegreesPerSecondAt12V = 354.0;
constexpr std::uint32_t kHundredMsUs = 100'000;
// Present Speed bit 10: clockwise (e-manual ax-12a.md, Present Speed).
constexpr std::uint16_t kClockwiseBit = 1u << 10;

class Ax12Motion : public ::testing::Test {
 protected:
  Ax12Motion() : bus_({kId}), servo_(*bus_.servo(kId)) { servo_.set_present_voltage_decivolts(kTwelveVoltsDv); }
  Bus bus_;
  Ax12& servo_;
};

// Moving Speed 0 means full speed: 354 deg/s at 12 V, so 100 ms covers 35.4 deg of a 300-unit move.
TEST_F(Ax12Motion, MovingSpeedZeroRunsAtNoLoadSpeed) {
  round_trip(bus_, write_word(kId, AX_GOAL_POSITION, 812));
  bus_.step(kHundredMsUs);
  EXPECT_NEAR(servo_.present_position(), 512 + kNoLoadDegreesPerSecondAt12V * 0.1 * kUnitsPerDegree, 1.0);
  EXPECT_TRUE(servo_.moving());
  bus_.step(2 * kHundredMsUs);
  EXPECT_EQ(servo_.present_position(), 812);
  EXPECT_FALSE(servo_.moving());
  EXPECT_EQ(servo_.read_word(AX_PRESENT_SPEED), 0);
}

// Moving Speed 300 is 33.3 rpm = 199.8 deg/s; Present Speed reads back 300 counter-clockwise.
TEST_F(Ax12Motion, MovingSpeedSetsTheSlewRate) {
  round_trip(bus_, write_word(kId, AX_MOVING_SPEED, 300));
  round_trip(bus_, write_word(kId, AX_GOAL_POSITION, 812));
  bus_.step(kHundredMsUs);
  EXPECT_NEAR(servo_.present_position(), 512 + 199.8 * 0.1 * kUnitsPerDegree, 1.0);
  EXPECT_EQ(servo_.read_word(AX_PRESENT_SPEED), 300);
}

// Present Speed flags clockwise motion (position decreasing) with bit 10.
TEST_F(Ax12Motion, ClockwiseMotionSetsTheDirectionBit) {
  round_trip(bus_, write_word(kId, AX_MOVING_SPEED, 300));
  round_trip(bus_, write_word(kId, AX_GOAL_POSITION, 212));
  bus_.step(kHundredMsUs);
  EXPECT_EQ(servo_.read_word(AX_PRESENT_SPEED), kClockwiseBit | 300);
  EXPECT_LT(servo_.present_position(), 512);
}

// Moving Speed above the motor's capability (1023 = 114 rpm) is capped at the no-load speed.
TEST_F(Ax12Motion, SpeedIsCappedByTheMotor) {
  round_trip(bus_, write_word(kId, AX_MOVING_SPEED, 1023));
  round_trip(bus_, write_word(kId, AX_GOAL_POSITION, 1000));
  bus_.step(kHundredMsUs);
  EXPECT_NEAR(servo_.present_position(), 512 + kNoLoadDegreesPerSecondAt12V * 0.1 * kUnitsPerDegree, 1.0);
}

// No-load speed scales with the supply: at 6.0 V the horn moves half as far as at 12 V.
TEST_F(Ax12Motion, NoLoadSpeedScalesWithVoltage) {
  servo_.set_present_voltage_decivolts(kTwelveVoltsDv / 2);
  round_trip(bus_, write_word(kId, AX_GOAL_POSITION, 1000));
  bus_.step(kHundredMsUs);
  EXPECT_NEAR(servo_.present_position(), 512 + kNoLoadDegreesPerSecondAt12V / 2 * 0.1 * kUnitsPerDegree, 1.0);
}

// With the torque off the horn stays where it is and Moving reads 0.
TEST_F(Ax12Motion, TorqueOffHoldsStill) {
  round_trip(bus_, write_word(kId, AX_GOAL_POSITION, 812));
  round_trip(bus_, write_byte(kId, AX_TORQUE_ENABLE, 0));
  bus_.step(kHundredMsUs);
  EXPECT_EQ(servo_.present_position(), 512);
  EXPECT_FALSE(servo_.moving());
}

// Many short steps give the same trajectory as one long one, so the caller's tick does not matter.
TEST_F(Ax12Motion, StepSizeDoesNotChangeTheTrajectory) {
  Bus coarse({kId});
  coarse.servo(kId)->set_present_voltage_decivolts(kTwelveVoltsDv);
  round_trip(bus_, write_word(kId, AX_GOAL_POSITION, 900));
  round_trip(coarse, write_word(kId, AX_GOAL_POSITION, 900));
  constexpr std::uint32_t kTicks = 100;
  for (std::uint32_t i = 0; i < kTicks; ++i) bus_.step(kHundredMsUs / kTicks);
  coarse.step(kHundredMsUs);
  EXPECT_EQ(servo_.present_position(), coarse.servo(kId)->present_position());
}

// A horn back-driven with the torque off takes the goal along, so enabling torque does not make it jump.
TEST_F(Ax12Motion, BackDrivenHornDoesNotJumpWhenTorqueComesOn) {
  servo_.set_present_position(300);
  EXPECT_EQ(servo_.goal_position(), 300);
  round_trip(bus_, write_byte(kId, AX_TORQUE_ENABLE, 1));
  bus_.step(kHundredMsUs);
  EXPECT_EQ(servo_.present_position(), 300);
}

}  // namespace
}  // namespace gait::simbus
