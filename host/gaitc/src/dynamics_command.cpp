// gaitc dynamics: the contact-constrained inverse dynamics of the robot (host/dynamics, paper eqs 5-16)
// along a joint trajectory given as CSV: per sample the joint torques, each foot's ground reaction wrench,
// the ZMP, the friction ratios and the base pose, as an aligned table or as JSON.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "arguments.hpp"
#include "commands.hpp"
#include "console.hpp"
#include "gait/common/error.hpp"
#include "gait/common/file_io.hpp"
#include "gait/common/json.hpp"
#include "gait/common/text.hpp"
#include "gait/dynamics/contact.hpp"

namespace gaitc {
namespace {

namespace gd = gait::dynamics;

const char* const kHelp =
    "usage: gaitc dynamics --trajectory FILE.csv --support right|left|double [--robot URDF] [--servo-map CSV]\n"
    "                      [--json]\n"
    "\n"
    "Contact-constrained inverse dynamics of the robot along a joint trajectory: for each sample, the stance\n"
    "foot (both feet in double support) is held fixed on flat ground, which fixes the floating base; the\n"
    "rigid-body dynamics then give the joint torques and the ground's reaction on each foot.\n"
    "\n"
    "  --trajectory FILE.csv   the joint trajectory: a header line naming the columns, then one sample\n"
    "                          per line; blank lines and lines starting with '#' are skipped. Columns, in\n"
    "                          any order: t (s), and for every actuated joint of the URDF, by its name,\n"
    "                          q:NAME (rad), qd:NAME (rad/s) and qdd:NAME (rad/s^2). No other columns.\n"
    "  --support MODE          right or left (single support on that foot) or double; one mode for the\n"
    "                          whole file. Double support needs both soles flat on the ground and still;\n"
    "                          single support needs the swing sole not below the ground.\n"
    "  --robot URDF            robot model (default: the project's bioloid_typea.urdf)\n"
    "  --servo-map CSV         its servo map, which names the legs and soles and orders the printed\n"
    "                          joints by Dynamixel ID (default: the project's servo_map.csv)\n"
    "  --json                  print JSON instead of a table\n"
    "\n"
    "World frame: the stance sole (the right sole in double support) at the origin, axes along the sole's,\n"
    "z up, the ground the plane z = 0. Per sample it prints the joint torques (N m, by joint name), each\n"
    "foot's wrench in world axes (fx fy fz in N, mx my mz in N m about the world origin; zero for a swing\n"
    "foot or a foot the double-support split leaves unloaded), each foot's friction ratio |F_t|/F_n, the\n"
    "ZMP on the ground (m) and the base (torso) pose: position (m) and orientation quaternion x y z w.\n"
    "A stance foot that would have to pull on the ground shows fz < 0, an infinite friction ratio and\n"
    "no ZMP (JSON null, 'inf' and 'nan' in the table).\n"
    "\n"
    "A trajectory with a missing, unknown or repeated column, a value that is not a finite number, or a\n"
    "state the support mode contradicts is an error naming the file, line, column or sample; nothing is\n"
    "printed then. Exit status: 0, 1 for a bad file (trajectory, URDF or servo map), 2 for a bad command line.\n";

const std::vector<OptionSpec> kOptions = {
    {"--robot", "", true}, {"--servo-map", "", true}, {"--trajectory", "", true}, {"--support", "", true},
    {"--json", "", false}};

constexpr char kSeparator = ',';
constexpr char kCommentMark = '#';
constexpr std::string_view kTimeColumn = "t";
constexpr int kBaseDofs = 6;  // the floating base's rows of v: the actuated joint k is v[6 + k]
constexpr double kMillimetresPerMetre = 1000.0;

/// The per-joint quantities a trajectory gives, as their column prefixes say.
enum Quantity : std::size_t { kAngle, kRate, kAcceleration, kQuantityCount };
constexpr std::array<std::string_view, kQuantityCount> kQuantityPrefixes = {"q:", "qd:", "qdd:"};

/// One row of the trajectory, joint vectors in model order (what contactInverseDynamics takes).
struct Sample {
  std::size_t line = 0;  ///< 1-based line of the CSV, for messages
  double t_s = 0.0;
  std::array<Eigen::VectorXd, kQuantityCount> joints;  ///< rad, rad/s, rad/s^2
};

/// What a CSV column holds: the time, or one quantity of one joint (index in model order).
struct Column {
  std::string name;
  bool is_time = false;
  std::size_t quantity = kAngle;
  int joint = -1;
};

/// The actuated joint k (model order) of a joint name, or -1 if the model has no such joint.
int actuated_index(const gd::Model& model, std::string_view joint_name) {
  const int body = model.body_index(std::string(joint_name));
  // Body 0 is the floating base: it is not an actuated joint whatever its name.
  return body >= 1 ? model.bodies[body].idx_v - kBaseDofs : -1;
}

std::string column_label(std::size_t index, std::string_view name) {
  return "column " + std::to_string(index + 1) + " " + gait::quoted(name);
}

std::vector<Column> parse_header(const std::vector<std::string_view>& fields, const std::string& path,
                                 std::size_t line, const gait::robot::Robot& robot) {
  const gd::Model& model = robot.biped.model;
  std::vector<Column> columns;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    Column column;
    column.name = std::string(fields[i]);
    if (fields[i] == kTimeColumn) {
      column.is_time = true;
    } else {
      const auto prefix = std::find_if(kQuantityPrefixes.begin(), kQuantityPrefixes.end(), [&](std::string_view p) {
        return fields[i].substr(0, p.size()) == p;
      });
      if (prefix == kQuantityPrefixes.end())
        throw gait::InputError::at_line(path, line,
                                        column_label(i, fields[i]) + " is not t, q:JOINT, qd:JOINT or qdd:JOINT");
      column.quantity = static_cast<std::size_t>(prefix - kQuantityPrefixes.begin());
      const std::string_view joint_name = fields[i].substr(prefix->size());
      column.joint = actuated_index(model, joint_name);
      if (column.joint < 0)
        throw gait::InputError::at_line(path, line,
                                        column_label(i, fields[i]) + ": " + model.source + " has no joint " +
                                            gait::quoted(joint_name));
    }
    for (std::size_t j = 0; j < columns.size(); ++j)
      if (columns[j].name == column.name)
        throw gait::InputError::at_line(path, line,
                                        column_label(i, fields[i]) + " repeats column " + std::to_string(j + 1));
    columns.push_back(std::move(column));
  }
  // Every joint needs all three quantities: the dynamics of a sample depend on each of them.
  const auto has = [&](const std::string& name) {
    return std::any_of(columns.begin(), columns.end(), [&](const Column& c) { return c.name == name; });
  };
  std::vector<std::string> missing;
  if (!has(std::string(kTimeColumn))) missing.emplace_back(kTimeColumn);
  for (const gait::robot::ServoChannel& channel : robot.servos.channels)
    for (std::string_view prefix : kQuantityPrefixes)
      if (!has(std::string(prefix) + channel.joint)) missing.push_back(std::string(prefix) + channel.joint);
  if (!missing.empty())
    throw gait::InputError::at_line(path, line,
                                    "missing column " + gait::quoted(missing.front()) +
                                        (missing.size() > 1 ? " (and " + std::to_string(missing.size() - 1) + " more)"
                                                            : std::string()));
  return columns;
}

std::vector<Sample> read_trajectory(const std::string& path, const gait::robot::Robot& robot) {
  const gd::Biped& biped = robot.biped;
  const std::string text = gait::read_text_file(path);
  const std::vector<std::string_view> lines = gait::split_lines(text);
  const long joint_count = biped.joint_count();
  std::optional<std::vector<Column>> columns;
  std::vector<Sample> samples;
  for (std::size_t index = 0; index < lines.size(); ++index) {
    const std::size_t line = index + 1;
    const std::string_view content = gait::trim(lines[index]);
    if (content.empty() || content.front() == kCommentMark) continue;
    const std::vector<std::string_view> fields = gait::split_fields(content, kSeparator);
    if (!columns) {
      columns = parse_header(fields, path, line, robot);
      continue;
    }
    if (fields.size() != columns->size())
      throw gait::InputError::at_line(path, line,
                                      "expected " + std::to_string(columns->size()) + " fields, found " +
                                          std::to_string(fields.size()));
    Sample sample;
    sample.line = line;
    for (Eigen::VectorXd& joints : sample.joints) joints = Eigen::VectorXd::Zero(joint_count);
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const std::optional<double> number = gait::parse_double(fields[i]);
      const Column& column = (*columns)[i];
      if (!number || !std::isfinite(*number))
        throw gait::InputError::at_line(path, line,
                                        column_label(i, column.name) + ": " + gait::quoted(fields[i]) +
                                            " is not a finite number");
      if (column.is_time) {
        sample.t_s = *number;
      } else {
        sample.joints[column.quantity][column.joint] = *number;
      }
    }
    samples.push_back(std::move(sample));
  }
  if (!columns) throw gait::InputError(path, "no header line (t, then q:, qd:, qdd: and a joint name per column)");
  if (samples.empty()) throw gait::InputError(path, "no samples after the header line");
  return samples;
}

/// The inverse dynamics of every sample. A state the support mode contradicts is an error on its line.
std::vector<gd::ContactSolution> solve_trajectory(const gd::Biped& biped, gd::Support support,
                                                  const std::vector<Sample>& samples, const std::string& path) {
  const gd::ContactTolerances tolerances;
  // The stance sole (right in double support) defines the world frame, so it sits at the origin.
  const gd::SE3 stance_sole_in_world;
  gd::ContactData contact_data(biped.model);
  gd::Data kinematics_data(biped.model);
  Eigen::VectorXd q = gd::neutralConfiguration(biped.model);
  std::vector<gd::ContactSolution> solutions;
  solutions.reserve(samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const Sample& sample = samples[k];
    const std::string where =
        format("sample %zu (t = %g s), %s support: ", k + 1, sample.t_s, gd::supportName(support));
    try {
      solutions.push_back(gd::contactInverseDynamics(biped, contact_data, support, stance_sole_in_world,
                                                     sample.joints[kAngle], sample.joints[kRate],
                                                     sample.joints[kAcceleration], tolerances));
    } catch (const std::invalid_argument& error) {
      throw gait::InputError::at_line(path, sample.line, where + error.what());
    }
    if (support == gd::Support::kDouble) continue;
    // Single support constrains only the stance foot; a swing foot below the ground contradicts it.
    const gd::ContactSolution& s = solutions.back();
    const Eigen::Quaterniond base_rotation(s.base_pose.rotation);
    q.head<3>() = s.base_pose.translation;
    q.segment<4>(3) = base_rotation.coeffs();
    q.tail(biped.joint_count()) = sample.joints[kAngle];
    gd::forwardKinematics(biped.model, kinematics_data, q);
    const bool right_stance = support == gd::Support::kRight;
    const double swing_height_m =
        gd::framePlacement(biped.model, kinematics_data, right_stance ? biped.left_sole : biped.right_sole)
            .translation.z();
    if (swing_height_m < -tolerances.ground_height_m)
      throw gait::InputError::at_line(path, sample.line,
                                      where + format("the %s (swing) sole is %.1f mm below the ground",
                                                     right_stance ? "left" : "right",
                                                     -swing_height_m * kMillimetresPerMetre));
  }
  return solutions;
}

/// Joint k of the model (actuated order) for each joint in Dynamixel ID order, the order gaitc prints.
std::vector<int> printed_joint_order(const gait::robot::Robot& robot) {
  std::vector<int> order;
  for (const gait::robot::ServoChannel& channel : robot.servos.channels) order.push_back(robot.coordinate_of(channel));
  return order;
}

constexpr std::array<const char*, 6> kWrenchKeys = {"fx_n", "fy_n", "fz_n", "mx_nm", "my_nm", "mz_nm"};

void write_foot(gait::JsonWriter& json, const gd::FootContactTpl<double>& foot) {
  json.begin_object();
  json.member("in_contact", foot.in_contact);
  json.key("wrench_world").begin_object(gait::JsonWriter::Layout::kInline);
  for (std::size_t i = 0; i < kWrenchKeys.size(); ++i)
    json.member(kWrenchKeys[i], foot.wrench_world[static_cast<long>(i)]);
  json.end_object();
  json.member("friction_ratio", foot.friction_ratio);
  // A swing (or unloaded) foot has no centre of pressure; the library's zero would read as a point.
  json.key("cop_m");
  if (foot.in_contact) {
    json.begin_array(gait::JsonWriter::Layout::kInline);
    for (int i = 0; i < 3; ++i) json.value(foot.cop_world_m[i]);
    json.end_array();
  } else {
    json.null();
  }
  json.end_object();
}

std::string to_json(const std::string& urdf_path, const std::string& trajectory_path, gd::Support support,
                    const gait::robot::Robot& robot, const std::vector<Sample>& samples,
                    const std::vector<gd::ContactSolution>& solutions) {
  using Layout = gait::JsonWriter::Layout;
  const std::vector<int> order = printed_joint_order(robot);
  gait::JsonWriter json;
  json.begin_object();
  json.member("robot", urdf_path);
  json.member("trajectory", trajectory_path);
  json.member("support", gd::supportName(support));
  json.key("samples").begin_array();
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const gd::ContactSolution& s = solutions[k];
    json.begin_object();
    json.member("t_s", samples[k].t_s);
    json.key("torque_nm").begin_object();
    for (std::size_t j = 0; j < order.size(); ++j) json.member(robot.coordinate_name(order[j]), s.tau_nm[order[j]]);
    json.end_object();
    json.key("right_foot");
    write_foot(json, s.right);
    json.key("left_foot");
    write_foot(json, s.left);
    json.key("zmp_m").begin_array(Layout::kInline);
    for (int i = 0; i < 3; ++i) json.value(s.zmp_world_m[i]);
    json.end_array();
    json.key("base_pose").begin_object();
    json.key("position_m").begin_array(Layout::kInline);
    for (int i = 0; i < 3; ++i) json.value(s.base_pose.translation[i]);
    json.end_array();
    const Eigen::Quaterniond rotation(s.base_pose.rotation);
    json.key("quaternion_xyzw").begin_array(Layout::kInline);
    for (int i = 0; i < 4; ++i) json.value(rotation.coeffs()[i]);
    json.end_array();
    json.end_object();
    json.end_object();
  }
  json.end_array();
  json.end_object();
  return json.str();
}

// Table layout: each column as wide as its header, and at least wide enough for "%.6g" of a negative
// number in exponent notation (-1.23457e-05).
constexpr int kNumberWidth = 12;
constexpr int kNumberDigits = 6;

void print_table(const gait::robot::Robot& robot, const std::vector<Sample>& samples,
                 const std::vector<gd::ContactSolution>& solutions) {
  const std::vector<int> order = printed_joint_order(robot);
  std::vector<std::string> headers = {"t_s",      "base_x_m", "base_y_m", "base_z_m",
                                      "base_qx",  "base_qy",  "base_qz",  "base_qw"};
  for (const char* side : {"right", "left"}) {
    for (const char* key : kWrenchKeys) headers.push_back(std::string(side) + "_" + key);
    headers.push_back(std::string(side) + "_friction");
  }
  for (const char* axis : {"zmp_x_m", "zmp_y_m"}) headers.emplace_back(axis);
  for (int m : order) headers.push_back("tau_nm:" + robot.coordinate_name(m));

  std::vector<int> widths;
  std::string line;
  for (const std::string& header : headers) {
    widths.push_back(std::max(kNumberWidth, static_cast<int>(header.size())));
    line += format("%s%*s", line.empty() ? "" : " ", widths.back(), header.c_str());
  }
  std::puts(line.c_str());

  for (std::size_t k = 0; k < samples.size(); ++k) {
    const gd::ContactSolution& s = solutions[k];
    const Eigen::Quaterniond rotation(s.base_pose.rotation);
    std::vector<std::string> cells;
    const auto number = [&](double x) { cells.push_back(format("%.*g", kNumberDigits, x)); };
    number(samples[k].t_s);
    for (int i = 0; i < 3; ++i) number(s.base_pose.translation[i]);
    for (int i = 0; i < 4; ++i) number(rotation.coeffs()[i]);
    for (const gd::FootContactTpl<double>* foot : {&s.right, &s.left}) {
      for (int i = 0; i < 6; ++i) number(foot->wrench_world[i]);
      // A foot off the ground has no friction ratio to speak of.
      if (foot->in_contact) {
        number(foot->friction_ratio);
      } else {
        cells.emplace_back("-");
      }
    }
    number(s.zmp_world_m.x());
    number(s.zmp_world_m.y());
    for (int joint : order) number(s.tau_nm[joint]);
    line.clear();
    for (std::size_t c = 0; c < cells.size(); ++c)
      line += format("%s%*s", c == 0 ? "" : " ", widths[c], cells[c].c_str());
    std::puts(line.c_str());
  }
}

}  // namespace

int run_dynamics(const std::vector<std::string>& args) {
  const Arguments arguments("dynamics", args, kOptions);
  if (arguments.help()) {
    std::fputs(kHelp, stdout);
    return kExitOk;
  }
  if (!arguments.positional().empty())
    throw UsageError("dynamics", "unexpected argument " + gait::quoted(arguments.positional().front()));
  const std::string trajectory_path = arguments.required("--trajectory");
  const std::string support_text = arguments.required("--support");
  const std::string urdf_path = arguments.value("--robot").value_or(default_urdf_path());
  gd::Support support = gd::Support::kDouble;
  try {
    support = gd::parseSupport(support_text);
  } catch (const std::invalid_argument& error) {
    throw OptionError("--support", error.what());
  }

  const gait::robot::Robot robot =
      gait::robot::load_robot(urdf_path, arguments.value("--servo-map").value_or(default_servo_map_path()));
  const std::vector<Sample> samples = read_trajectory(trajectory_path, robot);
  const std::vector<gd::ContactSolution> solutions = solve_trajectory(robot.biped, support, samples, trajectory_path);
  // Everything is computed before anything is printed: a bad sample leaves no partial output.
  if (arguments.flag("--json")) {
    std::fputs(to_json(urdf_path, trajectory_path, support, robot, samples, solutions).c_str(), stdout);
  } else {
    print_table(robot, samples, solutions);
  }
  return kExitOk;
}

}  // namespace gaitc
