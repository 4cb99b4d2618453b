// Helpers shared by the firmware tests: table images built with the shared writer, a decoder for the
// SYNC_WRITE frames the firmware sends, and the reference goal positions they must carry.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "gait/dxl.h"
#include "gait/table.h"

namespace fwtest {

struct TableSpec {
  uint8_t joints = 18;
  uint16_t keys = 9;
  uint16_t tick_us = 8000;
  uint16_t flags = GT_FLAG_LOOP;
  uint32_t period_us = 1000000; // time of the last key
  uint8_t first_id = 1;         // joint j has Dynamixel ID first_id + j
};

// A table whose joints follow sines of different amplitude and phase around 512, with exact
// derivatives as key velocities; looping tables repeat the first key last.
std::vector<uint8_t> make_table(const TableSpec &spec = {});

// One decoded SYNC_WRITE of Goal Position.
struct Frame {
  std::vector<uint8_t> ids;
  std::vector<uint16_t> goals;
};

// Decodes one complete packet with the shared parser. Returns an empty string and fills *frame if it is
// a valid SYNC_WRITE (broadcast ID, AX_GOAL_POSITION, 2 data bytes, checksum), else what is wrong.
std::string decode_sync_write(const std::vector<uint8_t> &packet, Frame *frame);

// Goal positions of every joint at t_us, computed with a fresh interpolator (no segment cache).
std::vector<uint16_t> reference_goals(const std::vector<uint8_t> &image, uint32_t t_us);

// Splits a byte stream into complete packets with the shared parser; bad frames are counted.
struct PacketSplitter {
  dxl_parser_t parser{};
  unsigned bad = 0;
  PacketSplitter() { dxl_parser_reset(&parser); }
  // Feeds bytes; every complete, checksum-valid packet is appended to out (raw bytes, from FF FF).
  void feed(const uint8_t *bytes, size_t n, std::vector<std::vector<uint8_t>> *out);
};

} // namespace fwtest

namespace fwtest {

// Runs argv[0] with arguments to completion; returns its exit status (-1 if it did not exit normally)
// and its standard error in *err.
int run_process(const std::vector<std::string> &argv, std::string *err);
// Starts argv[0] in the background with stdout and stderr sent to log_path; returns its pid or -1.
int spawn_process(const std::vector<std::string> &argv, const std::string &log_path);
// Writes bytes to a file; false on failure.
bool write_file(const std::string &path, const std::vector<uint8_t> &bytes);
// A fresh empty directory under TMPDIR (or /tmp) for one test.
std::string make_temp_dir();

} // namespace fwtest
