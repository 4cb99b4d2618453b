#pragma once
// Shared by the host/capture tests: where the reference data is, how a bad-input test checks the error,
// and a writer of small C3D files for the cases the real file does not exercise (integer frames, other
// processors, corrupt parameters).

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "gait/common/error.hpp"

namespace gait::capture::test {

/// A file of the data folder beside the checkout (the CMake cache variable GAIT_REFERENCE_DIR).
inline std::string reference_file(const std::string& relative_path) {
  return std::string(GAIT_REFERENCE_DIR) + "/data/" + relative_path;
}

/// Runs `action`, which must throw InputError; checks the message names `file`, contains `words`, and is
/// one line.
inline void expect_input_error(const std::function<void()>& action, const std::string& file, const std::string& words) {
  try {
    action();
    ADD_FAILURE() << "no InputError; expected one mentioning '" << words << "'";
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_EQ(error.file(), file) << message;
    EXPECT_NE(message.find(words), std::string::npos) << "message: " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << "message: " << message;
  }
}

/// A C3D file to write: points only, one 512-byte parameter block.
struct SyntheticC3d {
  std::vector<std::string> labels;
  float rate_hz = 100.0f;
  float scale = 0.1f;                   ///< > 0: 16-bit integer frames; < 0: float frames
  std::string units = "mm";
  std::uint8_t processor = 84;          ///< Intel
  /// frames[k][m] = {x, y, z, residual} in `units`; a negative residual marks an unseen point.
  std::vector<std::vector<std::array<float, 4>>> frames;
};

namespace detail {
inline void put_u16(std::vector<std::uint8_t>& bytes, std::size_t at, std::uint16_t value) {
  bytes[at] = static_cast<std::uint8_t>(value & 0xFF);
  bytes[at + 1] = static_cast<std::uint8_t>(value >> 8);
}
inline void put_f32(std::vector<std::uint8_t>& bytes, std::size_t at, float value) {
  std::uint32_t word = 0;
  std::memcpy(&word, &value, sizeof word);
  for (int i = 0; i < 4; ++i) bytes[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(word >> (8 * i));
}
inline void append(std::vector<std::uint8_t>& out, const std::vector<std::uint8_t>& more) { out.insert(out.end(), more.begin(), more.end()); }
// One parameter entry: name length, group id, name, offset to the next entry, type, dimensions, data, an
// empty description. The offset counts from its own first byte.
inline std::vector<std::uint8_t> parameter(int group, const std::string& name, int type, const std::vector<std::uint8_t>& dims,
                                           const std::vector<std::uint8_t>& data) {
  std::vector<std::uint8_t> entry{static_cast<std::uint8_t>(name.size()), static_cast<std::uint8_t>(group)};
  entry.insert(entry.end(), name.begin(), name.end());
  const std::size_t to_next = 2 + 1 + 1 + dims.size() + data.size() + 1;
  entry.push_back(static_cast<std::uint8_t>(to_next & 0xFF));
  entry.push_back(static_cast<std::uint8_t>(to_next >> 8));
  entry.push_back(static_cast<std::uint8_t>(static_cast<std::int8_t>(type)));
  entry.push_back(static_cast<std::uint8_t>(dims.size()));
  append(entry, dims);
  append(entry, data);
  entry.push_back(0);
  return entry;
}
inline std::vector<std::uint8_t> group(int id, const std::string& name) {
  std::vector<std::uint8_t> entry{static_cast<std::uint8_t>(name.size()), static_cast<std::uint8_t>(static_cast<std::int8_t>(-id))};
  entry.insert(entry.end(), name.begin(), name.end());
  entry.push_back(3);  // offset field (2) + description length (1)
  entry.push_back(0);
  entry.push_back(0);
  return entry;
}
inline std::vector<std::uint8_t> f32_bytes(float value) {
  std::vector<std::uint8_t> bytes(4);
  put_f32(bytes, 0, value);
  return bytes;
}
}  // namespace detail

/// The bytes of `spec` as a C3D file: header block, parameter block, frames.
inline std::vector<std::uint8_t> make_c3d(const SyntheticC3d& spec) {
  using namespace detail;
  constexpr std::size_t kBlock = 512;
  constexpr int kPointGroup = 1;
  const std::size_t points = spec.labels.size();
  std::vector<std::uint8_t> file(2 * kBlock, 0);
  file[0] = 2;     // parameters start in block 2
  file[1] = 0x50;  // the C3D key
  put_u16(file, 2, static_cast<std::uint16_t>(points));
  put_u16(file, 6, 1);
  put_u16(file, 8, static_cast<std::uint16_t>(spec.frames.size()));
  put_f32(file, 12, spec.scale);
  put_u16(file, 16, 3);  // data start block
  put_f32(file, 20, spec.rate_hz);

  std::vector<std::uint8_t> section{1, 0x50, 1, spec.processor};
  append(section, group(kPointGroup, "POINT"));
  append(section, parameter(kPointGroup, "USED", 2, {}, {static_cast<std::uint8_t>(points), 0}));
  append(section, parameter(kPointGroup, "RATE", 4, {}, f32_bytes(spec.rate_hz)));
  append(section, parameter(kPointGroup, "SCALE", 4, {}, f32_bytes(spec.scale)));
  append(section, parameter(kPointGroup, "UNITS", -1, {static_cast<std::uint8_t>(spec.units.size())},
                            std::vector<std::uint8_t>(spec.units.begin(), spec.units.end())));
  constexpr std::size_t kLabelLength = 8;
  std::vector<std::uint8_t> label_bytes;
  for (const std::string& label : spec.labels) {
    std::string padded = label;
    padded.resize(kLabelLength, ' ');
    label_bytes.insert(label_bytes.end(), padded.begin(), padded.end());
  }
  std::vector<std::uint8_t> last = parameter(kPointGroup, "LABELS", -1, {kLabelLength, static_cast<std::uint8_t>(points)}, label_bytes);
  const std::size_t link = 2 + std::string("LABELS").size();
  last[link] = 0;  // the last entry: no next
  last[link + 1] = 0;
  append(section, last);
  section.resize(kBlock, 0);
  std::copy(section.begin(), section.end(), file.begin() + kBlock);

  const bool is_float = spec.scale < 0.0f;
  for (const auto& frame : spec.frames)
    for (const auto& point : frame)
      for (std::size_t w = 0; w < 4; ++w) {
        if (is_float) {
          std::vector<std::uint8_t> word(4);
          put_f32(word, 0, point[w]);
          append(file, word);
        } else {
          // Coordinates are counts of the scale; the residual word is stored as it is.
          const float count = w < 3 ? point[w] / spec.scale : point[w];
          std::vector<std::uint8_t> word(2);
          put_u16(word, 0, static_cast<std::uint16_t>(static_cast<std::int16_t>(std::lround(count))));
          append(file, word);
        }
      }
  file.resize((file.size() + kBlock - 1) / kBlock * kBlock, 0);
  return file;
}

}  // namespace gait::capture::test
