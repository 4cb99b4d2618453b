#include "firmware_test_support.h"

#include <cmath>
#include <stdexcept>

namespace fwtest {

std::vector<uint8_t> make_table(const TableSpec &spec) {
  std::vector<uint8_t> ids(spec.joints);
  for (uint8_t j = 0; j < spec.joints; ++j) ids[j] = static_cast<uint8_t>(spec.first_id + j);
  gt_layout_t layout{spec.joints, spec.keys, spec.tick_us, spec.flags, ids.data(), "fwtest"};
  std::vector<uint8_t> image(gt_image_bytes(spec.joints, spec.keys));
  if (image.empty() || gt_image_init(image.data(), image.size(), &layout) != image.size())
    throw std::invalid_argument("table layout does not fit");
  const bool loop = spec.flags & GT_FLAG_LOOP;
  const double two_pi = 2.0 * M_PI;
  for (uint16_t k = 0; k < spec.keys; ++k) {
    std::vector<int16_t> pos(spec.joints), vel(spec.joints);
    const uint32_t t_us = static_cast<uint32_t>(uint64_t{spec.period_us} * k / (spec.keys - 1u));
    // A looping table's last key is the first one again, exactly.
    const uint16_t phase_key = loop && k == spec.keys - 1u ? 0 : k;
    const double phase = two_pi * phase_key / (spec.keys - 1u);
    for (uint8_t j = 0; j < spec.joints; ++j) {
      const double amplitude = 120.0 * (j + 1) / spec.joints;
      const double offset = two_pi * j / spec.joints;
      const double units = 512.0 + amplitude * std::sin(phase + offset);
      const double units_per_s = amplitude * std::cos(phase + offset) * two_pi * 1e6 / spec.period_us;
      pos[j] = static_cast<int16_t>(std::lround(units * GT_POS_ONE));
      vel[j] = static_cast<int16_t>(std::lround(units_per_s * (1 << GT_VEL_FRAC_BITS)));
    }
    gt_image_set_key(image.data(), k, t_us, pos.data(), vel.data());
  }
  gt_image_seal(image.data());
  return image;
}

std::string decode_sync_write(const std::vector<uint8_t> &packet, Frame *frame) {
  dxl_parser_t parser;
  dxl_parser_reset(&parser);
  dxl_packet_t parsed{};
  for (size_t i = 0; i < packet.size(); ++i) {
    dxl_parse_result_t r = dxl_parser_feed(&parser, packet[i], &parsed);
    if (r == DXL_PARSE_BAD_CHECKSUM) return "bad checksum";
    if (r == DXL_PARSE_BAD_LENGTH) return "bad length";
    if (r == DXL_PARSE_PACKET) {
      if (i + 1 != packet.size()) return "bytes after the end of the packet";
      if (parsed.id != DXL_BROADCAST_ID) return "not addressed to the broadcast ID";
      if (parsed.inst_or_error != DXL_INST_SYNC_WRITE) return "not a SYNC_WRITE";
      if (parsed.param_count < 2) return "no start address and length";
      if (parsed.params[0] != AX_GOAL_POSITION) return "start address is not Goal Position";
      if (parsed.params[1] != 2) return "data length is not 2";
      if ((parsed.param_count - 2) % 3 != 0) return "parameters are not whole (id, lo, hi) triples";
      frame->ids.clear();
      frame->goals.clear();
      for (size_t p = 2; p < parsed.param_count; p += 3) {
        frame->ids.push_back(parsed.params[p]);
        frame->goals.push_back(dxl_word(parsed.params[p + 1], parsed.params[p + 2]));
      }
      return "";
    }
  }
  return "incomplete packet";
}

std::vector<uint16_t> reference_goals(const std::vector<uint8_t> &image, uint32_t t_us) {
  gt_table_t table;
  if (gt_table_open(&table, image.data(), image.size()) != GT_OK) throw std::invalid_argument("bad table");
  gt_interp_t interp;
  gt_interp_init(&interp);
  int32_t pos_q[GT_MAX_JOINTS];
  gt_interp_sample(&interp, &table, t_us, pos_q);
  std::vector<uint16_t> goals(table.joint_count);
  for (uint8_t j = 0; j < table.joint_count; ++j) goals[j] = gt_goal_position(pos_q[j]);
  return goals;
}

void PacketSplitter::feed(const uint8_t *bytes, size_t n, std::vector<std::vector<uint8_t>> *out) {
  for (size_t i = 0; i < n; ++i) {
    dxl_packet_t packet;
    dxl_parse_result_t r = dxl_parser_feed(&parser, bytes[i], &packet);
    if (r == DXL_PARSE_PACKET) {
      // The parser keeps no raw bytes: rebuild FF FF ID LEN INST P... CHK from what it found.
      std::vector<uint8_t> whole = {DXL_HEADER_BYTE, DXL_HEADER_BYTE, packet.id,
                                    static_cast<uint8_t>(packet.param_count + 2u), packet.inst_or_error};
      whole.insert(whole.end(), packet.params, packet.params + packet.param_count);
      whole.push_back(bytes[i]);
      out->push_back(std::move(whole));
    } else if (r != DXL_PARSE_PENDING) {
      ++bad;
    }
  }
}

} // namespace fwtest

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>

extern char **environ;

namespace fwtest {

namespace {
std::vector<char *> c_argv(const std::vector<std::string> &argv) {
  std::vector<char *> out;
  for (const auto &a : argv) out.push_back(const_cast<char *>(a.c_str()));
  out.push_back(nullptr);
  return out;
}
} // namespace

int run_process(const std::vector<std::string> &argv, std::string *err) {
  int pipe_fd[2];
  if (pipe(pipe_fd) != 0) return -1;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, pipe_fd[1], STDERR_FILENO);
  posix_spawn_file_actions_addclose(&actions, pipe_fd[0]);
  pid_t pid;
  auto args = c_argv(argv);
  int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(pipe_fd[1]);
  if (rc != 0) {
    close(pipe_fd[0]);
    return -1;
  }
  err->clear();
  char buf[4096];
  ssize_t n;
  while ((n = read(pipe_fd[0], buf, sizeof buf)) > 0) err->append(buf, static_cast<size_t>(n));
  close(pipe_fd[0]);
  int status = 0;
  if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

int spawn_process(const std::vector<std::string> &argv, const std::string &log_path) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid;
  auto args = c_argv(argv);
  int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

bool write_file(const std::string &path, const std::vector<uint8_t> &bytes) {
  FILE *f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return false;
  bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  return std::fclose(f) == 0 && ok;
}

std::string make_temp_dir() {
  const char *base = std::getenv("TMPDIR");
  std::string pattern = std::string(base != nullptr && *base != '\0' ? base : "/tmp") + "/gaitfw-test-XXXXXX";
  std::vector<char> buf(pattern.begin(), pattern.end());
  buf.push_back('\0');
  if (mkdtemp(buf.data()) == nullptr) return "";
  return buf.data();
}

} // namespace fwtest
