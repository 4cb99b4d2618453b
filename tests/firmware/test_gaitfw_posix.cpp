// gaitfw-posix as a process: the POSIX board's command line, its pseudo-terminal port and its errors.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "firmware_test_support.h"

#ifndef GAITFW_POSIX
#error "GAITFW_POSIX must name the gaitfw-posix executable"
#endif

namespace {

class GaitfwPosix : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fwtest::make_temp_dir();
    ASSERT_FALSE(dir.empty());
    table_path = dir + "/walk.gtbl";
    image = fwtest::make_table({});
    ASSERT_TRUE(fwtest::write_file(table_path, image));
  }
  void TearDown() override {
    if (!dir.empty()) (void)system(("rm -rf '" + dir + "'").c_str());
  }

  // Checks a byte stream for exactly `ticks` SYNC_WRITE frames of the table at ticks 0, 1, 2, ...
  void expect_stream(const std::vector<uint8_t> &bytes, size_t ticks) {
    fwtest::PacketSplitter splitter;
    std::vector<std::vector<uint8_t>> packets;
    splitter.feed(bytes.data(), bytes.size(), &packets);
    EXPECT_EQ(splitter.bad, 0u);
    ASSERT_EQ(packets.size(), ticks);
    for (size_t k = 0; k < packets.size(); ++k) {
      fwtest::Frame frame;
      ASSERT_EQ(fwtest::decode_sync_write(packets[k], &frame), "") << "packet " << k;
      ASSERT_EQ(frame.goals, fwtest::reference_goals(image, static_cast<uint32_t>(k * 8000 % 1000000)))
          << "packet " << k;
    }
  }

  std::string dir, table_path;
  std::vector<uint8_t> image;
};

// Protects the host process's bus: on a pseudo-terminal it streams one valid SYNC_WRITE per tick of the
// table, with the reference goal positions, then exits 0 after --ticks.
TEST_F(GaitfwPosix, StreamsTheTableOnAPseudoTerminal) {
  int master = posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  ASSERT_EQ(grantpt(master), 0);
  ASSERT_EQ(unlockpt(master), 0);
  std::string slave = ptsname(master);
  // Hold the slave open too, so the master never reads EIO while the child opens or closes it.
  int slave_keep = open(slave.c_str(), O_RDWR | O_NOCTTY);
  ASSERT_GE(slave_keep, 0);
  const size_t ticks = 300; // more than a pty buffer: the child must be read while it runs
  int pid = fwtest::spawn_process({GAITFW_POSIX, "--table", table_path, "--dxl", slave, "--ticks",
                                   std::to_string(ticks), "--quiet"},
                                  dir + "/gaitfw.log");
  ASSERT_GT(pid, 0);
  std::vector<uint8_t> bytes;
  int status = 0;
  bool exited = false;
  for (int idle = 0; idle < 50;) { // until the child is gone and 0.5 s pass without bytes
    struct pollfd pfd = {master, POLLIN, 0};
    if (poll(&pfd, 1, 10) > 0 && (pfd.revents & POLLIN)) {
      uint8_t buf[4096];
      ssize_t n = read(master, buf, sizeof buf);
      if (n > 0) {
        bytes.insert(bytes.end(), buf, buf + n);
        idle = 0;
        continue;
      }
    }
    if (!exited && waitpid(pid, &status, WNOHANG) == pid) exited = true;
    if (exited) ++idle;
  }
  close(slave_keep);
  close(master);
  ASSERT_TRUE(exited);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  expect_stream(bytes, ticks);
}

// Protects the capture mode: a --dxl path that does not exist becomes a file holding exactly the packets.
TEST_F(GaitfwPosix, CapturesToAFileThatDidNotExist) {
  std::string capture = dir + "/bus.bin";
  std::string err;
  ASSERT_EQ(fwtest::run_process({GAITFW_POSIX, "--table", table_path, "--dxl", capture, "--ticks", "40"}, &err), 0)
      << err;
  EXPECT_NE(err.find("40 ticks (0 missed), 40 frames, state WALK"), std::string::npos) << err;
  std::ifstream in(capture, std::ios::binary);
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  expect_stream(bytes, 40);
}

// Protects the bad-input rule: a corrupted table is one line naming the file and the problem, exit 2.
TEST_F(GaitfwPosix, CorruptTableIsAOneLineErrorAndExit2) {
  image[GT_HEADER_BYTES + 3] ^= 0x40;
  ASSERT_TRUE(fwtest::write_file(table_path, image));
  std::string err;
  EXPECT_EQ(fwtest::run_process({GAITFW_POSIX, "--table", table_path, "--ticks", "5"}, &err), 2);
  EXPECT_EQ(err, "gaitfw-posix: " + table_path + ": CRC-32 mismatch\n");
}

// Protects the bad-input rule for a missing file, an oversized one and a missing option.
TEST_F(GaitfwPosix, MissingOrOversizedTableAndBadOptionsExit2) {
  std::string err;
  EXPECT_EQ(fwtest::run_process({GAITFW_POSIX, "--table", dir + "/none.gtbl", "--ticks", "5"}, &err), 2);
  EXPECT_EQ(err, "gaitfw-posix: " + dir + "/none.gtbl: cannot open: No such file or directory\n");

  std::string big = dir + "/big.gtbl";
  ASSERT_TRUE(fwtest::write_file(big, std::vector<uint8_t>(GT_TABLE_BYTES_MAX + 1u, 0)));
  EXPECT_EQ(fwtest::run_process({GAITFW_POSIX, "--table", big, "--ticks", "5"}, &err), 2);
  EXPECT_EQ(err, "gaitfw-posix: " + big + ": larger than a flash bank (16384 bytes)\n");

  EXPECT_EQ(fwtest::run_process({GAITFW_POSIX, "--ticks", "5"}, &err), 2);
  EXPECT_NE(err.find("--table FILE is required"), std::string::npos);
  EXPECT_EQ(fwtest::run_process({GAITFW_POSIX, "--table", table_path, "--ticks", "zero"}, &err), 2);
  EXPECT_NE(err.find("--ticks needs a positive whole number"), std::string::npos);
  EXPECT_EQ(fwtest::run_process({GAITFW_POSIX, "--help"}, &err), 0);
}

// Protects real-time mode and clean shutdown: without --ticks it runs on the wall clock until SIGTERM and
// then exits 0 with its summary.
TEST_F(GaitfwPosix, RealtimeRunsUntilSigterm) {
  std::string capture = dir + "/bus.bin", log = dir + "/gaitfw.log";
  int pid = fwtest::spawn_process({GAITFW_POSIX, "--table", table_path, "--dxl", capture}, log);
  ASSERT_GT(pid, 0);
  usleep(300000); // about 37 ticks of 8 ms
  ASSERT_EQ(kill(pid, SIGTERM), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  std::ifstream in(capture, std::ios::binary);
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  fwtest::PacketSplitter splitter;
  std::vector<std::vector<uint8_t>> packets;
  splitter.feed(bytes.data(), bytes.size(), &packets);
  EXPECT_EQ(splitter.bad, 0u);
  // 300 ms at 125 Hz is ~37 frames; allow for a slow start-up and a loaded machine.
  EXPECT_GE(packets.size(), 20u);
  EXPECT_LE(packets.size(), 45u);
}

} // namespace
