// The bus around the servos: framing of the controller's byte stream, the inter-byte timeout, reply
// order, and the record of Goal Position writes that the end-to-end tests read.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "gait/dxl.h"
#include "gait/simbus/bus.hpp"
#include "simbus_test_support.hpp"

namespace gait::simbus {
namespace {

using test::Bytes;
using test::round_trip;
using test::instruction;
using test::read;
using test::write_word;

const Bytes kPingId1 = {0xFF, 0xFF, 0x01, 0x02, 0x01, 0xFB};
const Bytes kPingReplyId1 = {0xFF, 0xFF, 0x01, 0x02, 0x00, 0xFC};

// The default bus is the Bioloid: IDs 1..18 answer, 0 and 19 do not.
TEST(Bus, DefaultIsTheEighteenBioloidServos) {
  Bus bus;
  EXPECT_EQ(bus.servos().size(), kBioloidServoCount);
  for (std::uint8_t id = kBioloidFirstId; id < kBioloidFirstId + kBioloidServoCount; ++id) {
    EXPECT_EQ(round_trip(bus, instruction(id, DXL_INST_PING)).size(), DXL_OVERHEAD_BYTES) << "ID " << int{id};
  }
  EXPECT_TRUE(round_trip(bus, instruction(0, DXL_INST_PING)).empty());
  EXPECT_TRUE(round_trip(bus, instruction(19, DXL_INST_PING)).empty());
}

// A packet fed one byte at a time is answered once, after its last byte.
TEST(Bus, PacketSplitAcrossFeedsIsReassembled) {
  Bus bus;
  for (std::size_t i = 0; i + 1 < kPingId1.size(); ++i) EXPECT_TRUE(bus.feed(&kPingId1[i], 1).empty());
  EXPECT_EQ(Bus::wire_bytes(bus.feed(&kPingId1.back(), 1)), kPingReplyId1);
}

// Two packets in one chunk are answered in order.
TEST(Bus, PacketsInOneChunkAreAnsweredInOrder) {
  Bus bus;
  Bytes chunk = instruction(2, DXL_INST_PING);
  const Bytes second = kPingId1;
  chunk.insert(chunk.end(), second.begin(), second.end());
  const std::vector<StatusPacket> replies = bus.feed(chunk);
  ASSERT_EQ(replies.size(), 2u);
  EXPECT_EQ(replies[0].id, 2);
  EXPECT_EQ(replies[1].bytes, kPingReplyId1);
}

// Line noise before the FF FF header is skipped.
TEST(Bus, NoiseBeforeTheHeaderIsIgnored) {
  Bus bus;
  Bytes chunk = {0x00, 0x13, 0xFF, 0x42};
  chunk.insert(chunk.end(), kPingId1.begin(), kPingId1.end());
  EXPECT_EQ(round_trip(bus, chunk), kPingReplyId1);
}

// A gap over 100 ms inside a packet drops it, as a servo does; the next whole packet is served.
TEST(Bus, InterByteGapOverTheTimeoutDropsThePartialPacket) {
  Bus bus;
  std::vector<FrameKind> frames;
  bus.set_frame_observer([&frames](const BusFrame& frame) { frames.push_back(frame.kind); });
  const Bytes head(kPingId1.begin(), kPingId1.begin() + 3);
  const Bytes tail(kPingId1.begin() + 3, kPingId1.end());
  bus.feed(head);
  bus.step(static_cast<std::uint32_t>(kInterByteTimeoutUs + 1));
  EXPECT_TRUE(bus.feed(tail).empty());
  EXPECT_EQ(round_trip(bus, kPingId1), kPingReplyId1);
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames.front(), FrameKind::kTimedOut);
}

// A gap shorter than the timeout does not break the packet.
TEST(Bus, InterByteGapUnderTheTimeoutKeepsThePacket) {
  Bus bus;
  const Bytes head(kPingId1.begin(), kPingId1.begin() + 3);
  const Bytes tail(kPingId1.begin() + 3, kPingId1.end());
  bus.feed(head);
  bus.step(static_cast<std::uint32_t>(kInterByteTimeoutUs / 2));
  EXPECT_EQ(Bus::wire_bytes(bus.feed(tail)), kPingReplyId1);
}

// Every accepted goal is recorded with bus time and packet index; goal_position_at replays history.
TEST(Bus, GoalPositionWritesAreRecordedInTime) {
  Bus bus;
  constexpr std::uint32_t kTickUs = 8'000;  // the firmware's 8 ms control tick
  round_trip(bus, write_word(3, AX_GOAL_POSITION, 400));
  bus.step(kTickUs);
  round_trip(bus, read(3, AX_PRESENT_POSITION, 2));
  round_trip(bus, write_word(3, AX_GOAL_POSITION, 450));

  const std::vector<GoalPositionWrite>& writes = bus.goal_position_writes();
  ASSERT_EQ(writes.size(), 2u);
  EXPECT_EQ(writes[0].time_us, 0u);
  EXPECT_EQ(writes[0].packet_index, 0u);
  EXPECT_EQ(writes[1].time_us, kTickUs);
  EXPECT_EQ(writes[1].packet_index, 2u);
  EXPECT_EQ(writes[1].instruction, DXL_INST_WRITE);
  EXPECT_EQ(bus.goal_position_at(3, kTickUs / 2), 400);
  EXPECT_EQ(bus.goal_position_at(3, kTickUs), 450);
  EXPECT_FALSE(bus.goal_position_at(4, kTickUs).has_value());
  EXPECT_EQ(bus.goal_position(3), 450);
}

// Instruction packets are counted by instruction byte, SYNC_WRITE included.
TEST(Bus, CountsPacketsByInstruction) {
  Bus bus;
  const Bytes sync = instruction(DXL_BROADCAST_ID, DXL_INST_SYNC_WRITE, {AX_GOAL_POSITION, 2, 1, 0x00, 0x02});
  round_trip(bus, sync);
  round_trip(bus, sync);
  round_trip(bus, kPingId1);
  EXPECT_EQ(bus.sync_write_count(), 2u);
  EXPECT_EQ(bus.instruction_count(DXL_INST_PING), 1u);
  EXPECT_EQ(bus.packet_count(), 3u);
}

// The frame observer sees valid, bad-checksum and bad-length frames with their bytes.
TEST(Bus, FrameObserverSeesEveryFrame) {
  Bus bus;
  std::vector<BusFrame> frames;
  bus.set_frame_observer([&frames](const BusFrame& frame) { frames.push_back(frame); });
  round_trip(bus, kPingId1);
  round_trip(bus, Bytes{0xFF, 0xFF, 0x01, 0x02, 0x01, 0xFA});
  round_trip(bus, Bytes{0xFF, 0xFF, 0x01, 0x01});
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[0].kind, FrameKind::kInstruction);
  EXPECT_EQ(frames[0].bytes, kPingId1);
  EXPECT_EQ(frames[1].kind, FrameKind::kBadChecksum);
  EXPECT_EQ(frames[2].kind, FrameKind::kBadLength);
}

// Two servos with one ID both answer; on the real wire their replies would collide.
TEST(Bus, DuplicateIdsBothAnswer) {
  Bus bus({1, 1});
  EXPECT_EQ(bus.feed(kPingId1).size(), 2u);
}

}  // namespace
}  // namespace gait::simbus
