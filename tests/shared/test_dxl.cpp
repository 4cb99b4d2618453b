#include <gtest/gtest.h>

#include <vector>

#include "gait/dxl.h"

namespace {

std::vector<uint8_t> encode(uint8_t id, uint8_t inst, std::vector<uint8_t> params) {
  std::vector<uint8_t> out(DXL_PACKET_BYTES_MAX);
  size_t n = dxl_encode(out.data(), out.size(), id, inst, params.data(), params.size());
  out.resize(n);
  return out;
}

std::vector<dxl_parse_result_t> feed_all(dxl_parser_t &parser, const std::vector<uint8_t> &bytes,
                                         dxl_packet_t &packet) {
  std::vector<dxl_parse_result_t> results;
  for (uint8_t b : bytes) {
    dxl_parse_result_t r = dxl_parser_feed(&parser, b, &packet);
    if (r != DXL_PARSE_PENDING) results.push_back(r);
  }
  return results;
}

}  // namespace

// The WRITE example of the ROBOTIS Protocol 1.0 page encodes byte for byte (ID 1, address 0x0C, 2 bytes).
TEST(DxlCodec, EncodesTheManualWriteExample) {
  EXPECT_EQ(encode(1, DXL_INST_WRITE, {0x0C, 0x64, 0xAA}),
            (std::vector<uint8_t>{0xFF, 0xFF, 0x01, 0x05, 0x03, 0x0C, 0x64, 0xAA, 0xDC}));
}

// The SYNC_WRITE example of the manual (IDs 0 and 1, address 0x1E, 4 bytes each) encodes byte for byte.
TEST(DxlCodec, EncodesTheManualSyncWriteExample) {
  const uint8_t ids[] = {0x00, 0x01};
  const uint8_t data[] = {0x10, 0x00, 0x50, 0x01, 0x20, 0x02, 0x60, 0x03};
  std::vector<uint8_t> out(DXL_PACKET_BYTES_MAX);
  size_t n = dxl_encode_sync_write(out.data(), out.size(), AX_GOAL_POSITION, 4, ids, data, 2);
  out.resize(n);
  const std::vector<uint8_t> expected = {0xFF, 0xFF, 0xFE, 0x0E, 0x83, 0x1E, 0x04, 0x00, 0x10,
                                         0x00, 0x50, 0x01, 0x01, 0x20, 0x02, 0x60, 0x03, 0x67};
  EXPECT_EQ(out, expected);
}

// An 18-servo goal-position SYNC_WRITE is 62 bytes with LEN 58, the figure the bus budget rests on.
TEST(DxlCodec, EighteenServoGoalSyncWriteIs62Bytes) {
  uint8_t ids[18], data[36];
  for (int i = 0; i < 18; ++i) {
    ids[i] = static_cast<uint8_t>(i + 1);
    data[2 * i] = dxl_lo(512);
    data[2 * i + 1] = dxl_hi(512);
  }
  uint8_t out[DXL_PACKET_BYTES_MAX];
  size_t n = dxl_encode_sync_write(out, sizeof out, AX_GOAL_POSITION, 2, ids, data, 18);
  EXPECT_EQ(n, 62u);
  EXPECT_EQ(out[3], 58u);
}

// A packet that does not fit the caller's buffer is refused, not truncated.
TEST(DxlCodec, RefusesPacketsLargerThanTheBuffer) {
  uint8_t out[8];
  const uint8_t params[] = {1, 2, 3};
  EXPECT_EQ(dxl_encode(out, sizeof out, 1, DXL_INST_WRITE, params, sizeof params), 0u);
  EXPECT_EQ(dxl_encode(out, sizeof out, 1, DXL_INST_WRITE, params, 2), 8u);
}

// The parser returns what the encoder wrote, parameters included.
TEST(DxlParser, RoundTripsAnEncodedPacket) {
  dxl_parser_t parser;
  dxl_parser_reset(&parser);
  dxl_packet_t packet{};
  auto results = feed_all(parser, encode(7, DXL_INST_READ, {AX_PRESENT_POSITION, 2}), packet);
  ASSERT_EQ(results, (std::vector<dxl_parse_result_t>{DXL_PARSE_PACKET}));
  EXPECT_EQ(packet.id, 7);
  EXPECT_EQ(packet.inst_or_error, DXL_INST_READ);
  ASSERT_EQ(packet.param_count, 2);
  EXPECT_EQ(packet.params[0], AX_PRESENT_POSITION);
  EXPECT_EQ(packet.params[1], 2);
}

// A flipped bit is reported as a checksum error, and the parser resynchronises on the next packet.
TEST(DxlParser, ReportsBadChecksumAndResynchronises) {
  dxl_parser_t parser;
  dxl_parser_reset(&parser);
  dxl_packet_t packet{};
  auto bad = encode(3, DXL_INST_WRITE, {AX_LED, 1});
  bad[6] ^= 0x01;
  auto good = encode(4, DXL_INST_PING, {});
  std::vector<uint8_t> stream = {0x00, 0x42};  // line noise before the first header
  stream.insert(stream.end(), bad.begin(), bad.end());
  stream.insert(stream.end(), good.begin(), good.end());
  auto results = feed_all(parser, stream, packet);
  ASSERT_EQ(results, (std::vector<dxl_parse_result_t>{DXL_PARSE_BAD_CHECKSUM, DXL_PARSE_PACKET}));
  EXPECT_EQ(packet.id, 4);
  EXPECT_EQ(packet.inst_or_error, DXL_INST_PING);
}

// Extra 0xFF bytes before the ID are header, as on a real bus after idle-line glitches.
TEST(DxlParser, AcceptsARepeatedHeaderByte) {
  dxl_parser_t parser;
  dxl_parser_reset(&parser);
  dxl_packet_t packet{};
  auto ping = encode(9, DXL_INST_PING, {});
  ping.insert(ping.begin(), 0xFF);
  EXPECT_EQ(feed_all(parser, ping, packet), (std::vector<dxl_parse_result_t>{DXL_PARSE_PACKET}));
  EXPECT_EQ(packet.id, 9);
}

// A LEN below 2 cannot frame a packet: the parser drops it instead of waiting for bytes forever.
TEST(DxlParser, DropsImpossibleLength) {
  dxl_parser_t parser;
  dxl_parser_reset(&parser);
  dxl_packet_t packet{};
  EXPECT_EQ(feed_all(parser, {0xFF, 0xFF, 0x01, 0x01}, packet),
            (std::vector<dxl_parse_result_t>{DXL_PARSE_BAD_LENGTH}));
}

// A parser bounded by dxl_parser_expect drops a frame whose LEN is above the bound at that byte and
// finds the next header, so a corrupted LEN cannot swallow the packets behind it; dxl_parser_reset
// lifts the bound, and the parser's own restarts between packets keep it.
TEST(DxlParser, ExpectBoundsTheLength) {
  dxl_parser_t parser;
  dxl_parser_expect(&parser, 4);
  dxl_packet_t packet{};
  auto corrupt = encode(3, 0, {1, 2});
  corrupt[3] = 0xFF;
  std::vector<uint8_t> stream = corrupt;
  for (uint8_t id = 4; id <= 5; ++id) {
    auto good = encode(id, 0, {7, 8});
    stream.insert(stream.end(), good.begin(), good.end());
  }
  EXPECT_EQ(feed_all(parser, stream, packet),
            (std::vector<dxl_parse_result_t>{DXL_PARSE_BAD_LENGTH, DXL_PARSE_PACKET, DXL_PARSE_PACKET}));
  EXPECT_EQ(packet.id, 5);
  EXPECT_EQ(feed_all(parser, encode(6, 0, {1, 2, 3}), packet), (std::vector<dxl_parse_result_t>{DXL_PARSE_BAD_LENGTH}));
  EXPECT_EQ(packet.id, 6) << "a dropped frame still names its sender";
  dxl_parser_reset(&parser);
  EXPECT_EQ(feed_all(parser, encode(6, 0, {1, 2, 3}), packet), (std::vector<dxl_parse_result_t>{DXL_PARSE_PACKET}));
}
