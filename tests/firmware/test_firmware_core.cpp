// The firmware core (app, player, main loop) on the POSIX board, in-process: the real portable C, with
// only the board swapped for hooks and virtual time.
#include <gtest/gtest.h>

#include <cstring>
#include <deque>
#include <random>
#include <vector>

#include "app.h"
#include "bioloid.h"
#include "board_posix.h"
#include "control_table.h"
#include "control_table_read.h"
#include "firmware_test_support.h"
#include "fw.h"
#include "player.h"

namespace {

using fwtest::Frame;

// Captures every packet the firmware sends and supplies queued bytes as bus replies.
struct Bus {
  std::vector<std::vector<uint8_t>> sent;
  std::deque<uint8_t> replies;

  static void tx(void *ctx, const uint8_t *bytes, size_t length) {
    static_cast<Bus *>(ctx)->sent.emplace_back(bytes, bytes + length);
  }
  static size_t rx(void *ctx, uint8_t *out, size_t capacity) {
    auto *bus = static_cast<Bus *>(ctx);
    size_t n = 0;
    while (n < capacity && !bus->replies.empty()) {
      out[n++] = bus->replies.front();
      bus->replies.pop_front();
    }
    return n;
  }
};

class FirmwareCore : public ::testing::Test {
 protected:
  void SetUp() override {
    board_posix_reset();
    board_posix_set_dxl_hooks(Bus::tx, Bus::rx, &bus);
    board_posix_set_pc_hooks(Bus::tx, Bus::rx, &pc);
  }

  // Queues an instruction packet from the PC to the controller.
  void pc_request(uint8_t id, uint8_t instruction, std::vector<uint8_t> params) {
    std::vector<uint8_t> packet(DXL_OVERHEAD_BYTES + params.size());
    packet.resize(dxl_encode(packet.data(), packet.size(), id, instruction, params.data(), params.size()));
    pc.replies.insert(pc.replies.end(), packet.begin(), packet.end());
  }
  void TearDown() override { board_posix_reset(); }

  // Puts image in the flash bank, brings the board up and boots the app, as fw_run does.
  void boot(const std::vector<uint8_t> &image, bool autostart = true) {
    ASSERT_TRUE(board_posix_set_table(image.data(), image.size()));
    board_init();
    app_config_t config{autostart, 0, false, bioloid_robot};
    app_init(&app, &config);
    ASSERT_TRUE(board_tick_start(app.tick_us));
  }

  // One pass of the real loop: wait for the tick (advancing virtual time), then run it.
  void step() { app_tick(&app, board_tick_wait()); }
  // SAFE without a table: everything sent is the torque-off broadcast, APP_TORQUE_OFF_SENDS times.
  void expect_only_torque_off() {
    std::vector<uint8_t> off(DXL_OVERHEAD_BYTES + 2);
    const uint8_t params[] = {AX_TORQUE_ENABLE, 0};
    off.resize(dxl_encode(off.data(), off.size(), DXL_BROADCAST_ID, DXL_INST_WRITE, params, sizeof params));
    EXPECT_EQ(bus.sent.size(), APP_TORQUE_OFF_SENDS);
    for (const auto &packet : bus.sent) EXPECT_EQ(packet, off);
  }
  // Ticks until the app is in `state`, at most `limit` ticks; returns the ticks taken (limit if never).
  int tick_until(app_state_t state, int limit) {
    int n = 0;
    while (app.state != state && n < limit) {
      app_tick(&app, 1);
      ++n;
    }
    return n;
  }

  // Decodes the packet sent last and checks it against the reference interpolation at t_us.
  void expect_frame_at(const std::vector<uint8_t> &image, uint32_t t_us, const char *where) {
    ASSERT_FALSE(bus.sent.empty()) << where;
    Frame frame;
    ASSERT_EQ(fwtest::decode_sync_write(bus.sent.back(), &frame), "") << where;
    gt_table_t table;
    ASSERT_EQ(gt_table_open(&table, image.data(), image.size()), GT_OK);
    ASSERT_EQ(frame.ids.size(), table.joint_count) << where;
    for (uint8_t j = 0; j < table.joint_count; ++j) EXPECT_EQ(frame.ids[j], table.dxl_id[j]) << where << " joint " << +j;
    EXPECT_EQ(frame.goals, fwtest::reference_goals(image, t_us)) << where << " t=" << t_us << " us";
  }

  Bus bus; // the Dynamixel port
  Bus pc;  // the PC link
  app_t app{};
};

// Protects the main contract: every WALK tick sends exactly one SYNC_WRITE of Goal Position whose values
// are gt_goal_position(gt_interp_sample(...)) of the table at that tick's time, across loop wraps.
TEST_F(FirmwareCore, EachTickSendsOneSyncWriteOfTheReferenceGoals) {
  const auto image = fwtest::make_table({}); // 18 joints, 1 s loop, 8 ms tick
  boot(image);
  const uint32_t tick_us = 8000, duration_us = 1000000;
  const uint32_t ticks = 3 * duration_us / tick_us + 7; // three loops and a bit
  for (uint32_t k = 0; k < ticks; ++k) {
    app_tick(&app, 1);
    ASSERT_EQ(bus.sent.size(), k + 1) << "tick " << k;
    expect_frame_at(image, k * tick_us % duration_us, "tick");
  }
  EXPECT_EQ(app.state, APP_STATE_WALK);
  EXPECT_EQ(app.stats.frames, ticks);
  EXPECT_TRUE(board_posix_led(BOARD_LED_PLAY));
}

// Protects the refusal to play a corrupted table: a CRC mismatch leaves the app in SAFE, with the cause
// recorded, and no walk request (autostart, API, START button) makes it send anything but torque off.
TEST_F(FirmwareCore, BadCrcRefusesToWalk) {
  auto image = fwtest::make_table({});
  image[GT_HEADER_BYTES + 10] ^= 0x01; // one bit of a key position, after sealing
  boot(image);
  EXPECT_EQ(app.table_status, GT_ERR_CRC);
  EXPECT_TRUE(app.faults & APP_FAULT_TABLE);
  app_tick(&app, 1);
  app_request_walk(&app);
  app_tick(&app, 1);
  board_posix_set_buttons(BOARD_BUTTON_START);
  app_tick(&app, 1);
  board_posix_set_buttons(0);
  for (int i = 0; i < 20; ++i) app_tick(&app, 1);
  EXPECT_EQ(app.state, APP_STATE_SAFE);
  expect_only_torque_off();
  EXPECT_EQ(app.stats.walks_refused, 3u);
  EXPECT_TRUE(board_posix_led(BOARD_LED_MANAGE));
  EXPECT_FALSE(board_posix_led(BOARD_LED_PLAY));
  // Without a table to supply one, the tick runs at the default period.
  EXPECT_EQ(board_posix_tick_period_us(), APP_TICK_US_DEFAULT);
}

// Protects the empty-bank case: no table at all is a table fault too, not a crash or a walk.
TEST_F(FirmwareCore, EmptyBankRefusesToWalk) {
  board_init();
  app_config_t config{true, 0, false, bioloid_robot};
  app_init(&app, &config);
  for (int i = 0; i < 5; ++i) app_tick(&app, 1);
  EXPECT_EQ(app.state, APP_STATE_SAFE);
  EXPECT_NE(app.table_status, GT_OK);
  expect_only_torque_off();
}

// Protects "a button already held at boot is not a press", and START toggling WALK and READY.
TEST_F(FirmwareCore, StartHeldAtBootIsNotAPressThenTogglesWalking) {
  const auto image = fwtest::make_table({});
  board_posix_set_buttons(BOARD_BUTTON_START);
  boot(image, /*autostart=*/false);
  for (int i = 0; i < 10; ++i) app_tick(&app, 1);
  EXPECT_EQ(app.state, APP_STATE_READY);
  board_posix_set_buttons(0); // released
  app_tick(&app, 1);
  EXPECT_EQ(app.state, APP_STATE_READY);
  EXPECT_TRUE(bus.sent.empty());

  board_posix_set_buttons(BOARD_BUTTON_START); // a real press
  app_tick(&app, 1);
  EXPECT_EQ(app.state, APP_STATE_WALK);
  expect_frame_at(image, 0, "first walking tick");
  app_tick(&app, 1); // still held: not a second press
  EXPECT_EQ(app.state, APP_STATE_WALK);
  EXPECT_EQ(bus.sent.size(), 2u);

  board_posix_set_buttons(0);
  app_tick(&app, 1);
  board_posix_set_buttons(BOARD_BUTTON_START); // press again: stop, at the end of the cycle
  app_tick(&app, 1);
  EXPECT_EQ(app.state, APP_STATE_STOPPING);
  EXPECT_LT(tick_until(APP_STATE_READY, 200), 200);
  expect_frame_at(image, 0, "the last frame of a stop is the table's first key");
  const size_t frames = bus.sent.size();
  for (int i = 0; i < 5; ++i) app_tick(&app, 1);
  EXPECT_EQ(bus.sent.size(), frames);
}

// Protects timekeeping after an overrun: ticks the loop missed are skipped in the gait, not replayed, so
// the robot stays on the table's clock.
TEST_F(FirmwareCore, MissedTicksKeepTheGaitOnTime) {
  const auto image = fwtest::make_table({});
  boot(image);
  app_tick(&app, 1);
  expect_frame_at(image, 0, "first tick");
  app_tick(&app, 3); // two ticks were missed
  expect_frame_at(image, 3 * 8000, "after an overrun");
  app_tick(&app, 1);
  expect_frame_at(image, 4 * 8000, "back in step");
  EXPECT_EQ(app.stats.missed_ticks, 2u);
  EXPECT_EQ(app.stats.ticks, 5u);
}

// Protects a walk restart: stopping and walking again starts from the table's first key.
TEST_F(FirmwareCore, WalkingAgainStartsFromTheFirstKey) {
  const auto image = fwtest::make_table({});
  boot(image);
  for (int i = 0; i < 17; ++i) app_tick(&app, 1);
  app_request_stop(&app);
  app_tick(&app, 1);
  EXPECT_EQ(app.state, APP_STATE_STOPPING);
  EXPECT_LT(tick_until(APP_STATE_READY, 200), 200);
  app_request_walk(&app);
  app_tick(&app, 1);
  EXPECT_EQ(app.state, APP_STATE_WALK);
  expect_frame_at(image, 0, "restart");
}

// Protects non-looping tables: they play once, up to and including the last key, then the app is READY.
TEST_F(FirmwareCore, NonLoopingTablePlaysOnceThenReady) {
  fwtest::TableSpec spec;
  spec.flags = 0;
  spec.keys = 4;
  spec.period_us = 96000; // 12 ticks of 8 ms
  const auto image = fwtest::make_table(spec);
  boot(image);
  for (int i = 0; i < 30; ++i) app_tick(&app, 1);
  EXPECT_EQ(app.state, APP_STATE_READY);
  ASSERT_EQ(bus.sent.size(), 13u); // t = 0, 8, ..., 96 ms
  expect_frame_at(image, spec.period_us, "last frame");
}

// Protects the bus drain: replies on the Dynamixel line are consumed every tick and counted, good and bad.
TEST_F(FirmwareCore, BusRepliesAreDrainedAndCounted) {
  const auto image = fwtest::make_table({});
  boot(image);
  const uint8_t status_ok[] = {0xFF, 0xFF, 0x01, 0x02, 0x00, 0xFC};  // ID 1, no error
  const uint8_t status_bad[] = {0xFF, 0xFF, 0x02, 0x02, 0x00, 0x00}; // wrong checksum
  bus.replies.insert(bus.replies.end(), std::begin(status_ok), std::end(status_ok));
  bus.replies.insert(bus.replies.end(), std::begin(status_bad), std::end(status_bad));
  app_tick(&app, 1);
  EXPECT_TRUE(bus.replies.empty());
  EXPECT_EQ(app.stats.dxl_rx_bytes, sizeof status_ok + sizeof status_bad);
  EXPECT_EQ(app.stats.dxl_rx_packets, 1u);
  EXPECT_EQ(app.stats.dxl_rx_bad, 1u);
}

// Protects the per-tick bound on the bus drain: a burst of replies (as the emulator delivers them) is
// taken APP_DXL_RX_BYTES_PER_TICK at a time over the following ticks, in order, with nothing lost.
TEST_F(FirmwareCore, BurstOfRepliesIsDrainedOverTicksWithoutLoss) {
  const auto image = fwtest::make_table({});
  boot(image);
  const std::vector<uint8_t> reply = {0xFF, 0xFF, 0x01, 0x02, 0x00, 0xFC}; // ID 1, no error
  const unsigned replies = 7; // 42 bytes: more than one tick's budget, less than two
  static_assert(7 * 6 > APP_DXL_RX_BYTES_PER_TICK && 7 * 6 < 2 * APP_DXL_RX_BYTES_PER_TICK, "two ticks");
  for (unsigned i = 0; i < replies; ++i) bus.replies.insert(bus.replies.end(), reply.begin(), reply.end());
  const size_t burst = bus.replies.size();
  app_tick(&app, 1);
  EXPECT_EQ(app.stats.dxl_rx_bytes, APP_DXL_RX_BYTES_PER_TICK) << "one tick takes at most its budget";
  EXPECT_EQ(bus.replies.size(), burst - APP_DXL_RX_BYTES_PER_TICK);
  app_tick(&app, 1);
  EXPECT_TRUE(bus.replies.empty());
  EXPECT_EQ(app.stats.dxl_rx_bytes, burst);
  EXPECT_EQ(app.stats.dxl_rx_packets, replies) << "a packet split across two ticks is still whole";
  EXPECT_EQ(app.stats.dxl_rx_bad, 0u);
}

// Protects the main loop itself: fw_run boots, ticks at the table's own period (not the default), sends a
// frame and kicks the watchdog once per tick, and returns when the POSIX board ends the run.
TEST_F(FirmwareCore, FwRunTicksAtTheTablePeriodUntilTheLimit) {
  fwtest::TableSpec spec;
  spec.tick_us = 4000; // 250 Hz
  const auto image = fwtest::make_table(spec);
  ASSERT_TRUE(board_posix_set_table(image.data(), image.size()));
  board_posix_set_tick_limit(50);
  app_config_t config{true, 0, false, bioloid_robot};
  fw_run(&app, &config);
  EXPECT_EQ(board_posix_tick_period_us(), 4000u);
  EXPECT_EQ(board_micros(), 50u * 4000u); // virtual time: no sleeping
  EXPECT_EQ(app.stats.ticks, 50u);
  EXPECT_EQ(board_posix_watchdog_kicks(), 50u);
  ASSERT_EQ(bus.sent.size(), 50u);
  expect_frame_at(image, 49 * 4000, "last tick");
}

// Protects the transition table: SAFE leaves only on a cleared fault log (back to BOOT, which checks the
// table again), FALLBACK only on its own completion, WALK is reached only from READY or by resuming a
// STOPPING, a fault takes every moving state to FALLBACK, and BOOT leaves only on a table verdict or a
// fault.
TEST(AppTransitions, SafeAndFallbackHoldAndWalkNeedsReady) {
  for (int e = 0; e < APP_EVENT_COUNT; ++e) {
    auto event = static_cast<app_event_t>(e);
    EXPECT_EQ(app_next_state(APP_STATE_SAFE, event), event == APP_EVENT_CLEAR ? APP_STATE_BOOT : APP_STATE_SAFE);
    EXPECT_EQ(app_next_state(APP_STATE_FALLBACK, event),
              event == APP_EVENT_CROUCHED ? APP_STATE_SAFE : APP_STATE_FALLBACK);
    if (event != APP_EVENT_TABLE_OK && event != APP_EVENT_TABLE_BAD && event != APP_EVENT_FAULT)
      EXPECT_EQ(app_next_state(APP_STATE_BOOT, event), APP_STATE_BOOT);
  }
  for (int s = 0; s < APP_STATE_COUNT; ++s) {
    auto state = static_cast<app_state_t>(s);
    if (state != APP_STATE_READY && state != APP_STATE_WALK && state != APP_STATE_STOPPING)
      EXPECT_NE(app_next_state(state, APP_EVENT_WALK), APP_STATE_WALK) << app_state_name(state);
    if (state != APP_STATE_SAFE)
      EXPECT_EQ(app_next_state(state, APP_EVENT_FAULT), APP_STATE_FALLBACK) << app_state_name(state);
    EXPECT_STRNE(app_state_name(state), "?");
  }
  EXPECT_EQ(app_next_state(APP_STATE_WALK, APP_EVENT_STOP), APP_STATE_STOPPING);
  EXPECT_EQ(app_next_state(APP_STATE_STOPPING, APP_EVENT_TABLE_END), APP_STATE_READY);
  EXPECT_EQ(app_next_state(APP_STATE_COUNT, APP_EVENT_WALK), APP_STATE_SAFE); // out of range is safe
}

// Protects the player's clock arithmetic: a looping table wraps by any advance (even longer than the
// table), a non-looping one stops exactly at its end.
TEST(Player, AdvanceWrapsALoopAndStopsAtTheEnd) {
  const auto loop = fwtest::make_table({});
  player_t player;
  ASSERT_EQ(player_open(&player, loop.data(), loop.size()), GT_OK);
  player_advance(&player, 999000);
  player_advance(&player, 2 * 1000000 + 5000); // more than a whole table
  EXPECT_EQ(player_time_us(&player), 4000u);
  EXPECT_FALSE(player_at_end(&player));

  fwtest::TableSpec spec;
  spec.flags = 0;
  const auto once = fwtest::make_table(spec);
  ASSERT_EQ(player_open(&player, once.data(), once.size()), GT_OK);
  player_advance(&player, 990000);
  EXPECT_FALSE(player_at_end(&player));
  player_advance(&player, UINT32_MAX); // must not wrap
  EXPECT_EQ(player_time_us(&player), 1000000u);
  EXPECT_TRUE(player_at_end(&player));
}

// Protects the frame builder against tables narrower than the robot: only the table's joints are
// addressed, with the table's IDs, and the packet length follows.
TEST(Player, FrameAddressesOnlyTheTableJoints) {
  fwtest::TableSpec spec;
  spec.joints = 3;
  spec.first_id = 11;
  const auto image = fwtest::make_table(spec);
  player_t player;
  ASSERT_EQ(player_open(&player, image.data(), image.size()), GT_OK);
  size_t length = player_frame(&player);
  ASSERT_EQ(length, DXL_OVERHEAD_BYTES + 2u + 3u * 3u);
  Frame frame;
  ASSERT_EQ(fwtest::decode_sync_write(std::vector<uint8_t>(player.packet, player.packet + length), &frame), "");
  EXPECT_EQ(frame.ids, (std::vector<uint8_t>{11, 12, 13}));
  EXPECT_EQ(frame.goals, fwtest::reference_goals(image, 0));
}

// Protects the interpolator's preparation ahead (gt_interp_prepare, which the player runs every frame):
// the positions are the ones a fresh interpolator gives, forward through loops, with segments shorter
// than the preparation takes, for one-shot tables and a one-segment loop, and after jumps.
TEST(Player, PreparedSegmentsGiveTheReferencePositions) {
  struct Case {
    const char *name;
    fwtest::TableSpec spec;
    uint32_t step_us;
  };
  std::vector<Case> cases;
  cases.push_back({"18 joints, 8 ms frames", {}, 8000});
  fwtest::TableSpec short_segments;
  short_segments.keys = 60; // 17 ms segments: 2 frames, fewer than the preparation needs
  cases.push_back({"short segments", short_segments, 8000});
  fwtest::TableSpec one_shot;
  one_shot.flags = 0;
  cases.push_back({"one shot", one_shot, 6000});
  fwtest::TableSpec one_segment;
  one_segment.keys = 2;
  cases.push_back({"one-segment loop", one_segment, 7000});
  fwtest::TableSpec wide;
  wide.joints = GT_MAX_JOINTS;
  wide.keys = 5;
  cases.push_back({"widest table", wide, 2000});
  for (const Case &c : cases) {
    const auto image = fwtest::make_table(c.spec);
    player_t player;
    ASSERT_EQ(player_open(&player, image.data(), image.size()), GT_OK) << c.name;
    const uint32_t duration = player.table.duration_us;
    for (uint32_t k = 0; k * c.step_us < 3 * duration; ++k) {
      const uint32_t t = player_time_us(&player);
      const size_t length = player_frame(&player);
      Frame frame;
      ASSERT_EQ(fwtest::decode_sync_write(std::vector<uint8_t>(player.packet, player.packet + length), &frame), "");
      ASSERT_EQ(frame.goals, fwtest::reference_goals(image, t)) << c.name << " t=" << t;
      player_advance(&player, c.step_us);
    }
  }
  // Jumps in any direction, with a partly prepared segment in between.
  const auto image = fwtest::make_table({});
  player_t player;
  ASSERT_EQ(player_open(&player, image.data(), image.size()), GT_OK);
  std::mt19937 rng(7);
  std::uniform_int_distribution<uint32_t> jump(0, 2 * player.table.duration_us);
  for (int i = 0; i < 500; ++i) {
    player_advance(&player, i % 3 == 0 ? jump(rng) : 8000u);
    const uint32_t t = player_time_us(&player);
    const size_t length = player_frame(&player);
    Frame frame;
    ASSERT_EQ(fwtest::decode_sync_write(std::vector<uint8_t>(player.packet, player.packet + length), &frame), "");
    ASSERT_EQ(frame.goals, fwtest::reference_goals(image, t)) << "t=" << t;
  }
}

// Protects the drain's bulk parser: dxl_parser_feed_bytes, fed any split of a stream of good, corrupted,
// truncated and garbage frames, gives the same results, in the same order, as feeding byte by byte.
TEST(DxlParser, FeedBytesMatchesFeedingOneByteAtATime) {
  std::mt19937 rng(11);
  std::vector<uint8_t> stream;
  for (int i = 0; i < 400; ++i) {
    std::vector<uint8_t> params(rng() % 12);
    for (auto &b : params) b = static_cast<uint8_t>(rng());
    std::vector<uint8_t> packet(DXL_OVERHEAD_BYTES + params.size());
    packet.resize(dxl_encode(packet.data(), packet.size(), static_cast<uint8_t>(rng() % 254), 0, params.data(), params.size()));
    switch (rng() % 5) {
      case 0: packet.back() ^= 0x5A; break;                 // bad checksum
      case 1: packet.resize(packet.size() / 2); break;      // cut short
      case 2: packet[3] = static_cast<uint8_t>(rng() % 2); break; // LEN below 2
      case 3: packet.insert(packet.begin(), static_cast<uint8_t>(rng())); break; // noise first
      default: break;
    }
    stream.insert(stream.end(), packet.begin(), packet.end());
  }
  struct Outcome {
    dxl_parse_result_t result;
    uint8_t id, error;
    std::vector<uint8_t> params;
    bool operator==(const Outcome &o) const {
      return result == o.result && id == o.id && error == o.error && params == o.params;
    }
  };
  auto record = [](dxl_parse_result_t r, const dxl_packet_t &p, std::vector<Outcome> *out) {
    Outcome o{r, 0, 0, {}};
    if (r == DXL_PARSE_PACKET || r == DXL_PARSE_BAD_CHECKSUM) {
      o.id = p.id;
      o.error = p.inst_or_error;
      o.params.assign(p.params, p.params + p.param_count);
    }
    out->push_back(o);
  };
  std::vector<Outcome> one_by_one, bulk;
  dxl_parser_t a;
  dxl_parser_reset(&a);
  for (uint8_t byte : stream) {
    dxl_packet_t p;
    dxl_parse_result_t r = dxl_parser_feed(&a, byte, &p);
    if (r != DXL_PARSE_PENDING) record(r, p, &one_by_one);
  }
  dxl_parser_t b;
  dxl_parser_reset(&b);
  size_t at = 0;
  while (at < stream.size()) {
    const size_t run = std::min<size_t>(stream.size() - at, 1 + rng() % 40);
    size_t i = 0;
    while (i < run) {
      dxl_packet_t p;
      dxl_parse_result_t r;
      const size_t used = dxl_parser_feed_bytes(&b, &stream[at + i], run - i, &p, &r);
      ASSERT_GT(used, 0u);
      ASSERT_LE(used, run - i);
      i += used;
      if (r != DXL_PARSE_PENDING) record(r, p, &bulk);
      else ASSERT_EQ(i, run) << "PENDING only when the bytes ran out";
    }
    at += run;
  }
  ASSERT_GT(one_by_one.size(), 150u); // many outcomes of every kind, not a stream the parser skips
  EXPECT_TRUE(one_by_one == bulk);
}

} // namespace

namespace {

std::vector<uint8_t> status(uint8_t error, std::vector<uint8_t> params = {}) {
  std::vector<uint8_t> packet(DXL_OVERHEAD_BYTES + params.size());
  packet.resize(dxl_encode(packet.data(), packet.size(), CT_CONTROLLER_ID, error, params.data(), params.size()));
  return packet;
}

// Protects the controller protocol's basics: PING and READ at ID 200 answer like a servo, with the
// control table's documented fields, one status packet per request.
TEST_F(FirmwareCore, ControllerAnswersPingAndRead) {
  const auto image = fwtest::make_table({});
  boot(image, /*autostart=*/false);
  pc_request(CT_CONTROLLER_ID, DXL_INST_PING, {});
  pc_request(CT_CONTROLLER_ID, DXL_INST_READ, {CT_MODEL, 4});
  pc_request(CT_CONTROLLER_ID, DXL_INST_READ, {CT_TICK_US, 6});
  app_tick(&app, 1);
  ASSERT_EQ(pc.sent.size(), 3u);
  EXPECT_EQ(pc.sent[0], status(0));
  EXPECT_EQ(pc.sent[1], status(0, {0x30, 0x05, CT_FIRMWARE_VERSION, CT_CONTROLLER_ID}));
  EXPECT_EQ(pc.sent[2], status(0, {0x40, 0x1F, image[GT_OFF_CRC32], image[GT_OFF_CRC32 + 1],
                                   image[GT_OFF_CRC32 + 2], image[GT_OFF_CRC32 + 3]}));
  EXPECT_EQ(app.controller.packets, 3u);
}

// Protects the WALK/STOP commands: a WRITE of COMMAND acts in the same tick, and its reply is sent.
TEST_F(FirmwareCore, ControllerWriteCommandWalksAndStops) {
  const auto image = fwtest::make_table({});
  boot(image, /*autostart=*/false);
  app_tick(&app, 1);
  EXPECT_EQ(app.state, APP_STATE_READY);
  pc_request(CT_CONTROLLER_ID, DXL_INST_WRITE, {CT_COMMAND, CT_COMMAND_WALK});
  app_tick(&app, 1);
  EXPECT_EQ(app.state, APP_STATE_WALK);
  expect_frame_at(image, 0, "first frame after WALK");
  pc_request(DXL_BROADCAST_ID, DXL_INST_WRITE, {CT_COMMAND, CT_COMMAND_STOP}); // broadcast: no reply
  app_tick(&app, 1);
  EXPECT_EQ(app.state, APP_STATE_STOPPING);
  EXPECT_LT(tick_until(APP_STATE_READY, 200), 200);
  ASSERT_EQ(pc.sent.size(), 1u);
  EXPECT_EQ(pc.sent[0], status(0));
}

// Protects the order of a command and the requests after it: a READ that arrives in the same tick as a
// WRITE of COMMAND, behind it, is answered only once the tick has acted on the command, so the PC reads
// STOPPING after its STOP was acknowledged, never the WALK before it (the race the SDK test once hit).
TEST_F(FirmwareCore, ControllerRequestBehindACommandSeesItsEffect) {
  const auto image = fwtest::make_table({});
  boot(image, /*autostart=*/false);
  app_tick(&app, 1);
  pc_request(CT_CONTROLLER_ID, DXL_INST_WRITE, {CT_COMMAND, CT_COMMAND_WALK});
  pc_request(CT_CONTROLLER_ID, DXL_INST_READ, {CT_STATE, 1});
  app_tick(&app, 1);
  ASSERT_EQ(pc.sent.size(), 1u) << "the READ waits for the next tick";
  EXPECT_EQ(pc.sent[0], status(0));
  app_tick(&app, 1);
  ASSERT_EQ(pc.sent.size(), 2u);
  EXPECT_EQ(pc.sent[1], status(0, {APP_STATE_WALK}));
  pc_request(CT_CONTROLLER_ID, DXL_INST_WRITE, {CT_COMMAND, CT_COMMAND_STOP});
  pc_request(CT_CONTROLLER_ID, DXL_INST_READ, {CT_STATE, 1});
  pc_request(CT_CONTROLLER_ID, DXL_INST_PING, {});
  app_tick(&app, 1);
  app_tick(&app, 1);
  ASSERT_EQ(pc.sent.size(), 5u);
  EXPECT_EQ(pc.sent[2], status(0));
  EXPECT_EQ(pc.sent[3], status(0, {APP_STATE_STOPPING}));
  EXPECT_EQ(pc.sent[4], status(0)) << "the requests behind the command all answer in the next tick";
}

// Protects the error answers: read-only or out-of-range fields are Range errors and change nothing, an
// unknown instruction is an Instruction error, a corrupted packet to ID 200 a Checksum error, and
// packets for other IDs get nothing.
TEST_F(FirmwareCore, ControllerErrorsAreReportedNotActedOn) {
  const auto image = fwtest::make_table({});
  boot(image, /*autostart=*/false);
  pc_request(CT_CONTROLLER_ID, DXL_INST_WRITE, {CT_STATE, APP_STATE_WALK});
  pc_request(CT_CONTROLLER_ID, DXL_INST_WRITE, {CT_COMMAND, 99});
  pc_request(CT_CONTROLLER_ID, DXL_INST_WRITE, {CT_COMMAND - 1, 0, CT_COMMAND_WALK}); // spans a read-only byte
  pc_request(CT_CONTROLLER_ID, DXL_INST_READ, {CT_BYTES - 1, 2});
  pc_request(CT_CONTROLLER_ID, DXL_INST_REG_WRITE, {CT_COMMAND, CT_COMMAND_WALK});
  pc_request(1, DXL_INST_PING, {});
  const std::vector<uint8_t> corrupted = {0xFF, 0xFF, CT_CONTROLLER_ID, 0x02, DXL_INST_PING, 0x00};
  pc.replies.insert(pc.replies.end(), corrupted.begin(), corrupted.end());
  app_tick(&app, 1);
  EXPECT_EQ(app.state, APP_STATE_READY);
  ASSERT_EQ(pc.sent.size(), 6u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(pc.sent[i], status(DXL_ERR_RANGE)) << "request " << i;
  EXPECT_EQ(pc.sent[4], status(DXL_ERR_INSTRUCTION));
  EXPECT_EQ(pc.sent[5], status(DXL_ERR_CHECKSUM));
  EXPECT_EQ(app.controller.bad_packets, 1u);
}

// Protects the 100 ms inter-byte rule: half a packet followed by silence is dropped, so the next
// packet is read cleanly instead of being glued to the stale half.
TEST_F(FirmwareCore, ControllerDropsAPacketInterruptedByAGap) {
  const auto image = fwtest::make_table({});
  boot(image, /*autostart=*/false);
  pc.replies = {0xFF, 0xFF, CT_CONTROLLER_ID, 0x04}; // a READ cut short
  step();
  for (uint32_t t = 0; t <= CONTROLLER_BYTE_GAP_US; t += APP_TICK_US_DEFAULT) step(); // silence
  pc_request(CT_CONTROLLER_ID, DXL_INST_PING, {});
  step();
  ASSERT_EQ(pc.sent.size(), 1u);
  EXPECT_EQ(pc.sent[0], status(0));
}

} // namespace

namespace {

class GyroCalibration : public FirmwareCore {
 protected:
  void boot_calibrating(bool autostart = true) {
    image = fwtest::make_table({});
    ASSERT_TRUE(board_posix_set_table(image.data(), image.size()));
    board_init();
    app_config_t config{autostart, GYRO_SAMPLES_DEFAULT, false, bioloid_robot};
    app_init(&app, &config);
    ASSERT_TRUE(board_tick_start(app.tick_us));
  }
  // Steps until the app leaves CALIBRATE (bounded), feeding each tick's gyro sample from `sample`.
  template <typename Sample> uint32_t calibrate(Sample sample) {
    uint32_t ticks = 0;
    do {
      sample(ticks);
      step();
    } while ((app.state == APP_STATE_BOOT || app.state == APP_STATE_CALIBRATE) && ++ticks < 1000);
    return ticks;
  }
  std::vector<uint8_t> image;
};

// Protects the calibration itself: a steady gyro gives its mean as the centre, balance stays enabled, and
// a walk requested during calibration waits for it (deferred, not refused) and then starts at key 0.
TEST_F(GyroCalibration, SteadyGyroGivesItsCentreAndTheWalkWaits) {
  boot_calibrating();
  uint32_t ticks = calibrate([](uint32_t t) {
    board_posix_set_adc(BOARD_ADC_GYRO_X, static_cast<uint16_t>(1000 + t % 3), true); // 1000..1002
    board_posix_set_adc(BOARD_ADC_GYRO_Y, 1200, true);
  });
  EXPECT_EQ(app.gyro.status, GYRO_OK);
  EXPECT_EQ(app.gyro.centre[1], 1200u);
  EXPECT_NEAR(app.gyro.centre[0], 1001, 1);
  EXPECT_FALSE(app.faults & APP_FAULT_NO_BALANCE);
  EXPECT_GE(ticks, GYRO_SAMPLES_DEFAULT * BOARD_ADC_SAMPLE_TICKS - 1) << "one sample per conversion, not per tick";
  EXPECT_EQ(app.state, APP_STATE_WALK);
  EXPECT_EQ(app.stats.walks_refused, 0u);
  ASSERT_EQ(bus.sent.size(), 1u);
  expect_frame_at(image, 0, "first frame after calibration");
  const auto table = fwtest::control_table(app);
  EXPECT_EQ(table[CT_GYRO_STATUS], GYRO_OK);
  EXPECT_EQ(table[CT_GYRO_Y_CENTRE] | table[CT_GYRO_Y_CENTRE + 1] << 8, 1200);
}

// Protects "no gyro": without ADC samples calibration gives up quickly, flags NO_BALANCE, and walks.
TEST_F(GyroCalibration, MissingGyroIsFlaggedAndTheRobotStillWalks) {
  boot_calibrating();
  uint32_t ticks = calibrate([](uint32_t) {});
  EXPECT_EQ(app.gyro.status, GYRO_ABSENT);
  EXPECT_TRUE(app.faults & APP_FAULT_NO_BALANCE);
  EXPECT_LE(ticks, GYRO_ABSENT_TICKS + BOARD_ADC_SAMPLE_TICKS);
  EXPECT_EQ(app.state, APP_STATE_WALK);
}

// Protects the steadiness check: a gyro that moves (robot not at rest) gives no centre.
TEST_F(GyroCalibration, MovingGyroIsUnsteady) {
  boot_calibrating(false);
  calibrate([](uint32_t t) {
    board_posix_set_adc(BOARD_ADC_GYRO_X, 1000, true);
    board_posix_set_adc(BOARD_ADC_GYRO_Y, static_cast<uint16_t>(t % 4 < 2 ? 1160 : 1240), true); // SD 40
  });
  EXPECT_EQ(app.gyro.status, GYRO_UNSTEADY);
  EXPECT_TRUE(app.faults & APP_FAULT_NO_BALANCE);
  EXPECT_EQ(app.state, APP_STATE_READY);
}

// Protects the plausibility check: a steady but implausible level (an unplugged port reads near 0) is
// not taken for a centre.
TEST_F(GyroCalibration, ImplausibleCentreIsRejected) {
  boot_calibrating(false);
  calibrate([](uint32_t) {
    board_posix_set_adc(BOARD_ADC_GYRO_X, 12, true);
    board_posix_set_adc(BOARD_ADC_GYRO_Y, 1200, true);
  });
  EXPECT_EQ(app.gyro.status, GYRO_IMPLAUSIBLE);
  EXPECT_TRUE(app.faults & APP_FAULT_NO_BALANCE);
}

// Protects a stop during calibration: it cancels the pending walk.
TEST_F(GyroCalibration, StopDuringCalibrationCancelsThePendingWalk) {
  boot_calibrating(/*autostart=*/true);
  step();
  EXPECT_EQ(app.state, APP_STATE_CALIBRATE);
  app_request_stop(&app);
  calibrate([](uint32_t) {});
  EXPECT_EQ(app.state, APP_STATE_READY);
  EXPECT_TRUE(bus.sent.empty());
}

} // namespace
