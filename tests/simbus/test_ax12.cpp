// The simulated AX-12A as the controller sees it: instruction bytes in, status bytes out. Expected
// packets are written out byte for byte; the ROBOTIS e-manual's own examples are used where it has one.
#include <gtest/gtest.h>

#include <cstdint>

#include "gait/dxl.h"
#include "gait/simbus/ax12.hpp"
#include "gait/simbus/bus.hpp"
#include "simbus_test_support.hpp"

namespace gait::simbus {
namespace {

using test::Bytes;
using test::round_trip;
using test::instruction;
using test::read;
using test::write_byte;
using test::write_word;

constexpr std::uint8_t kId = 1;
// Return Delay Time 250 (factory) x 2 us.
constexpr std::uint32_t kFactoryReturnDelayUs = 500;

// --- control table ---------------------------------------------------------------------------------

// A fresh servo's 50-byte control table holds the e-manual's initial values at every address.
TEST(Ax12ControlTable, FactoryTableMatchesTheManual) {
  Bus bus({kId});
  const Bytes reply = round_trip(bus, read(kId, AX_MODEL_NUMBER, AX_CONTROL_TABLE_BYTES));
  const Bytes expected_table = {
      12,  0,    // 0 Model Number 12
      24,        // 2 Firmware Version (simulator's choice, the manual gives none)
      1,         // 3 ID
      1,         // 4 Baud Rate 1 = 1 Mbps
      250,       // 5 Return Delay Time 250 = 500 us
      0,   0,    // 6 CW Angle Limit 0
      0xFF, 0x03,  // 8 CCW Angle Limit 1023
      0,         // 10 reserved
      70,        // 11 Temperature Limit 70 C
      60,        // 12 Min Voltage Limit 6.0 V
      140,       // 13 Max Voltage Limit 14.0 V
      0xFF, 0x03,  // 14 Max Torque 1023
      2,         // 16 Status Return Level 2
      36,        // 17 Alarm LED 36
      36,        // 18 Alarm Shutdown 36
      0,   0,    0, 0, 0,  // 19..23 reserved
      0,         // 24 Torque Enable
      0,         // 25 LED
      1,   1,    // 26, 27 Compliance Margins
      32,  32,   // 28, 29 Compliance Slopes
      0x00, 0x02,  // 30 Goal Position = Present Position at power up (512)
      0,   0,    // 32 Moving Speed
      0xFF, 0x03,  // 34 Torque Limit copied from Max Torque
      0x00, 0x02,  // 36 Present Position 512
      0,   0,    // 38 Present Speed
      0,   0,    // 40 Present Load
      111,       // 42 Present Voltage 11.1 V
      25,        // 43 Present Temperature 25 C
      0,         // 44 Registered
      0,         // 45 reserved
      0,         // 46 Moving
      0,         // 47 Lock
      32,  0,    // 48 Punch 32
  };
  ASSERT_EQ(expected_table.size(), AX_CONTROL_TABLE_BYTES);
  EXPECT_EQ(reply, test::status(kId, 0, expected_table));
}

// Torque Limit takes the value of Max Torque when the servo powers up, not when Max Torque is written.
TEST(Ax12ControlTable, TorqueLimitIsCopiedFromMaxTorqueAtPowerUp) {
  Bus bus({kId});
  round_trip(bus, write_word(kId, AX_MAX_TORQUE, 512));
  EXPECT_EQ(bus.servo(kId)->read_word(AX_TORQUE_LIMIT), 1023);
  bus.servo(kId)->power_cycle();
  EXPECT_EQ(bus.servo(kId)->read_word(AX_TORQUE_LIMIT), 512);
  EXPECT_EQ(bus.servo(kId)->read_word(AX_MAX_TORQUE), 512);  // EEPROM survives the power cycle
}

// --- PING ------------------------------------------------------------------------------------------

// The e-manual's PING example gets the e-manual's status packet, after the factory 500 us delay.
TEST(Ax12Ping, ManualExample) {
  Bus bus;
  const std::vector<StatusPacket> replies = bus.feed(Bytes{0xFF, 0xFF, 0x01, 0x02, 0x01, 0xFB});
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(replies[0].bytes, (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x00, 0xFC}));
  EXPECT_EQ(replies[0].id, 1);
  EXPECT_EQ(replies[0].return_delay_us, kFactoryReturnDelayUs);
}

// DynamixelSDK's ping() follows PING with READ(0, 2); the answer carries model number 12.
TEST(Ax12Ping, ModelNumberReadForTheSdk) {
  Bus bus;
  EXPECT_EQ(round_trip(bus, Bytes{0xFF, 0xFF, 0x01, 0x04, 0x02, 0x00, 0x02, 0xF6}),
            (Bytes{0xFF, 0xFF, 0x01, 0x04, 0x00, 0x0C, 0x00, 0xEE}));
}

// An ID nobody has gets no answer (the controller times out).
TEST(Ax12Ping, UnknownIdIsSilent) {
  Bus bus;
  EXPECT_TRUE(round_trip(bus, instruction(30, DXL_INST_PING)).empty());
}

// --- READ ------------------------------------------------------------------------------------------

// The e-manual's READ example (Present Temperature of ID 1 at 32 C) gets its documented reply.
TEST(Ax12Read, ManualExample) {
  Bus bus;
  bus.servo(kId)->set_present_temperature_celsius(32);
  EXPECT_EQ(round_trip(bus, Bytes{0xFF, 0xFF, 0x01, 0x04, 0x02, 0x2B, 0x01, 0xCC}),
            (Bytes{0xFF, 0xFF, 0x01, 0x03, 0x00, 0x20, 0xDB}));
}

// A READ running past address 49 is a Range error and returns no data.
TEST(Ax12Read, PastTheTableEndIsARangeError) {
  Bus bus;
  EXPECT_EQ(round_trip(bus, read(kId, AX_PUNCH, 3)), (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x08, 0xF4}));
}

// A READ of zero bytes is a Range error.
TEST(Ax12Read, ZeroLengthIsARangeError) {
  Bus bus;
  EXPECT_EQ(round_trip(bus, read(kId, AX_GOAL_POSITION, 0)), (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x08, 0xF4}));
}

// A READ without exactly two parameters is malformed: Instruction error.
TEST(Ax12Read, WrongParameterCountIsAnInstructionError) {
  Bus bus;
  EXPECT_EQ(round_trip(bus, instruction(kId, DXL_INST_READ, {AX_GOAL_POSITION})),
            (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x40, 0xBC}));
}

// --- WRITE -----------------------------------------------------------------------------------------

// The e-manual's checksum example writes 17.0 V to Max Voltage Limit, above its 16.0 V range: a real
// AX-12A refuses it with a Range error and keeps both limits.
TEST(Ax12Write, ManualChecksumExampleIsOutOfRange) {
  Bus bus;
  EXPECT_EQ(round_trip(bus, Bytes{0xFF, 0xFF, 0x01, 0x05, 0x03, 0x0C, 0x64, 0xAA, 0xDC}),
            (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x08, 0xF4}));
  EXPECT_EQ(bus.servo(kId)->read_byte(AX_MIN_VOLTAGE_LIMIT), 60);
  EXPECT_EQ(bus.servo(kId)->read_byte(AX_MAX_VOLTAGE_LIMIT), 140);
}

// The old AX-12 manual's Example 13 (Max Torque 0x1FF on ID 0) is accepted and acknowledged.
TEST(Ax12Write, ManualMaxTorqueExample) {
  Bus bus({0});
  EXPECT_EQ(round_trip(bus, Bytes{0xFF, 0xFF, 0x00, 0x05, 0x03, 0x0E, 0xFF, 0x01, 0xE9}),
            (Bytes{0xFF, 0xFF, 0x00, 0x02, 0x00, 0xFD}));
  EXPECT_EQ(bus.servo(0)->read_word(AX_MAX_TORQUE), 0x1FF);
}

// A Goal Position write is acknowledged, stored, and read back.
TEST(Ax12Write, GoalPositionRoundTrip) {
  Bus bus;
  EXPECT_EQ(round_trip(bus, Bytes{0xFF, 0xFF, 0x01, 0x05, 0x03, 0x1E, 0xF4, 0x01, 0xE3}),
            (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x00, 0xFC}));
  EXPECT_EQ(round_trip(bus, read(kId, AX_GOAL_POSITION, 2)), (Bytes{0xFF, 0xFF, 0x01, 0x04, 0x00, 0xF4, 0x01, 0x05}));
  EXPECT_EQ(bus.goal_position(kId), 500);
}

// Read-only registers (Present Position, Model Number) refuse writes with a Range error.
TEST(Ax12Write, ReadOnlyRegisterIsARangeError) {
  Bus bus;
  EXPECT_EQ(round_trip(bus, write_word(kId, AX_PRESENT_POSITION, 100)), (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x08, 0xF4}));
  EXPECT_EQ(round_trip(bus, write_word(kId, AX_MODEL_NUMBER, 28)), (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x08, 0xF4}));
  EXPECT_EQ(bus.servo(kId)->present_position(), AX12A_POSITION_CENTER);
  EXPECT_EQ(bus.servo(kId)->read_word(AX_MODEL_NUMBER), AX12A_MODEL_NUMBER);
}

// Reserved addresses (10, 19..23, 45) have no register to write: Range error.
TEST(Ax12Write, ReservedAddressIsARangeError) {
  Bus bus;
  constexpr std::uint8_t kReservedAddress = 10;
  EXPECT_EQ(round_trip(bus, write_byte(kId, kReservedAddress, 1)), (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x08, 0xF4}));
}

// Values outside a register's documented range (Goal Position 1024, Status Return Level 3) are refused.
TEST(Ax12Write, ValueOutsideTheDocumentedRangeIsARangeError) {
  Bus bus;
  EXPECT_EQ(round_trip(bus, write_word(kId, AX_GOAL_POSITION, 1024)), (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x08, 0xF4}));
  EXPECT_EQ(round_trip(bus, write_byte(kId, AX_STATUS_RETURN_LEVEL, 3)), (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x08, 0xF4}));
  EXPECT_EQ(bus.goal_position(kId), AX12A_POSITION_CENTER);
  EXPECT_EQ(bus.servo(kId)->status_return_level(), StatusReturnLevel::kAll);
}

// One bad register in a multi-register WRITE leaves every register of that WRITE untouched.
TEST(Ax12Write, IsAllOrNothing) {
  Bus bus;
  constexpr std::uint16_t kGoal = 600, kSpeed = 100, kBadTorqueLimit = 2000;
  const Bytes goal_speed_torque = {AX_GOAL_POSITION, dxl_lo(kGoal),  dxl_hi(kGoal),          dxl_lo(kSpeed),
                                   dxl_hi(kSpeed),   dxl_lo(kBadTorqueLimit), dxl_hi(kBadTorqueLimit)};
  EXPECT_EQ(round_trip(bus, instruction(kId, DXL_INST_WRITE, goal_speed_torque)),
            (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x08, 0xF4}));
  EXPECT_EQ(bus.goal_position(kId), AX12A_POSITION_CENTER);
  EXPECT_EQ(bus.servo(kId)->read_word(AX_MOVING_SPEED), 0);
  EXPECT_TRUE(bus.goal_position_writes().empty());
}

// A Goal Position outside [CW, CCW] Angle Limit sets the Angle Limit bit and the goal is not taken.
TEST(Ax12Write, GoalOutsideTheAngleLimitsIsAnAngleLimitError) {
  Bus bus;
  round_trip(bus, write_word(kId, AX_CW_ANGLE_LIMIT, 200));
  round_trip(bus, write_word(kId, AX_CCW_ANGLE_LIMIT, 800));
  EXPECT_EQ(round_trip(bus, write_word(kId, AX_GOAL_POSITION, 900)), (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x02, 0xFA}));
  EXPECT_EQ(round_trip(bus, write_word(kId, AX_GOAL_POSITION, 100)), (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x02, 0xFA}));
  EXPECT_EQ(bus.goal_position(kId), AX12A_POSITION_CENTER);
  EXPECT_EQ(round_trip(bus, write_word(kId, AX_GOAL_POSITION, 800)), (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x00, 0xFC}));
  EXPECT_EQ(bus.goal_position(kId), 800);
}

// Writing Goal Position switches the torque on, as AX-12 servos do.
TEST(Ax12Write, GoalPositionEnablesTorque) {
  Bus bus;
  ASSERT_FALSE(bus.servo(kId)->torque_enabled());
  round_trip(bus, write_word(kId, AX_GOAL_POSITION, 600));
  EXPECT_TRUE(bus.servo(kId)->torque_enabled());
}

// With Lock set, EEPROM writes are refused, Lock cannot be cleared, RAM stays writable; a power cycle
// unlocks.
TEST(Ax12Write, LockProtectsEepromUntilPowerCycle) {
  Bus bus;
  EXPECT_EQ(round_trip(bus, write_byte(kId, AX_LOCK, 1)), (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x00, 0xFC}));
  EXPECT_EQ(round_trip(bus, write_byte(kId, AX_RETURN_DELAY_TIME, 0)), (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x08, 0xF4}));
  EXPECT_EQ(round_trip(bus, write_byte(kId, AX_LOCK, 0)), (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x08, 0xF4}));
  EXPECT_EQ(round_trip(bus, write_byte(kId, AX_LED, 1)), (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x00, 0xFC}));
  bus.servo(kId)->power_cycle();
  EXPECT_EQ(round_trip(bus, write_byte(kId, AX_RETURN_DELAY_TIME, 0)), (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x00, 0xFC}));
}

// A WRITE that changes the ID is answered under the old ID; afterwards only the new ID answers.
TEST(Ax12Write, NewIdTakesEffectAfterTheReply) {
  Bus bus;
  constexpr std::uint8_t kNewId = 20;
  EXPECT_EQ(round_trip(bus, write_byte(kId, AX_ID, kNewId)), (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x00, 0xFC}));
  EXPECT_TRUE(round_trip(bus, instruction(kId, DXL_INST_PING)).empty());
  EXPECT_EQ(round_trip(bus, instruction(kNewId, DXL_INST_PING)), (Bytes{0xFF, 0xFF, 0x14, 0x02, 0x00, 0xE9}));
}

// The e-manual's broadcast WRITE example (set ID to 1) is executed without any reply.
TEST(Ax12Write, ManualBroadcastIdExampleIsSilent) {
  constexpr std::uint8_t kUnknownId = 5;
  Bus bus({kUnknownId});
  EXPECT_TRUE(round_trip(bus, Bytes{0xFF, 0xFF, 0xFE, 0x04, 0x03, 0x03, 0x01, 0xF6}).empty());
  ASSERT_NE(bus.servo(1), nullptr);
  EXPECT_EQ(bus.servo(kUnknownId), nullptr);
}

// A WRITE with an address but no data is malformed: Instruction error.
TEST(Ax12Write, WithoutDataIsAnInstructionError) {
  Bus bus;
  EXPECT_EQ(round_trip(bus, instruction(kId, DXL_INST_WRITE, {AX_LED})), (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x40, 0xBC}));
}

// --- REG_WRITE / ACTION ----------------------------------------------------------------------------

// The e-manual's REG_WRITE example parks Goal Position 500 until the broadcast ACTION executes it.
TEST(Ax12RegWrite, ManualExampleThenAction) {
  Bus bus;
  EXPECT_EQ(round_trip(bus, Bytes{0xFF, 0xFF, 0x01, 0x05, 0x04, 0x1E, 0xF4, 0x01, 0xE2}),
            (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x00, 0xFC}));
  EXPECT_EQ(bus.goal_position(kId), AX12A_POSITION_CENTER);
  EXPECT_EQ(bus.servo(kId)->read_byte(AX_REGISTERED), 1);
  EXPECT_TRUE(bus.goal_position_writes().empty());

  EXPECT_TRUE(round_trip(bus, Bytes{0xFF, 0xFF, 0xFE, 0x02, 0x05, 0xFA}).empty());
  EXPECT_EQ(bus.goal_position(kId), 500);
  EXPECT_EQ(bus.servo(kId)->read_byte(AX_REGISTERED), 0);
  ASSERT_EQ(bus.goal_position_writes().size(), 1u);
  EXPECT_EQ(bus.goal_position_writes()[0].instruction, DXL_INST_ACTION);
}

// ACTION with nothing registered is an Instruction error (visible when sent to one ID).
TEST(Ax12RegWrite, ActionWithoutRegWriteIsAnInstructionError) {
  Bus bus;
  EXPECT_EQ(round_trip(bus, instruction(kId, DXL_INST_ACTION)), (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x40, 0xBC}));
}

// A REG_WRITE that would be out of range is refused at once and nothing is registered.
TEST(Ax12RegWrite, OutOfRangeIsRefusedAndNotRegistered) {
  Bus bus;
  EXPECT_EQ(round_trip(bus, instruction(kId, DXL_INST_REG_WRITE, {AX_GOAL_POSITION, 0x00, 0x04})),
            (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x08, 0xF4}));
  EXPECT_EQ(bus.servo(kId)->read_byte(AX_REGISTERED), 0);
}

// --- SYNC_WRITE ------------------------------------------------------------------------------------

// The e-manual's SYNC_WRITE example sets goal and speed of IDs 0 and 1 and nobody answers.
TEST(Ax12SyncWrite, ManualExample) {
  Bus bus({0, 1});
  EXPECT_TRUE(round_trip(bus, Bytes{0xFF, 0xFF, 0xFE, 0x0E, 0x83, 0x1E, 0x04, 0x00, 0x10, 0x00, 0x50, 0x01, 0x01,
                                  0x20, 0x02, 0x60, 0x03, 0x67})
                  .empty());
  EXPECT_EQ(bus.goal_position(0), 0x010);
  EXPECT_EQ(bus.servo(0)->read_word(AX_MOVING_SPEED), 0x150);
  EXPECT_EQ(bus.goal_position(1), 0x220);
  EXPECT_EQ(bus.servo(1)->read_word(AX_MOVING_SPEED), 0x360);
  EXPECT_EQ(bus.sync_write_count(), 1u);
}

// The firmware's frame (codec SYNC_WRITE of 18 goal positions, LEN 58, 62 bytes) reaches all 18 servos.
TEST(Ax12SyncWrite, EighteenBioloidGoalPositions) {
  Bus bus;
  std::uint8_t ids[kBioloidServoCount];
  std::uint8_t data[kBioloidServoCount * 2];
  for (std::uint8_t i = 0; i < kBioloidServoCount; ++i) {
    ids[i] = static_cast<std::uint8_t>(kBioloidFirstId + i);
    const auto goal = static_cast<std::uint16_t>(300 + 10 * i);
    data[2 * i] = dxl_lo(goal);
    data[2 * i + 1] = dxl_hi(goal);
  }
  Bytes frame(DXL_PACKET_BYTES_MAX);
  frame.resize(dxl_encode_sync_write(frame.data(), frame.size(), AX_GOAL_POSITION, 2, ids, data, kBioloidServoCount));
  ASSERT_EQ(frame.size(), 62u);
  EXPECT_EQ(frame[3], 58);

  EXPECT_TRUE(round_trip(bus, frame).empty());
  for (std::uint8_t i = 0; i < kBioloidServoCount; ++i) {
    EXPECT_EQ(bus.goal_position(ids[i]), 300 + 10 * i) << "ID " << int{ids[i]};
  }
  EXPECT_EQ(bus.goal_position_writes().size(), kBioloidServoCount);
}

// A SYNC_WRITE whose size does not fit {id, L bytes} blocks is dropped by every servo.
TEST(Ax12SyncWrite, MalformedBlocksAreIgnored) {
  Bus bus;
  EXPECT_TRUE(round_trip(bus, instruction(DXL_BROADCAST_ID, DXL_INST_SYNC_WRITE, {AX_GOAL_POSITION, 2, 1, 0x00}))
                  .empty());
  EXPECT_EQ(bus.goal_position(1), AX12A_POSITION_CENTER);
  EXPECT_TRUE(bus.goal_position_writes().empty());
}

// An ID listed twice in one SYNC_WRITE takes only its first block (the simulator's documented choice).
TEST(Ax12SyncWrite, FirstBlockForAnIdWins) {
  Bus bus;
  EXPECT_TRUE(round_trip(bus, instruction(DXL_BROADCAST_ID, DXL_INST_SYNC_WRITE,
                                          {AX_GOAL_POSITION, 2, kId, 0x00, 0x01, kId, 0x00, 0x03}))
                  .empty());
  EXPECT_EQ(bus.goal_position(kId), 0x100);
  EXPECT_EQ(bus.goal_position_writes().size(), 1u);
}

// SYNC_WRITE sent to one ID instead of broadcast is an Instruction error.
TEST(Ax12SyncWrite, UnicastIsAnInstructionError) {
  Bus bus;
  EXPECT_EQ(round_trip(bus, instruction(kId, DXL_INST_SYNC_WRITE, {AX_LED, 1, kId, 1})),
            (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x40, 0xBC}));
  EXPECT_EQ(bus.servo(kId)->read_byte(AX_LED), 0);
}

// --- RESET -----------------------------------------------------------------------------------------

// The e-manual's RESET example is acknowledged by ID 0, which then holds factory values and ID 1.
TEST(Ax12Reset, ManualExampleRestoresFactoryValues) {
  Bus bus({0});
  round_trip(bus, write_byte(0, AX_RETURN_DELAY_TIME, 0));
  EXPECT_EQ(round_trip(bus, Bytes{0xFF, 0xFF, 0x00, 0x02, 0x06, 0xF7}), (Bytes{0xFF, 0xFF, 0x00, 0x02, 0x00, 0xFD}));
  ASSERT_NE(bus.servo(1), nullptr);
  EXPECT_EQ(bus.servo(1)->return_delay_us(), kFactoryReturnDelayUs);
}

// --- Status Return Level ---------------------------------------------------------------------------

// Level 0 (the old manual's Example 14): the WRITE that sets it is still answered, then only PING is.
TEST(Ax12StatusReturnLevel, ZeroAnswersPingOnly) {
  Bus bus({0});
  EXPECT_EQ(round_trip(bus, Bytes{0xFF, 0xFF, 0x00, 0x04, 0x03, 0x10, 0x00, 0xE8}),
            (Bytes{0xFF, 0xFF, 0x00, 0x02, 0x00, 0xFD}));
  EXPECT_TRUE(round_trip(bus, read(0, AX_PRESENT_POSITION, 2)).empty());
  EXPECT_TRUE(round_trip(bus, write_byte(0, AX_LED, 1)).empty());
  EXPECT_EQ(bus.servo(0)->read_byte(AX_LED), 1);  // silent, but executed
  EXPECT_EQ(round_trip(bus, instruction(0, DXL_INST_PING)), (Bytes{0xFF, 0xFF, 0x00, 0x02, 0x00, 0xFD}));
}

// Level 1 answers PING and READ but not WRITE.
TEST(Ax12StatusReturnLevel, OneAnswersPingAndRead) {
  Bus bus;
  round_trip(bus, write_byte(kId, AX_STATUS_RETURN_LEVEL, 1));
  EXPECT_TRUE(round_trip(bus, write_byte(kId, AX_LED, 1)).empty());
  EXPECT_EQ(round_trip(bus, read(kId, AX_LED, 1)), (Bytes{0xFF, 0xFF, 0x01, 0x03, 0x00, 0x01, 0xFA}));
  EXPECT_EQ(round_trip(bus, instruction(kId, DXL_INST_PING)), (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x00, 0xFC}));
}

// --- broadcast, checksum, instruction errors -------------------------------------------------------

// Nothing answers a broadcast, not even PING or READ, though 18 servos hear it.
TEST(Ax12Broadcast, PingAndReadGetNoReply) {
  Bus bus;
  EXPECT_TRUE(round_trip(bus, instruction(DXL_BROADCAST_ID, DXL_INST_PING)).empty());
  EXPECT_TRUE(round_trip(bus, read(DXL_BROADCAST_ID, AX_PRESENT_POSITION, 2)).empty());
}

// A packet with a bad checksum is not executed; the servo answers with the Checksum error bit.
TEST(Ax12Checksum, BadChecksumIsReportedAndNotExecuted) {
  Bus bus;
  // The Goal Position 500 WRITE above with its checksum E3 replaced by E4.
  EXPECT_EQ(round_trip(bus, Bytes{0xFF, 0xFF, 0x01, 0x05, 0x03, 0x1E, 0xF4, 0x01, 0xE4}),
            (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x10, 0xEC}));
  EXPECT_EQ(bus.goal_position(kId), AX12A_POSITION_CENTER);
  EXPECT_EQ(bus.bad_checksum_count(), 1u);
}

// A broadcast with a bad checksum is dropped silently by everyone.
TEST(Ax12Checksum, BadBroadcastIsSilent) {
  Bus bus;
  EXPECT_TRUE(round_trip(bus, Bytes{0xFF, 0xFF, 0xFE, 0x02, 0x05, 0xFB}).empty());
}

// An undefined instruction (0x07), and BULK_READ, which the AX-12A manual does not list, are
// Instruction errors.
TEST(Ax12Instruction, UndefinedIsAnInstructionError) {
  Bus bus;
  constexpr std::uint8_t kUndefinedInstruction = 0x07;
  EXPECT_EQ(round_trip(bus, instruction(kId, kUndefinedInstruction)), (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x40, 0xBC}));
  EXPECT_EQ(round_trip(bus, instruction(kId, DXL_INST_BULK_READ, {0x00, 2, kId, AX_PRESENT_POSITION})),
            (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x40, 0xBC}));
}

// --- standing errors, alarms and injected faults ---------------------------------------------------

// The e-manual's status example 0x24: overload (injected) plus overheating (80 C over the 70 C limit).
TEST(Ax12Errors, ManualOverloadAndOverheatingExample) {
  Bus bus;
  bus.servo(kId)->set_fault(Ax12Fault{DXL_ERR_OVERLOAD, false, false});
  bus.servo(kId)->set_present_temperature_celsius(80);
  EXPECT_EQ(round_trip(bus, instruction(kId, DXL_INST_PING)), (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x24, 0xD8}));
}

// A supply outside [Min, Max] Voltage Limit sets the Input Voltage bit on every reply.
TEST(Ax12Errors, InputVoltageOutsideTheLimits) {
  Bus bus;
  bus.servo(kId)->set_present_voltage_decivolts(55);  // 5.5 V, under the 6.0 V limit
  EXPECT_EQ(round_trip(bus, instruction(kId, DXL_INST_PING)), (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x01, 0xFB}));
  EXPECT_EQ(round_trip(bus, read(kId, AX_PRESENT_VOLTAGE, 1)), (Bytes{0xFF, 0xFF, 0x01, 0x03, 0x01, 0x37, 0xC3}));
}

// Overheating, in the factory Alarm Shutdown mask, zeroes Torque Limit so the horn stops, and blinks
// the LED; a fresh Torque Limit once cooled lets it move again.
TEST(Ax12Errors, OverheatingShutsTheTorqueOff) {
  Bus bus;
  Ax12& servo = *bus.servo(kId);
  round_trip(bus, write_word(kId, AX_GOAL_POSITION, 800));
  servo.set_present_temperature_celsius(75);
  bus.step(100'000);
  EXPECT_EQ(servo.read_word(AX_TORQUE_LIMIT), 0);
  EXPECT_TRUE(servo.alarm_led_blinking());
  EXPECT_EQ(servo.present_position(), AX12A_POSITION_CENTER);
  EXPECT_FALSE(servo.moving());

  servo.set_present_temperature_celsius(40);
  round_trip(bus, write_word(kId, AX_TORQUE_LIMIT, 1023));
  bus.step(100'000);
  EXPECT_GT(servo.present_position(), AX12A_POSITION_CENTER);
  EXPECT_FALSE(servo.alarm_led_blinking());
}

// An absent servo neither answers nor executes.
TEST(Ax12Faults, AbsentServoIsDeaf) {
  Bus bus;
  bus.servo(kId)->set_fault(Ax12Fault{0, true, false});
  EXPECT_TRUE(round_trip(bus, instruction(kId, DXL_INST_PING)).empty());
  EXPECT_TRUE(round_trip(bus, write_word(kId, AX_GOAL_POSITION, 700)).empty());
  EXPECT_EQ(bus.goal_position(kId), AX12A_POSITION_CENTER);
}

// A servo with a corrupt-checksum fault sends the right frame with the wrong checksum byte.
TEST(Ax12Faults, CorruptReplyChecksum) {
  Bus bus;
  bus.servo(kId)->set_fault(Ax12Fault{0, false, true});
  const Bytes reply = round_trip(bus, instruction(kId, DXL_INST_PING));
  EXPECT_EQ(reply, (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x00, 0x03}));  // FC complemented
  dxl_parser_t parser;
  dxl_parser_reset(&parser);
  dxl_packet_t packet{};
  dxl_parse_result_t result = DXL_PARSE_PENDING;
  for (std::uint8_t b : reply) result = dxl_parser_feed(&parser, b, &packet);
  EXPECT_EQ(result, DXL_PARSE_BAD_CHECKSUM);
}

// A servo with a corrupt-length fault sends its frame with the injected LEN byte and the true checksum.
TEST(Ax12Faults, CorruptReplyLength) {
  Bus bus;
  Ax12Fault fault;
  fault.corrupt_reply_length = 0xFF;
  bus.servo(kId)->set_fault(fault);
  EXPECT_EQ(round_trip(bus, instruction(kId, DXL_INST_PING)), (Bytes{0xFF, 0xFF, 0x01, 0xFF, 0x00, 0xFC}));
}

// A servo that ignores Torque Limit writes answers them as done but keeps its limit; other registers in
// the same write still change.
TEST(Ax12Faults, IgnoredTorqueLimitWriteKeepsTheLimit) {
  Bus bus;
  Ax12Fault fault;
  fault.ignore_torque_limit_writes = true;
  bus.servo(kId)->set_fault(fault);
  EXPECT_EQ(round_trip(bus, write_word(kId, AX_TORQUE_LIMIT, 300)), (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x00, 0xFC}));
  EXPECT_EQ(bus.servo(kId)->read_word(AX_TORQUE_LIMIT), 1023u);
  round_trip(bus, write_word(kId, AX_GOAL_POSITION, 600));
  EXPECT_EQ(bus.goal_position(kId), 600);
  bus.servo(kId)->set_fault({});
  round_trip(bus, write_word(kId, AX_TORQUE_LIMIT, 300));
  EXPECT_EQ(bus.servo(kId)->read_word(AX_TORQUE_LIMIT), 300u);
}

// Injected error bits appear in the status byte even when the instruction itself succeeds.
TEST(Ax12Faults, InjectedErrorBitsAreReported) {
  Bus bus;
  bus.servo(kId)->set_fault(Ax12Fault{DXL_ERR_OVERLOAD, false, false});
  EXPECT_EQ(round_trip(bus, read(kId, AX_LED, 1)), (Bytes{0xFF, 0xFF, 0x01, 0x03, 0x20, 0x00, 0xDB}));
}

// --- Return Delay Time -----------------------------------------------------------------------------

// The reply delay is Return Delay Time x 2 us; a WRITE of it is answered with the old delay.
TEST(Ax12ReturnDelay, ReportedInMicroseconds) {
  Bus bus;
  constexpr std::uint8_t kTenUnits = 10;
  std::vector<StatusPacket> replies = bus.feed(write_byte(kId, AX_RETURN_DELAY_TIME, kTenUnits));
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(replies[0].return_delay_us, kFactoryReturnDelayUs);
  replies = bus.feed(instruction(kId, DXL_INST_PING));
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(replies[0].return_delay_us, 20u);
}

}  // namespace
}  // namespace gait::simbus
