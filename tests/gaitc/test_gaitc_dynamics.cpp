// Tests of `gaitc dynamics`, run as a separate process the way a user runs it: the physics of a standing
// robot read back from the JSON, a second route through the library (contactInverseDynamics called
// directly) against the command line's CSV parsing and printing, the table layout, and the bad-input rules
// (exit code, one line naming the file and the line, column or sample).
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "gait/common/file_io.hpp"
#include "gait/common/text.hpp"
#include "gait/dynamics/center_of_mass.hpp"
#include "gait/dynamics/contact.hpp"
#include "gait/robot/robot.hpp"
#include "gaitc_process.hpp"

namespace {

namespace fs = std::filesystem;
namespace gd = gait::dynamics;

// gaitc's exit codes (host/gaitc/src/commands.hpp): a bad file is 1, a bad command line 2.
constexpr int kExitOk = 0;
constexpr int kExitInputError = 1;
constexpr int kExitUsage = 2;

// The acceptance numbers: the Bioloid's mass (models/bioloid_typea, paper Table 2) and gravity.
constexpr double kRobotMass_kg = 1.95;
constexpr double kGravity_m_s2 = 9.81;
// The JSON carries shortest round-trip doubles, so the command line and the library agree to round-off;
// the physical identities (sum of forces, ZMP under the COM) hold to the library's own 1e-9.
constexpr double kRoundOffTol = 1e-12;
constexpr double kPhysicsTol = 1e-9;
constexpr double kPositionTol_m = 1e-9;

constexpr int kStandingSamples = 3;
constexpr double kSamplePeriod_s = 0.01;
constexpr unsigned kSeed = 20261214;
constexpr int kRandomSamples = 4;
// Right support with the left foot well clear of the ground: left hip pitched forward, knee bent.
constexpr double kSwingHip_rad = -0.6, kSwingKnee_rad = 1.2;
// Random deviations around that pose, small enough that the left foot stays in the air.
constexpr double kAngleSpread_rad = 0.05, kRateSpread_rad_s = 1.0, kAccelSpread_rad_s2 = 5.0;
// A crouch (hip -t, knee 2t, ankle -t) keeps a sole flat; on one leg only it puts the other sole off
// the ground plane: below it when the stance leg crouches, above it in double support. At this depth the
// leg is 9 mm shorter, far beyond the library's 1 mm; shallower ones barely shorten it, because the
// URDF's knee sits behind the hip and the thigh first swings through the vertical.
constexpr double kCrouch_rad = 0.6;
// A knee rate that moves a foot in double support, far above the library's 1e-3 m/s tolerance.
constexpr double kFootMovingKneeRate_rad_s = 1.0;

std::string urdf_path() { return GAIT_BIOLOID_URDF; }

using gaitc_test::gaitc;
using gaitc_test::GaitcRun;
using gaitc_test::scratch_dir;

// A failed run: the exit code, nothing on stdout, exactly one stderr line starting with
// "gaitc: error: <prefix>" and containing `detail`.
void expect_one_line_error(const GaitcRun& run, int exit_code, const std::string& prefix, const std::string& detail) {
  EXPECT_EQ(run.exit_code, exit_code) << run.err;
  EXPECT_TRUE(run.out.empty()) << run.out;
  const std::vector<std::string_view> lines = gait::split_lines(run.err);
  ASSERT_EQ(lines.size(), 1u) << run.err;
  EXPECT_EQ(lines.front().rfind("gaitc: error: " + prefix, 0), 0u) << lines.front();
  EXPECT_NE(lines.front().find(detail), std::string_view::npos) << lines.front();
}

// ---- a minimal JSON reader, enough for gaitc's output (objects, arrays, strings, numbers, literals).
struct Json {
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject } type = Type::kNull;
  bool flag = false;
  double number = 0.0;
  std::string text;
  std::vector<Json> items;
  std::map<std::string, Json> members;

  const Json& operator[](const std::string& key) const {
    const auto found = members.find(key);
    if (found == members.end()) throw std::runtime_error("no JSON member '" + key + "'");
    return found->second;
  }
  const Json& operator[](std::size_t index) const { return items.at(index); }
  double num() const {
    if (type != Type::kNumber) throw std::runtime_error("JSON value is not a number");
    return number;
  }
};

class JsonReader {
 public:
  explicit JsonReader(std::string_view text) : text_(text) {}
  Json document() {
    Json value = parse();
    skip();
    if (pos_ != text_.size()) fail("trailing characters");
    return value;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("JSON: " + what + " at offset " + std::to_string(pos_));
  }
  void skip() {
    while (pos_ < text_.size() && std::string_view(" \t\r\n").find(text_[pos_]) != std::string_view::npos) ++pos_;
  }
  bool take(char c) {
    skip();
    if (pos_ < text_.size() && text_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  void expect(char c) {
    if (!take(c)) fail(std::string("expected '") + c + "'");
  }
  bool literal(std::string_view word) {
    if (text_.substr(pos_, word.size()) != word) return false;
    pos_ += word.size();
    return true;
  }
  std::string string() {
    expect('"');
    std::string out;
    while (pos_ < text_.size() && text_[pos_] != '"') {
      char c = text_[pos_++];
      if (c == '\\') {
        if (pos_ >= text_.size()) fail("bad escape");
        c = text_[pos_++];
        if (c == 'n') c = '\n';
        if (c == 't') c = '\t';
        if (c == 'r') c = '\r';
        if (c == 'u') fail("\\u escapes are not expected in gaitc's output");
      }
      out += c;
    }
    expect('"');
    return out;
  }
  Json parse() {
    skip();
    if (pos_ >= text_.size()) fail("unexpected end");
    Json value;
    const char c = text_[pos_];
    if (c == '{') {
      value.type = Json::Type::kObject;
      ++pos_;
      if (take('}')) return value;
      do {
        std::string key = string();
        expect(':');
        value.members.emplace(std::move(key), parse());
      } while (take(','));
      expect('}');
    } else if (c == '[') {
      value.type = Json::Type::kArray;
      ++pos_;
      if (take(']')) return value;
      do value.items.push_back(parse());
      while (take(','));
      expect(']');
    } else if (c == '"') {
      value.type = Json::Type::kString;
      value.text = string();
    } else if (literal("null")) {
      value.type = Json::Type::kNull;
    } else if (literal("true")) {
      value.type = Json::Type::kBool;
      value.flag = true;
    } else if (literal("false")) {
      value.type = Json::Type::kBool;
    } else {
      const std::size_t end = text_.find_first_not_of("+-0123456789.eE", pos_);
      const std::optional<double> number = gait::parse_double(text_.substr(pos_, end - pos_));
      if (!number) fail("bad number");
      value.type = Json::Type::kNumber;
      value.number = *number;
      pos_ = end;
    }
    return value;
  }

  std::string_view text_;
  std::size_t pos_ = 0;
};

Json parse_json(const std::string& text) { return JsonReader(text).document(); }

// ---- trajectories

// One sample: the 18 joints' angle, rate and acceleration, each in model order.
struct State {
  double t_s = 0.0;
  Eigen::VectorXd q_rad, qd_rad_s, qdd_rad_s2;
};

class GaitcDynamics : public ::testing::Test {
 protected:
  GaitcDynamics() : robot_(gait::robot::load_robot(urdf_path(), GAIT_BIOLOID_SERVO_MAP)), dir_(scratch_dir()) {
    for (const gait::robot::ServoChannel& channel : robot_.servos.channels) joint_names_.push_back(channel.joint);
  }

  const gd::Model& model() const { return biped_.model; }
  int joint(const std::string& name) const { return model().bodies[model().body_index(name)].idx_v - 6; }

  State still(double t_s) const {
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(biped_.joint_count());
    return State{t_s, zero, zero, zero};
  }
  // Hip -t, knee 2t, ankle -t on one leg ("r_" or "l_"): that sole stays flat, the leg shortens.
  void crouch(Eigen::VectorXd& q, const std::string& side, double t_rad) const {
    q[joint(side + "hip_swing_joint")] = -t_rad;
    q[joint(side + "knee_joint")] = 2 * t_rad;
    q[joint(side + "ankle_swing_joint")] = -t_rad;
  }

  // The CSV gaitc reads: t, then q:, qd:, qdd: per joint in Dynamixel ID order, shortest round-trip
  // numbers so the command line sees exactly the doubles the test holds. `drop` leaves out one column,
  // `extra` adds one (with value 0), `replace` puts a raw token into a column of the first sample.
  fs::path write_trajectory(const std::vector<State>& states, const std::string& drop = "",
                            const std::string& extra = "", const std::string& replace_column = "",
                            const std::string& replace_token = "") const {
    std::vector<std::string> header = {"t"};
    for (const char* prefix : {"q:", "qd:", "qdd:"})
      for (const std::string& name : joint_names_) header.push_back(prefix + name);
    if (!extra.empty()) header.push_back(extra);
    std::string text = "# written by test_gaitc_dynamics\n";
    std::vector<std::string> kept;
    for (const std::string& column : header)
      if (column != drop) kept.push_back(column);
    text += gait::join(kept, ",") + "\n";
    for (std::size_t k = 0; k < states.size(); ++k) {
      const State& s = states[k];
      std::vector<std::string> fields;
      for (const std::string& column : kept) {
        std::string token;
        if (column == "t") {
          token = number(s.t_s);
        } else if (column == extra) {
          token = "0";
        } else {
          const std::size_t colon = column.find(':');
          const std::string prefix = column.substr(0, colon), name = column.substr(colon + 1);
          const Eigen::VectorXd& x = prefix == "q" ? s.q_rad : prefix == "qd" ? s.qd_rad_s : s.qdd_rad_s2;
          token = number(x[joint(name)]);
        }
        if (k == 0 && column == replace_column) token = replace_token;
        fields.push_back(token);
      }
      text += gait::join(fields, ",") + "\n";
    }
    const fs::path path = dir_ / "trajectory.csv";
    gait::write_file_atomic(path.string(), text);
    return path;
  }

  static std::string number(double x) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.17g", x);
    return buffer;
  }

  GaitcRun dynamics(const fs::path& trajectory, const std::string& support, bool json = true,
                    const std::string& robot = "") const {
    std::vector<std::string> args = {"dynamics", "--trajectory", trajectory.string(), "--support", support};
    if (json) args.emplace_back("--json");
    if (!robot.empty()) args.insert(args.end(), {"--robot", robot});
    return gaitc(args, dir_);
  }

  // A copy of the project's URDF with every occurrence of a name replaced (so that the links and joints
  // that refer to it still match and urdfdom accepts the file), for the bad-model cases.
  fs::path urdf_with(const std::string& from, const std::string& to) const {
    std::string text = gait::read_text_file(urdf_path());
    if (text.find(from) == std::string::npos) throw std::runtime_error("URDF has no '" + from + "'");
    for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
      text.replace(at, from.size(), to);
    const fs::path path = dir_ / "robot.urdf";
    gait::write_file_atomic(path.string(), text);
    return path;
  }

  gait::robot::Robot robot_;
  const gd::Biped& biped_ = robot_.biped;
  std::vector<std::string> joint_names_;  // Dynamixel ID order, as gaitc prints them
  fs::path dir_;
};

void expect_close(double got, double want, double tol, const std::string& what) {
  EXPECT_NEAR(got, want, tol * std::max(1.0, std::abs(want))) << what;
}

// Protects the acceptance check through the CLI: standing still in double support, the feet
// carry m g and the ZMP is the ground projection of the centre of mass.
TEST_F(GaitcDynamics, StandingStillInDoubleSupportCarriesWeightWithZmpUnderCom) {
  std::vector<State> states;
  for (int k = 0; k < kStandingSamples; ++k) states.push_back(still(k * kSamplePeriod_s));
  const GaitcRun run = dynamics(write_trajectory(states), "double");
  ASSERT_EQ(run.exit_code, kExitOk) << run.err;
  const Json doc = parse_json(run.out);
  EXPECT_EQ(doc["support"].text, "double");
  ASSERT_EQ(doc["samples"].items.size(), states.size());

  const double weight_n = kRobotMass_kg * kGravity_m_s2;
  ASSERT_NEAR(model().total_mass(), kRobotMass_kg, kPhysicsTol);
  gd::Data data(model());
  for (const Json& sample : doc["samples"].items) {
    const Json& right = sample["right_foot"]["wrench_world"];
    const Json& left = sample["left_foot"]["wrench_world"];
    EXPECT_TRUE(sample["right_foot"]["in_contact"].flag && sample["left_foot"]["in_contact"].flag);
    EXPECT_NEAR(right["fz_n"].num() + left["fz_n"].num(), weight_n, kPhysicsTol * weight_n);
    EXPECT_NEAR(right["fx_n"].num() + left["fx_n"].num(), 0.0, kPhysicsTol * weight_n);
    EXPECT_NEAR(right["fy_n"].num() + left["fy_n"].num(), 0.0, kPhysicsTol * weight_n);
    // The COM of the pose gaitc reports: its base pose and the zero joint angles of the file.
    Eigen::VectorXd q = gd::neutralConfiguration(model());
    for (int i = 0; i < 3; ++i) q[i] = sample["base_pose"]["position_m"][i].num();
    for (int i = 0; i < 4; ++i) q[3 + i] = sample["base_pose"]["quaternion_xyzw"][i].num();
    const Eigen::Vector3d com_m = gd::centerOfMass(model(), data, q);
    EXPECT_NEAR(sample["zmp_m"][0].num(), com_m.x(), kPositionTol_m);
    EXPECT_NEAR(sample["zmp_m"][1].num(), com_m.y(), kPositionTol_m);
    EXPECT_NEAR(sample["zmp_m"][2].num(), 0.0, kPositionTol_m);
  }
}

// Protects the CLI's parsing, joint-name mapping and printing: a right-support trajectory gives the
// numbers contactInverseDynamics gives when called directly on the same state.
TEST_F(GaitcDynamics, RightSupportEqualsLibraryCalledDirectly) {
  std::mt19937 rng(kSeed);
  std::normal_distribution<double> unit(0.0, 1.0);
  const int nj = biped_.joint_count();
  std::vector<State> states;
  for (int k = 0; k < kRandomSamples; ++k) {
    State s{k * kSamplePeriod_s, Eigen::VectorXd(nj), Eigen::VectorXd(nj), Eigen::VectorXd(nj)};
    for (int j = 0; j < nj; ++j) {
      s.q_rad[j] = kAngleSpread_rad * unit(rng);
      s.qd_rad_s[j] = kRateSpread_rad_s * unit(rng);
      s.qdd_rad_s2[j] = kAccelSpread_rad_s2 * unit(rng);
    }
    s.q_rad[joint("l_hip_swing_joint")] += kSwingHip_rad;
    s.q_rad[joint("l_knee_joint")] += kSwingKnee_rad;
    states.push_back(s);
  }
  const GaitcRun run = dynamics(write_trajectory(states), "right");
  ASSERT_EQ(run.exit_code, kExitOk) << run.err;
  const Json doc = parse_json(run.out);
  ASSERT_EQ(doc["samples"].items.size(), states.size());

  gd::ContactData cd(model());
  const gd::SE3 right_sole_at_origin;  // gaitc's world frame: the stance sole at the origin
  for (std::size_t k = 0; k < states.size(); ++k) {
    const State& state = states[k];
    const gd::ContactSolution& want = gd::contactInverseDynamics(biped_, cd, gd::Support::kRight, right_sole_at_origin,
                                                                 state.q_rad, state.qd_rad_s, state.qdd_rad_s2);
    const Json& got = doc["samples"][k];
    const std::string at = "sample " + std::to_string(k) + " ";
    expect_close(got["t_s"].num(), state.t_s, kRoundOffTol, at + "t");
    for (const std::string& name : joint_names_)
      expect_close(got["torque_nm"][name].num(), want.tau_nm[joint(name)], kRoundOffTol, at + name);
    const char* const wrench_keys[] = {"fx_n", "fy_n", "fz_n", "mx_nm", "my_nm", "mz_nm"};
    for (int i = 0; i < 6; ++i) {
      expect_close(got["right_foot"]["wrench_world"][wrench_keys[i]].num(), want.right.wrench_world[i], kRoundOffTol,
                   at + "right " + wrench_keys[i]);
      expect_close(got["left_foot"]["wrench_world"][wrench_keys[i]].num(), want.left.wrench_world[i], kRoundOffTol,
                   at + "left " + wrench_keys[i]);
    }
    EXPECT_TRUE(got["right_foot"]["in_contact"].flag);
    EXPECT_FALSE(got["left_foot"]["in_contact"].flag);
    EXPECT_EQ(got["left_foot"]["cop_m"].type, Json::Type::kNull);
    ASSERT_GT(want.right.normal_force_n, 0.0) << at << "the random state should push on the ground";
    expect_close(got["right_foot"]["friction_ratio"].num(), want.right.friction_ratio, kRoundOffTol, at + "friction");
    for (int i = 0; i < 3; ++i) {
      expect_close(got["zmp_m"][i].num(), want.zmp_world_m[i], kRoundOffTol, at + "zmp");
      expect_close(got["right_foot"]["cop_m"][i].num(), want.right.cop_world_m[i], kRoundOffTol, at + "cop");
      expect_close(got["base_pose"]["position_m"][i].num(), want.base_pose.translation[i], kRoundOffTol, at + "base");
    }
    const Eigen::Quaterniond rotation(want.base_pose.rotation);
    for (int i = 0; i < 4; ++i)
      expect_close(got["base_pose"]["quaternion_xyzw"][i].num(), rotation.coeffs()[i], kRoundOffTol, at + "quat");
  }
}

// Protects the table layout: a header naming every column with its unit, one aligned row per sample.
TEST_F(GaitcDynamics, TableHasOneAlignedRowPerSample) {
  const std::vector<State> states = {still(0.0), still(kSamplePeriod_s)};
  const GaitcRun run = dynamics(write_trajectory(states), "double", /*json=*/false);
  ASSERT_EQ(run.exit_code, kExitOk) << run.err;
  const std::vector<std::string_view> lines = gait::split_lines(run.out);
  ASSERT_EQ(lines.size(), states.size() + 1) << run.out;
  const std::vector<std::string_view> header = gait::split_whitespace(lines[0]);
  for (const char* column : {"t_s", "right_fz_n", "left_mx_nm", "right_friction", "zmp_x_m", "base_qw"})
    EXPECT_NE(std::find(header.begin(), header.end(), column), header.end()) << column;
  for (const std::string& name : joint_names_)
    EXPECT_NE(std::find(header.begin(), header.end(), "tau_nm:" + name), header.end()) << name;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    EXPECT_EQ(lines[i].size(), lines[0].size()) << "row " << i << " is not aligned with the header";
    EXPECT_EQ(gait::split_whitespace(lines[i]).size(), header.size());
  }
}

// Protects --help and the command list: the subcommand documents itself and gaitc lists it.
TEST_F(GaitcDynamics, HelpDescribesTheCommand) {
  const GaitcRun help = gaitc({"dynamics", "--help"}, dir_);
  EXPECT_EQ(help.exit_code, kExitOk);
  EXPECT_EQ(help.out.rfind("usage: gaitc dynamics", 0), 0u) << help.out;
  for (const char* option : {"--trajectory", "--support", "--robot", "--json"})
    EXPECT_NE(help.out.find(option), std::string::npos) << option;
  const GaitcRun top = gaitc({"--help"}, dir_);
  EXPECT_NE(top.out.find("dynamics"), std::string::npos) << top.out;
}

// Protects the robot checks: a URDF without the sole link the servo map names for a leg is a one-line
// error on the servo map's line that names it, naming the URDF and the link.
TEST_F(GaitcDynamics, UrdfWithoutSoleLinkIsAnError) {
  const fs::path trajectory = write_trajectory({still(0.0)});
  const fs::path urdf = urdf_with("\"l_sole_link\"", "\"l_foot_bottom\"");
  expect_one_line_error(dynamics(trajectory, "double", true, urdf.string()), kExitInputError,
                        std::string(GAIT_BIOLOID_SERVO_MAP) + ": line ", "l_sole_link, which " + urdf.string());
}

// Protects the robot checks: a URDF without a joint the servo map drives is a one-line error on the
// servo map's line, naming the joint and the URDF.
TEST_F(GaitcDynamics, UrdfWithoutExpectedJointIsAnError) {
  const fs::path trajectory = write_trajectory({still(0.0)});
  const fs::path urdf = urdf_with("\"r_knee_joint\"", "\"r_knee\"");
  expect_one_line_error(dynamics(trajectory, "double", true, urdf.string()), kExitInputError,
                        std::string(GAIT_BIOLOID_SERVO_MAP) + ": line ", "'r_knee_joint' is not a revolute joint of " + urdf.string());
}

// Protects the number rule: a non-finite value names the file, line and column.
TEST_F(GaitcDynamics, NonFiniteValueIsAnError) {
  for (const char* token : {"nan", "inf", "1.5rad"}) {
    const fs::path trajectory = write_trajectory({still(0.0)}, "", "", "qd:r_knee_joint", token);
    expect_one_line_error(dynamics(trajectory, "double"), kExitInputError, trajectory.string() + ": line 3: column ",
                          "'qd:r_knee_joint': '" + std::string(token) + "' is not a finite number");
  }
}

// Protects the row rule: a sample with a field missing is an error on its line, not a shifted read.
TEST_F(GaitcDynamics, RowWithWrongFieldCountIsAnError) {
  const fs::path trajectory = write_trajectory({still(0.0), still(kSamplePeriod_s)});
  std::string text = gait::read_text_file(trajectory.string());
  text.erase(text.rfind(','), 2);  // the last sample loses its last field ("0,0\n" -> "0\n")
  gait::write_file_atomic(trajectory.string(), text);
  expect_one_line_error(dynamics(trajectory, "double"), kExitInputError, trajectory.string() + ": line 4: ",
                        "expected 55 fields, found 54");
}

// Protects the column rule: every joint needs q, qd and qdd; a missing one is named.
TEST_F(GaitcDynamics, MissingColumnIsAnError) {
  const fs::path trajectory = write_trajectory({still(0.0)}, "qdd:l_ankle_lateral_joint");
  expect_one_line_error(dynamics(trajectory, "double"), kExitInputError, trajectory.string() + ": line 2: ",
                        "missing column 'qdd:l_ankle_lateral_joint'");
  const fs::path no_time = write_trajectory({still(0.0)}, "t");
  expect_one_line_error(dynamics(no_time, "double"), kExitInputError, no_time.string() + ": line 2: ",
                        "missing column 't'");
}

// Protects the column rule: a column that is not t or q/qd/qdd of a URDF joint is named, with its position.
TEST_F(GaitcDynamics, UnknownColumnIsAnError) {
  const fs::path unknown_joint = write_trajectory({still(0.0)}, "", "q:r_tail_joint");
  expect_one_line_error(dynamics(unknown_joint, "double"), kExitInputError, unknown_joint.string() + ": line 2: ",
                        "column 56 'q:r_tail_joint'");
  const fs::path unknown_quantity = write_trajectory({still(0.0)}, "", "tau:r_knee_joint");
  expect_one_line_error(dynamics(unknown_quantity, "double"), kExitInputError,
                        unknown_quantity.string() + ": line 2: ", "column 56 'tau:r_knee_joint'");
}

// Protects the support rule: double support with one sole lifted off the ground names the sample.
TEST_F(GaitcDynamics, DoubleSupportWithLiftedFootIsAnError) {
  State lifted = still(kSamplePeriod_s);
  crouch(lifted.q_rad, "l_", kCrouch_rad);  // the left leg shortens: its sole rises off the ground
  const fs::path trajectory = write_trajectory({still(0.0), lifted});
  expect_one_line_error(dynamics(trajectory, "double"), kExitInputError,
                        trajectory.string() + ": line 4: sample 2 (t = 0.01 s), double support: ",
                        "left sole is not flat on the ground");
}

// Protects the support rule: double support with a joint rate that moves a foot is rejected.
TEST_F(GaitcDynamics, DoubleSupportWithMovingFootIsAnError) {
  State moving = still(0.0);
  moving.qd_rad_s[joint("l_knee_joint")] = kFootMovingKneeRate_rad_s;
  const fs::path trajectory = write_trajectory({moving});
  expect_one_line_error(dynamics(trajectory, "double"), kExitInputError,
                        trajectory.string() + ": line 3: sample 1 (t = 0 s), double support: ", "feet move");
}

// Protects the support rule: in single support a swing sole below the ground contradicts the state.
TEST_F(GaitcDynamics, SingleSupportWithSwingFootBelowGroundIsAnError) {
  State sunk = still(0.0);
  crouch(sunk.q_rad, "r_", kCrouch_rad);  // the stance leg shortens: the straight left leg goes below z = 0
  const fs::path trajectory = write_trajectory({sunk});
  expect_one_line_error(dynamics(trajectory, "right"), kExitInputError,
                        trajectory.string() + ": line 3: sample 1 (t = 0 s), right support: ",
                        "left (swing) sole is");
}

// Protects the command-line rules: an unknown support mode is a usage error (exit 2) naming --support.
TEST_F(GaitcDynamics, UnknownSupportModeIsAUsageError) {
  const fs::path trajectory = write_trajectory({still(0.0)});
  expect_one_line_error(dynamics(trajectory, "both"), kExitUsage, "--support: ", "'both'");
  expect_one_line_error(gaitc({"dynamics", "--support", "double"}, dir_), kExitUsage, "dynamics: ",
                        "missing --trajectory");
}

}  // namespace
