#include <gtest/gtest.h>

#include <cstring>

#include "gait/crc32.h"

// The CRC-32 matches the published check value of the IEEE/zlib CRC ("123456789" -> 0xCBF43926).
TEST(Crc32, MatchesTheStandardCheckValue) {
  const char *check = "123456789";
  EXPECT_EQ(gait_crc32(check, std::strlen(check)), 0xCBF43926u);
}

// Folding a buffer in pieces gives the same CRC as one pass, so tables can be checked bank by bank.
TEST(Crc32, IncrementalEqualsOneShot) {
  const char *text = "The quick brown fox jumps over the lazy dog";
  size_t n = std::strlen(text);
  uint32_t running = GAIT_CRC32_INIT;
  running = gait_crc32_update(running, text, 10);
  running = gait_crc32_update(running, text + 10, n - 10);
  EXPECT_EQ(gait_crc32_final(running), gait_crc32(text, n));
  EXPECT_EQ(gait_crc32(text, n), 0x414FA339u);  // zlib.crc32 of the same text
}

// An empty buffer has CRC 0, as in zlib.
TEST(Crc32, EmptyIsZero) { EXPECT_EQ(gait_crc32("", 0), 0u); }
