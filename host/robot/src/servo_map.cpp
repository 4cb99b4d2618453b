#include "gait/robot/servo_map.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <optional>

#include "gait/common/error.hpp"
#include "gait/common/file_io.hpp"
#include "gait/common/text.hpp"

namespace gait::robot {
namespace {

constexpr char kSeparator = ',';
constexpr char kCommentMark = '#';

enum Column : std::size_t {
  kJointColumn,
  kIdColumn,
  kDirectionColumn,
  kOffsetColumn,
  kLimbColumn,
  kTipLinkColumn,
  kColumnCount
};
constexpr std::array<std::string_view, kColumnCount> kColumnNames = {"urdf_joint",        "dxl_id", "direction",
                                                                     "zero_offset_units", "limb",   "tip_link"};
constexpr std::array<Limb, 5> kLimbs = {Limb::kNone, Limb::kRightLeg, Limb::kLeftLeg, Limb::kRightArm, Limb::kLeftArm};

std::string expected_header() {
  std::string header;
  for (std::size_t c = 0; c < kColumnCount; ++c) header += (c > 0 ? "," : "") + std::string(kColumnNames[c]);
  return header;
}

// Position of each known column in the file's header line.
std::array<std::size_t, kColumnCount> header_layout(const std::vector<std::string_view>& fields,
                                                    const std::string& source, std::size_t line_number) {
  if (fields.size() != kColumnCount)
    throw InputError::at_line(source, line_number,
                              "expected the header '" + expected_header() + "', found " + std::to_string(fields.size()) +
                                  " columns");
  std::array<std::size_t, kColumnCount> layout{};
  std::array<bool, kColumnCount> seen{};
  for (std::size_t position = 0; position < fields.size(); ++position) {
    const auto known = std::find(kColumnNames.begin(), kColumnNames.end(), fields[position]);
    if (known == kColumnNames.end())
      throw InputError::at_line(source, line_number,
                                "unknown column " + quoted(fields[position]) + " (expected '" + expected_header() + "')");
    const auto column = static_cast<std::size_t>(known - kColumnNames.begin());
    if (seen[column]) throw InputError::at_line(source, line_number, "column " + quoted(fields[position]) + " appears twice");
    seen[column] = true;
    layout[column] = position;
  }
  return layout;
}

std::uint8_t parse_id(std::string_view token, const std::string& source, std::size_t line_number) {
  const std::optional<long long> id = parse_integer(token);
  const long long last_id = kFirstDxlId + kServoCount - 1;
  if (!id || *id < kFirstDxlId || *id > last_id)
    throw InputError::at_line(source, line_number,
                              "dxl_id " + quoted(token) + " is not an integer in " + std::to_string(kFirstDxlId) + ".." +
                                  std::to_string(last_id));
  return static_cast<std::uint8_t>(*id);
}

int parse_direction(std::string_view token, const std::string& source, std::size_t line_number) {
  const std::optional<long long> direction = parse_integer(token);
  if (!direction || (*direction != 1 && *direction != -1))
    throw InputError::at_line(source, line_number, "direction must be 1 or -1, found " + quoted(token));
  return static_cast<int>(*direction);
}

double parse_offset(std::string_view token, const std::string& source, std::size_t line_number) {
  const std::optional<double> offset = parse_double(token);
  if (!offset || !std::isfinite(*offset))
    throw InputError::at_line(source, line_number, "zero_offset_units " + quoted(token) + " is not a finite number");
  return *offset;
}

Limb parse_limb(std::string_view token, const std::string& source, std::size_t line_number) {
  for (Limb limb : kLimbs)
    if (token == limb_name(limb)) return limb;
  throw InputError::at_line(source, line_number,
                            "limb " + quoted(token) + " is not right_leg, left_leg, right_arm, left_arm or empty");
}

}  // namespace

std::string_view limb_name(Limb limb) {
  switch (limb) {
    case Limb::kNone: return "";
    case Limb::kRightLeg: return "right_leg";
    case Limb::kLeftLeg: return "left_leg";
    case Limb::kRightArm: return "right_arm";
    case Limb::kLeftArm: return "left_arm";
  }
  return "";
}

const ServoChannel* ServoMap::find_joint(std::string_view joint_name) const {
  const auto found = std::find_if(channels.begin(), channels.end(),
                                  [&](const ServoChannel& channel) { return channel.joint == joint_name; });
  return found == channels.end() ? nullptr : &*found;
}

const ServoChannel* ServoMap::find_id(std::uint8_t dxl_id) const {
  const auto found = std::find_if(channels.begin(), channels.end(),
                                  [&](const ServoChannel& channel) { return channel.dxl_id == dxl_id; });
  return found == channels.end() ? nullptr : &*found;
}

ServoMap parse_servo_map(std::string_view csv_text, const std::string& source, const RobotModel& model) {
  ServoMap map;
  map.source = source;
  std::optional<std::array<std::size_t, kColumnCount>> layout;
  // Line each ID and joint was defined on, for "already used on line N" errors.
  std::map<std::uint8_t, std::size_t> id_lines;
  std::map<std::string, std::size_t, std::less<>> joint_lines;

  const std::vector<std::string_view> lines = split_lines(csv_text);
  for (std::size_t index = 0; index < lines.size(); ++index) {
    const std::size_t line_number = index + 1;
    const std::string_view line = trim(lines[index]);
    if (line.empty() || line.front() == kCommentMark) continue;
    const std::vector<std::string_view> fields = split_fields(line, kSeparator);
    if (!layout) {
      layout = header_layout(fields, source, line_number);
      continue;
    }
    if (fields.size() != kColumnCount)
      throw InputError::at_line(source, line_number,
                                "expected " + std::to_string(kColumnCount) + " fields, found " + std::to_string(fields.size()));

    ServoChannel channel;
    channel.joint = std::string(fields[(*layout)[kJointColumn]]);
    channel.dxl_id = parse_id(fields[(*layout)[kIdColumn]], source, line_number);
    channel.direction = parse_direction(fields[(*layout)[kDirectionColumn]], source, line_number);
    channel.zero_offset_units = parse_offset(fields[(*layout)[kOffsetColumn]], source, line_number);
    channel.limb = parse_limb(fields[(*layout)[kLimbColumn]], source, line_number);
    channel.tip_link = std::string(fields[(*layout)[kTipLinkColumn]]);
    channel.line = line_number;

    if (model.find_joint(channel.joint) == nullptr)
      throw InputError::at_line(source, line_number,
                                "joint " + quoted(channel.joint) + " is not a revolute joint of " + model.source);
    if (const auto seen = joint_lines.find(channel.joint); seen != joint_lines.end())
      throw InputError::at_line(source, line_number,
                                "joint " + channel.joint + " already has a servo (line " + std::to_string(seen->second) + ")");
    if (const auto seen = id_lines.find(channel.dxl_id); seen != id_lines.end())
      throw InputError::at_line(source, line_number,
                                "Dynamixel ID " + std::to_string(channel.dxl_id) + " is already used (line " +
                                    std::to_string(seen->second) + ")");
    joint_lines.emplace(channel.joint, line_number);
    id_lines.emplace(channel.dxl_id, line_number);
    map.channels.push_back(std::move(channel));
  }

  if (!layout) throw InputError(source, "no header line '" + expected_header() + "'");
  for (std::uint8_t id = kFirstDxlId; id < kFirstDxlId + kServoCount; ++id) {
    if (id_lines.count(id) == 0)
      throw InputError(source, "no servo with Dynamixel ID " + std::to_string(id) + " (IDs " + std::to_string(kFirstDxlId) +
                                   ".." + std::to_string(kFirstDxlId + kServoCount - 1) + " must each appear once)");
  }
  std::sort(map.channels.begin(), map.channels.end(),
            [](const ServoChannel& a, const ServoChannel& b) { return a.dxl_id < b.dxl_id; });
  return map;
}

ServoMap load_servo_map(const std::string& csv_path, const RobotModel& model) {
  return parse_servo_map(read_text_file(csv_path), csv_path, model);
}

}  // namespace gait::robot
