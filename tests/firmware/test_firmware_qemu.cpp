// The real CM-530 image in QEMU: the unmodified gait_firmware.elf, behind a boot stub that stands in for
// the ROBOTIS bootloader, on Debian's qemu-system-arm (machine stm32vldiscovery). Its USART1 (serial0,
// the Dynamixel bus) and USART3 (serial2, the PC link) go to Unix sockets. The test talks the controller
// protocol on the PC link, commands WALK, and checks the Dynamixel stream against the table compiled
// into the image's bank 0, read back out of the ELF itself. The Dynamixel socket is served by the
// simulated AX-12A bus (host/simbus), which answers the firmware's status polls as the servos would.
//
// Emulator facts this relies on (QEMU 7.2): RCC is not modelled, so every ready flag reads 0 and the
// firmware's clock set-up takes its fallbacks, ending on HSI at 8 MHz as far as it can tell; SysTick
// meanwhile counts the machine's fixed 24 MHz system clock (hw/arm/stm32vldiscovery.c, SYSCLK_FRQ). The
// tick therefore comes 24/8 = 3 times faster than on the robot, and the test expects exactly that: had
// the firmware believed it ran at 72 MHz (no fallback), ticks would come 3 times slower instead.
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "app.h"
#include "board.h"
#include "control_table.h"
#include "firmware_test_support.h"
#include "gait/simbus/bus.hpp"

namespace {

constexpr uint32_t kAppBase = 0x08003000;          // CM530_APP_BASE: where the bootloader jumps
constexpr double kEmulatorSysTickHz = 24e6;        // stm32vldiscovery SYSCLK_FRQ
constexpr double kFirmwareBelievedHz = 8e6;        // HSI, after both clock fallbacks
constexpr size_t kPacketsWanted = 400;
constexpr int kConnectTimeoutMs = 10000;
constexpr int kRunTimeoutMs = 30000;
constexpr int kReplyTimeoutMs = 2000;     // the controller answers at its next tick
constexpr int kBootTimeoutMs = 10000;     // boot includes the clock fallbacks' timeouts
constexpr int kBootPings = 50;
constexpr int kQuietBeforeWalkMs = 300;   // READY must not stream
constexpr uint32_t kMaxTickGap = 8;                // a frame may skip this many ticks after a stall
// Host load can only make the emulated clock lag (a descheduled QEMU delivers one late SysTick for several
// periods), so the window is lopsided; a wrong clock belief would be off by a factor of 3 or 9. The slow
// side allows 2x: with the simulated servos answering from a thread, a loaded host (load average 8 on
// 2 cores was seen) lagged by up to 1.6x.
constexpr double kTickFastest = 0.85, kTickSlowest = 2.0;

std::string env(const char *name) {
  const char *value = std::getenv(name);
  return value != nullptr ? value : "";
}

bool file_exists(const std::string &path) { return !path.empty() && access(path.c_str(), R_OK) == 0; }

std::vector<uint8_t> read_file(const std::string &path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

uint32_t rd32(const std::vector<uint8_t> &b, size_t at) {
  return b[at] | (b[at + 1] << 8) | (b[at + 2] << 16) | (uint32_t{b[at + 3]} << 24);
}
uint16_t rd16(const std::vector<uint8_t> &b, size_t at) { return static_cast<uint16_t>(b[at] | (b[at + 1] << 8)); }

// One section of a little-endian ELF32 file, found by name.
struct Section {
  bool found = false;
  uint32_t addr = 0;
  std::vector<uint8_t> bytes;
};

Section elf_section(const std::vector<uint8_t> &elf, const std::string &name) {
  Section s;
  const uint8_t ident[] = {0x7F, 'E', 'L', 'F', 1 /* 32-bit */, 1 /* little-endian */};
  if (elf.size() < 52 || std::memcmp(elf.data(), ident, sizeof ident) != 0) return s;
  const uint32_t shoff = rd32(elf, 0x20);
  const uint16_t shentsize = rd16(elf, 0x2E), shnum = rd16(elf, 0x30), shstrndx = rd16(elf, 0x32);
  auto header = [&](uint16_t i) { return size_t{shoff} + size_t{i} * shentsize; };
  if (shstrndx >= shnum || header(shnum) > elf.size()) return s;
  const uint32_t strtab = rd32(elf, header(shstrndx) + 0x10);
  for (uint16_t i = 0; i < shnum; ++i) {
    const size_t h = header(i);
    const std::string section_name(reinterpret_cast<const char *>(elf.data() + strtab + rd32(elf, h)));
    if (section_name != name) continue;
    const uint32_t offset = rd32(elf, h + 0x10), size = rd32(elf, h + 0x14);
    if (size_t{offset} + size > elf.size()) return s;
    s.found = true;
    s.addr = rd32(elf, h + 0x0C);
    s.bytes.assign(elf.begin() + offset, elf.begin() + offset + size);
    return s;
  }
  return s;
}

int connect_unix(const std::string &path, int timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (std::chrono::steady_clock::now() < deadline) {
    int fd = socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path.c_str(), sizeof addr.sun_path - 1);
    if (connect(fd, reinterpret_cast<sockaddr *>(&addr), sizeof addr) == 0) return fd;
    close(fd);
    usleep(20000);
  }
  return -1;
}

// Reads complete packets from fd for up to timeout_ms, stopping early once `want` have arrived.
std::vector<std::vector<uint8_t>> read_packets(int fd, fwtest::PacketSplitter *splitter, size_t want, int timeout_ms) {
  std::vector<std::vector<uint8_t>> packets;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (packets.size() < want && std::chrono::steady_clock::now() < deadline) {
    struct pollfd pfd = {fd, POLLIN, 0};
    if (poll(&pfd, 1, 20) <= 0) continue;
    uint8_t buf[512];
    ssize_t n = read(fd, buf, sizeof buf);
    if (n <= 0) break;
    splitter->feed(buf, static_cast<size_t>(n), &packets);
  }
  return packets;
}

// Sends one instruction packet to the controller and returns its status packet (empty on timeout),
// trying up to `attempts` times: bytes that reach USART3 before the firmware enables it are dropped.
std::vector<uint8_t> transact(int fd, uint8_t instruction, const std::vector<uint8_t> &params, int attempts = 1,
                              int timeout_ms = kReplyTimeoutMs) {
  std::vector<uint8_t> request(DXL_OVERHEAD_BYTES + params.size());
  request.resize(dxl_encode(request.data(), request.size(), CT_CONTROLLER_ID, instruction, params.data(), params.size()));
  for (int i = 0; i < attempts; ++i) {
    if (write(fd, request.data(), request.size()) != static_cast<ssize_t>(request.size())) return {};
    fwtest::PacketSplitter splitter;
    auto replies = read_packets(fd, &splitter, 1, timeout_ms);
    if (!replies.empty()) return replies.front();
  }
  return {};
}

struct TimedPacket {
  std::vector<uint8_t> bytes;
  double t_s;
};

// The simulated AX-12A bus on QEMU's USART1: a thread feeds every byte the firmware sends to a
// gait::simbus::Bus holding the table's servos and writes their status packets straight back, as the
// half-duplex line would, and keeps each SYNC_WRITE frame with its arrival time.
class ServedBus {
 public:
  ServedBus(int fd, const gt_table_t &table)
      : fd_(fd), bus_(std::vector<uint8_t>(table.dxl_id, table.dxl_id + table.joint_count)),
        start_(std::chrono::steady_clock::now()), thread_([this] { run(); }) {}
  ~ServedBus() { stop(); }
  void stop() {
    if (running_.exchange(false)) thread_.join();
  }
  size_t frame_count() {
    std::lock_guard<std::mutex> lock(mutex_);
    return frames_.size();
  }
  std::vector<TimedPacket> frames_since(size_t from) {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::vector<TimedPacket>(frames_.begin() + static_cast<long>(std::min(from, frames_.size())), frames_.end());
  }
  size_t reads() { return reads_.load(); }
  unsigned bad() { return bad_.load(); }

 private:
  void run() {
    while (running_.load()) {
      struct pollfd pfd = {fd_, POLLIN, 0};
      if (poll(&pfd, 1, 20) <= 0) continue;
      uint8_t buf[512];
      ssize_t n = read(fd_, buf, sizeof buf);
      if (n <= 0) break;
      const double t_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
      std::vector<std::vector<uint8_t>> got;
      splitter_.feed(buf, static_cast<size_t>(n), &got);
      bad_.store(splitter_.bad);
      std::vector<uint8_t> replies = gait::simbus::Bus::wire_bytes(bus_.feed(buf, static_cast<size_t>(n)));
      if (!replies.empty()) (void)!write(fd_, replies.data(), replies.size());
      std::lock_guard<std::mutex> lock(mutex_);
      for (auto &p : got) {
        if (p[4] == DXL_INST_SYNC_WRITE) frames_.push_back({std::move(p), t_s});
        else if (p[4] == DXL_INST_READ) reads_++;
      }
    }
  }

  int fd_;
  gait::simbus::Bus bus_;
  fwtest::PacketSplitter splitter_;
  std::chrono::steady_clock::time_point start_;
  std::mutex mutex_;
  std::vector<TimedPacket> frames_;
  std::atomic<size_t> reads_{0};
  std::atomic<unsigned> bad_{0};
  std::atomic<bool> running_{true};
  std::thread thread_; // last: starts once everything it uses exists
};

uint32_t ct_u16(const std::vector<uint8_t> &status, unsigned address) {
  return status[DXL_PREFIX_BYTES + address] | (status[DXL_PREFIX_BYTES + address + 1] << 8);
}

// Protects the whole CM-530 path in the emulator: the unmodified image boots behind the bootloader
// stand-in, survives the missing RCC by falling back to HSI, and streams valid SYNC_WRITE frames of its
// compiled-in table, one per tick from the first key on, at the tick rate its clock belief implies. On
// the way it answers the controller protocol, polls the servos on the simulated bus, moves from where
// they are to the table's first key and then holds still, and notices the missing gyro (QEMU's ADC never
// converts) and runs without balance.
TEST(FirmwareQemu, StreamsItsCompiledInTableAtTheConfiguredRate) {
  const std::string qemu = env("GAIT_QEMU"), elf_path = env("GAIT_FIRMWARE_ELF"), stub = env("GAIT_BOOT_STUB_ELF");
  if (!file_exists(qemu) || access(qemu.c_str(), X_OK) != 0)
    GTEST_SKIP() << "qemu-system-arm not found (GAIT_QEMU='" << qemu
                 << "'); install Debian's qemu-system-arm to run the firmware in the emulator";
  ASSERT_TRUE(file_exists(elf_path) && file_exists(stub))
      << "firmware image missing: '" << elf_path << "', '" << stub
      << "'. Build it first: cmake --preset firmware && cmake --build --preset firmware";

  const auto elf = read_file(elf_path);
  const Section vectors = elf_section(elf, ".isr_vector");
  ASSERT_TRUE(vectors.found);
  EXPECT_EQ(vectors.addr, kAppBase) << "the vector table must sit where the bootloader jumps";
  const Section bank = elf_section(elf, ".gait_bank0");
  ASSERT_TRUE(bank.found) << "no .gait_bank0 section in " << elf_path;
  const std::vector<uint8_t> &image = bank.bytes;
  gt_table_t table;
  ASSERT_EQ(gt_table_open(&table, image.data(), image.size()), GT_OK) << "the compiled-in table does not open";
  ASSERT_TRUE(table.flags & GT_FLAG_LOOP) << "this test follows a looping table through several ticks";

  const std::string dir = fwtest::make_temp_dir();
  ASSERT_FALSE(dir.empty());
  const std::string dxl_sock = dir + "/usart1.sock", pc_sock = dir + "/usart3.sock", log = dir + "/qemu.log";
  std::vector<std::string> qemu_argv = {
      qemu, "-M", "stm32vldiscovery", "-nodefaults", "-display", "none", "-monitor", "none",
      "-chardev", "socket,id=dxl,path=" + dxl_sock + ",server=on,wait=on",
      "-chardev", "socket,id=pc,path=" + pc_sock + ",server=on,wait=on",
      "-serial", "chardev:dxl", "-serial", "null", "-serial", "chardev:pc",
      "-kernel", stub, "-device", "loader,file=" + elf_path};
  // GAIT_QEMU_ICOUNT=0 runs one instruction per virtual nanosecond, so the firmware's TICK_CYCLES (24 MHz
  // SysTick counts) measure instructions: x 1000 / 24. The tick-rate checks below then do not hold.
  const std::string icount = env("GAIT_QEMU_ICOUNT");
  if (!icount.empty()) {
    qemu_argv.push_back("-icount");
    qemu_argv.push_back("shift=" + icount);
  }
  // wait=on: QEMU starts the machine only once both sockets have a client, so no byte is lost.
  const int pid = fwtest::spawn_process(qemu_argv, log);
  ASSERT_GT(pid, 0);
  const int fd = connect_unix(dxl_sock, kConnectTimeoutMs);
  const int pc = fd >= 0 ? connect_unix(pc_sock, kConnectTimeoutMs) : -1;
  std::unique_ptr<ServedBus> servos;
  if (fd >= 0) servos = std::make_unique<ServedBus>(fd, table);
  auto stop_qemu = [&] {
    if (servos) servos->stop();
    if (fd >= 0) close(fd);
    if (pc >= 0) close(pc);
    kill(pid, SIGTERM);
    int status = 0;
    waitpid(pid, &status, 0);
  };
  if (pc < 0) stop_qemu();
  ASSERT_GE(pc, 0) << "could not connect to QEMU's USART sockets; see " << log;

  // The controller answers at ID 200 and reports what it found: no RCC (both clock fallbacks), no ADC
  // conversions (so no gyro), a valid table, and READY, not walking.
  fwtest::PacketSplitter ignored;
  std::vector<uint8_t> ping = transact(pc, DXL_INST_PING, {}, kBootPings, kBootTimeoutMs / kBootPings);
  (void)read_packets(pc, &ignored, SIZE_MAX, kReplyTimeoutMs / 10); // a late answer to an earlier attempt
  // CALIBRATE gives up on the gyro within GYRO_ABSENT_TICKS; then READY.
  std::vector<uint8_t> state;
  const auto ready_by = std::chrono::steady_clock::now() + std::chrono::milliseconds(kBootTimeoutMs);
  do state = transact(pc, DXL_INST_READ, {CT_STATE, 1});
  while (state.size() == DXL_OVERHEAD_BYTES + 1u && state[DXL_PREFIX_BYTES] == APP_STATE_CALIBRATE &&
         std::chrono::steady_clock::now() < ready_by);
  // READY moves from the servos' present positions to the first key, then holds: no more frames.
  bool quiet = false;
  size_t ready_frames = 0;
  const auto posed_by = std::chrono::steady_clock::now() + std::chrono::milliseconds(kBootTimeoutMs);
  while (!quiet && std::chrono::steady_clock::now() < posed_by) {
    ready_frames = servos->frame_count();
    usleep(kQuietBeforeWalkMs * 1000);
    quiet = servos->frame_count() == ready_frames;
  }
  std::vector<uint8_t> table_read = transact(pc, DXL_INST_READ, {0, CT_BYTES});
  const size_t walk_from = servos->frame_count();
  std::vector<uint8_t> walk = transact(pc, DXL_INST_WRITE, {CT_COMMAND, CT_COMMAND_WALK});
  if (ping.empty() || table_read.empty() || walk.empty()) stop_qemu();
  ASSERT_EQ(ping, (std::vector<uint8_t>{0xFF, 0xFF, CT_CONTROLLER_ID, 2, 0, 0x35})) << "PING reply";
  ASSERT_EQ(table_read.size(), DXL_OVERHEAD_BYTES + CT_BYTES) << "READ of the whole control table";
  EXPECT_EQ(table_read[4], 0) << "READ error bits";
  EXPECT_EQ(ct_u16(table_read, CT_MODEL), CT_MODEL_NUMBER);
  EXPECT_EQ(table_read[DXL_PREFIX_BYTES + CT_STATE], APP_STATE_READY);
  EXPECT_EQ(table_read[DXL_PREFIX_BYTES + CT_TABLE_STATUS], GT_OK);
  const uint32_t board_status = ct_u16(table_read, CT_BOARD_STATUS);
  EXPECT_TRUE(board_status & BOARD_STATUS_HSE_FAILED) << "QEMU has no crystal to start";
  EXPECT_TRUE(board_status & BOARD_STATUS_PLL_FAILED) << "QEMU's PLL never reports lock";
  EXPECT_EQ(ct_u16(table_read, CT_GYRO_X_RAW), CT_NO_SAMPLE) << "QEMU's ADC never converts: no gyro sample";
  EXPECT_EQ(ct_u16(table_read, CT_GYRO_Y_RAW), CT_NO_SAMPLE);
  EXPECT_EQ(table_read[DXL_PREFIX_BYTES + CT_GYRO_STATUS], GYRO_ABSENT) << "calibration must notice the missing gyro";
  EXPECT_TRUE(ct_u16(table_read, CT_FAULTS) & APP_FAULT_NO_BALANCE) << "and flag that the robot walks without balance";
  EXPECT_TRUE(quiet) << "the firmware kept streaming in READY";
  if (ready_frames > 0) {
    fwtest::Frame posed;
    ASSERT_EQ(fwtest::decode_sync_write(servos->frames_since(ready_frames - 1).front().bytes, &posed), "");
    EXPECT_EQ(posed.goals, fwtest::reference_goals(image, 0)) << "READY did not end on the first key";
  }
  EXPECT_GT(servos->reads(), 0u) << "no servo status polls";
  EXPECT_GT(rd32(table_read, DXL_PREFIX_BYTES + CT_SERVO_REPLIES), 0u) << "the firmware heard no servo";
  EXPECT_EQ(ct_u16(table_read, CT_FAULT_CAUSES), 0u) << "a fallback cause on the simulated bus";
  EXPECT_EQ(walk, (std::vector<uint8_t>{0xFF, 0xFF, CT_CONTROLLER_ID, 2, 0, 0x35})) << "WRITE COMMAND=WALK reply";

  std::vector<TimedPacket> packets;
  const auto run_until = std::chrono::steady_clock::now() + std::chrono::milliseconds(kRunTimeoutMs);
  while (packets.size() < kPacketsWanted && std::chrono::steady_clock::now() < run_until) {
    usleep(100000);
    packets = servos->frames_since(walk_from);
  }
  if (packets.size() > kPacketsWanted) packets.resize(kPacketsWanted);
  std::vector<uint8_t> after = transact(pc, DXL_INST_READ, {CT_STATE, 1});
  std::vector<uint8_t> cost = transact(pc, DXL_INST_READ, {CT_TICK_CYCLES_WALK_MAX, 4});
  if (cost.size() == DXL_OVERHEAD_BYTES + 4u)
    std::printf("qemu: costliest walking tick %u SysTick counts\n", rd32(cost, DXL_PREFIX_BYTES));
  // The same ticks' own work (interrupt handlers excluded), and the most handler time inside one.
  std::vector<uint8_t> split = transact(pc, DXL_INST_READ, {CT_TICK_WORK_CYCLES_WALK_MAX, 8});
  if (split.size() == DXL_OVERHEAD_BYTES + 8u)
    std::printf("qemu: costliest walking tick's own work %u SysTick counts, interrupts in one tick %u at most\n",
                rd32(split, DXL_PREFIX_BYTES), rd32(split, DXL_PREFIX_BYTES + 4));
  // TICK_CYCLES_LAST as a READ finds it is the tick before the one that handles the READ: usually a
  // plain walking tick. The smallest of a few is the cost of a tick without a segment entry.
  uint32_t plain = UINT32_MAX;
  for (int i = 0; i < 10; ++i) {
    std::vector<uint8_t> last = transact(pc, DXL_INST_READ, {CT_TICK_CYCLES_LAST, 4});
    if (last.size() == DXL_OVERHEAD_BYTES + 4u) plain = std::min(plain, rd32(last, DXL_PREFIX_BYTES));
    usleep(20000);
  }
  std::printf("qemu: plain walking tick %u SysTick counts\n", plain);
  stop_qemu();
  ASSERT_EQ(packets.size(), kPacketsWanted) << "the firmware did not stream after WALK; see " << log;
  ASSERT_EQ(after.size(), DXL_OVERHEAD_BYTES + 1u);
  EXPECT_EQ(after[DXL_PREFIX_BYTES], APP_STATE_WALK);
  EXPECT_EQ(servos->bad(), 0u) << "frames with a bad checksum or length on the bus";

  // Each frame is the table at some tick k; k starts at 0 and rises by 1, or a little more after a stall.
  std::vector<uint32_t> tick_of(packets.size());
  uint32_t k = 0;
  for (size_t i = 0; i < packets.size(); ++i) {
    fwtest::Frame frame;
    ASSERT_EQ(fwtest::decode_sync_write(packets[i].bytes, &frame), "") << "packet " << i;
    ASSERT_EQ(frame.ids, std::vector<uint8_t>(table.dxl_id, table.dxl_id + table.joint_count)) << "packet " << i;
    const uint32_t first = i == 0 ? 0 : k + 1, last = i == 0 ? 0 : k + kMaxTickGap;
    bool matched = false;
    for (uint32_t candidate = first; candidate <= last && !matched; ++candidate) {
      if (frame.goals == fwtest::reference_goals(image, candidate * table.tick_us % table.duration_us)) {
        k = candidate;
        matched = true;
      }
    }
    ASSERT_TRUE(matched) << "packet " << i << " is not the table at any tick from " << first << " to " << last;
    tick_of[i] = k;
  }
  const uint32_t ticks_covered = tick_of.back() - tick_of.front();
  EXPECT_LE(ticks_covered - (packets.size() - 1), packets.size() / 20) << "more than 5 % of ticks sent no frame";

  const double expected_tick_s = table.tick_us * 1e-6 * kFirmwareBelievedHz / kEmulatorSysTickHz;
  const double measured_tick_s = (packets.back().t_s - packets.front().t_s) / ticks_covered;
  std::printf("qemu: %zu frames over ticks %u..%u, one tick every %.3f ms (expected %.3f ms)\n", packets.size(),
              tick_of.front(), tick_of.back(), measured_tick_s * 1e3, expected_tick_s * 1e3);
  EXPECT_GE(measured_tick_s, expected_tick_s * kTickFastest);
  EXPECT_LE(measured_tick_s, expected_tick_s * kTickSlowest)
      << "table tick " << table.tick_us << " us; in QEMU the firmware should tick every " << expected_tick_s * 1e3
      << " ms of host time";
  (void)system(("rm -rf '" + dir + "'").c_str());
}

} // namespace
