// Tests of the robot files as gaitc takes them (--robot URDF, --servo-map CSV): the tables the project's
// robot compiles to, pinned by CRC; a robot with other names but the same structure compiling to the same
// bytes from its files alone; and every robot-file mistake a user can make as exit 1 with one line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <regex>
#include <string>
#include <vector>

#include "gait/common/file_io.hpp"
#include "gait/common/text.hpp"
#include "gait/table/table.hpp"
#include "gaitc_process.hpp"

namespace {

namespace fs = std::filesystem;

using gaitc_test::gaitc;
using gaitc_test::GaitcRun;
using gaitc_test::scratch_dir;

constexpr int kExitInputError = 1;

std::string reference_file(const std::string& relative) { return std::string(GAIT_REFERENCE_DIR) + "/" + relative; }

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

// `urdf` with the collision shapes of `link` taken out.
std::string without_collision(std::string urdf, const std::string& link) {
  const std::size_t begin = urdf.find("<link name=\"" + link + "\">");
  const std::size_t end = urdf.find("</link>", begin);
  for (std::size_t at = urdf.find("<collision>", begin); at < end; at = urdf.find("<collision>", begin)) {
    const std::size_t close = urdf.find("</collision>", at) + std::string("</collision>").size();
    urdf.erase(at, close - at);
  }
  return urdf;
}

// The robot files of a test: the project's, or edited copies in the test's scratch folder.
struct RobotFiles {
  fs::path urdf = GAIT_BIOLOID_URDF;
  fs::path servo_map = GAIT_BIOLOID_SERVO_MAP;
};

RobotFiles edited(const fs::path& dir, const std::string& urdf_text, const std::string& servo_map_text) {
  RobotFiles files{dir / "robot.urdf", dir / "servo_map.csv"};
  gait::write_file_atomic(files.urdf.string(), urdf_text);
  gait::write_file_atomic(files.servo_map.string(), servo_map_text);
  return files;
}

std::string project_urdf() { return gait::read_text_file(GAIT_BIOLOID_URDF); }
std::string project_servo_map() { return gait::read_text_file(GAIT_BIOLOID_SERVO_MAP); }

// `gaitc compile` of `motion` onto `robot` into dir/name.gtbl, quietly.
GaitcRun compile(const fs::path& dir, const std::string& motion, const std::string& name, const RobotFiles& robot,
                 const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args = {"compile", "--motion", motion, "-q", "--no-report", "--robot", robot.urdf.string(),
                                   "--servo-map", robot.servo_map.string(), "-o", (dir / (name + ".gtbl")).string()};
  args.insert(args.end(), extra.begin(), extra.end());
  return gaitc(args, dir);
}

// A failed run: exit 1, exactly one stderr line starting "gaitc: error: <prefix>" and holding `detail`.
void expect_file_error(const GaitcRun& run, const std::string& prefix, const std::string& detail) {
  EXPECT_EQ(run.exit_code, kExitInputError) << run.err;
  const std::vector<std::string> lines = run.err_lines();
  ASSERT_EQ(lines.size(), 1u) << run.err;
  EXPECT_EQ(lines.front().rfind("gaitc: error: " + prefix, 0), 0u) << lines.front();
  EXPECT_NE(lines.front().find(detail), std::string::npos) << lines.front();
  EXPECT_EQ(lines.front().find("internal error"), std::string::npos) << lines.front();
}

// Every joint and link of the project's robot under an opaque name (joint_00, link_00, ... in the order
// of the old names, so that the multibody, whose siblings come in name order, is the same tree in the
// same order), in the URDF and in the servo map.
std::pair<std::string, std::string> renamed_robot() {
  std::string urdf = project_urdf();
  std::string servo_map = project_servo_map();
  std::map<std::string, std::string> renames;
  for (const auto& [element, prefix] : {std::pair{"joint", "joint_"}, std::pair{"link", "link_"}}) {
    const std::regex declaration(std::string("<") + element + " name=\"([^\"]+)\"");
    std::vector<std::string> names;
    for (auto it = std::sregex_iterator(urdf.begin(), urdf.end(), declaration); it != std::sregex_iterator(); ++it)
      names.push_back((*it)[1]);
    std::sort(names.begin(), names.end());
    for (std::size_t i = 0; i < names.size(); ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "%s%02zu", prefix, i);
      renames[names[i]] = name;
    }
  }
  for (const auto& [from, to] : renames) {
    urdf = replaced(urdf, "\"" + from + "\"", "\"" + to + "\"");
    // The servo map's fields: a name is a whole field, between commas or at a line's end.
    servo_map = replaced(servo_map, "\n" + from + ",", "\n" + to + ",");
    servo_map = replaced(servo_map, "," + from + "\n", "," + to + "\n");
  }
  return {urdf, servo_map};
}

}  // namespace

// Protects the tables the project compiles: the built-in walk, the OpenSim .mot and the .c3d capture
// compile with the defaults to these CRCs. A change to the compiler that changes a table must change these
// on purpose. The built-in walk passes the physics check's gate; the captures do not walk yet (the walking
// issue), so their tables are written unchecked.
TEST(GaitcRobot, ProjectTablesKeepTheirCrcs) {
#ifdef GAIT_SANITIZER_BUILD
  GTEST_SKIP() << "the default compile runs the dynamics filter, minutes per run in the sanitizer build";
#endif
  const fs::path dir = scratch_dir();
  const struct {
    std::string motion;
    std::uint32_t crc32;
    bool walks;
  } pinned[] = {
      {"builtin", 0x9ac13869u, true},
      {reference_file("data/opensim/subject01_walk1_ik.mot"), 0x90118aabu, false},
      {reference_file("data/c3d/walking5.c3d"), 0x87f594c4u, false},
  };
  for (std::size_t k = 0; k < std::size(pinned); ++k) {
    const std::string name = "walk" + std::to_string(k);
    const GaitcRun run = compile(dir, pinned[k].motion, name, RobotFiles{},
                                 pinned[k].walks ? std::vector<std::string>{} : std::vector<std::string>{"--no-check"});
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const gait::table::Table table = gait::table::Table::read((dir / (name + ".gtbl")).string());
    EXPECT_EQ(table.crc32(), pinned[k].crc32) << pinned[k].motion;
  }
}

// Protects the one robot description: a robot whose every joint and link has another name, described by
// its own URDF and servo map alone, compiles the built-in walk to the project robot's bytes, filtered and
// kinematic. No stage below the command line may know a joint by its name.
TEST(GaitcRobot, RenamedRobotCompilesTheSameTable) {
  const fs::path dir = scratch_dir();
  const auto [urdf, servo_map] = renamed_robot();
  for (const char* old_name : {"\"r_knee_joint\"", "\"l_sole_link\"", "\"torso_link\""}) ASSERT_EQ(urdf.find(old_name), std::string::npos);
  ASSERT_EQ(servo_map.find("\nr_knee_joint,"), std::string::npos);
  ASSERT_EQ(servo_map.find(",l_sole_link"), std::string::npos);
  const RobotFiles renamed = edited(dir, urdf, servo_map);
  std::vector<std::vector<std::string>> variants = {{"--kinematic", "--no-check"}};
#ifndef GAIT_SANITIZER_BUILD
  // The dynamics filter (the paper's alone: the same robot description feeds the robust rows, and the
  // default recipe's minute per compile would buy no other coverage here).
  variants.push_back(gaitc_test::joined(gaitc_test::kPaperFilter, {"--no-check"}));
#endif
  for (const std::vector<std::string>& extra : variants) {
    const std::string tag = extra.front() == "--kinematic" ? "kinematic" : "filtered";
    const GaitcRun project = compile(dir, "builtin", "project_" + tag, RobotFiles{}, extra);
    const GaitcRun other = compile(dir, "builtin", "renamed_" + tag, renamed, extra);
    ASSERT_EQ(project.exit_code, 0) << project.err;
    ASSERT_EQ(other.exit_code, 0) << other.err;
    EXPECT_EQ(gait::read_binary_file((dir / ("renamed_" + tag + ".gtbl")).string()),
              gait::read_binary_file((dir / ("project_" + tag + ".gtbl")).string()))
        << tag;
  }
}

// Protects the error contract for robot files: each mistake below is exit 1 with one line naming the file
// (and the servo map's line) and the problem, never an internal error, for compile and export alike, and
// no table is written.
TEST(GaitcRobot, RobotFileMistakesAreOneLineFileErrors) {
  const fs::path dir = scratch_dir();
  const std::string urdf = project_urdf(), servo_map = project_servo_map();
  const std::string urdf_path = (dir / "robot.urdf").string(), map_path = (dir / "servo_map.csv").string();
  const struct {
    const char* what;
    std::string urdf, servo_map, prefix, detail;
  } cases[] = {
      {"not XML", "this is not a robot", servo_map, urdf_path + ": not a valid URDF", ""},
      {"a prismatic joint", replaced(urdf, "<joint name=\"l_elbow_joint\" type=\"revolute\">",
                                     "<joint name=\"l_elbow_joint\" type=\"prismatic\">"),
       servo_map, urdf_path + ": ", "l_elbow_joint"},
      {"no sole link", replaced(urdf, "\"l_sole_link\"", "\"l_plate_link\""), servo_map, map_path + ": line ",
       "left_leg ends in the link l_sole_link, which " + urdf_path + " does not have"},
      {"a joint the servo map drives is missing", replaced(urdf, "\"r_knee_joint\"", "\"r_knee\""), servo_map,
       map_path + ": line ", "'r_knee_joint' is not a revolute joint of " + urdf_path},
      {"a foot without a collision box", without_collision(urdf, "l_foot_link"), servo_map, urdf_path + ": ",
       "left_leg's sole l_sole_link: no collision box on the links fixed to l_ankle_lateral_joint"},
      {"an unknown limb", urdf, replaced(servo_map, "7,1,-154,right_leg", "7,1,-154,right_foot"), map_path + ": line ",
       "limb 'right_foot'"},
      {"a leg short of a joint", urdf,
       replaced(replaced(servo_map, "17,1,0,right_leg,r_sole_link", "17,1,0,,"), "18,-1,0,left_leg,l_sole_link", "18,-1,0,,"),
       map_path + ": ", "two legs of 6 joints"},
      {"legs of different lengths", urdf, replaced(servo_map, "17,1,0,right_leg,r_sole_link", "17,1,0,,"), map_path + ": ",
       "right_leg has 5 joints and left_leg 6"},
      {"a limb that is not one chain", urdf,
       replaced(replaced(servo_map, "5,1,-50,right_arm,r_lower_arm_link", "5,1,-50,right_leg,r_sole_link"),
                "17,1,0,right_leg,r_sole_link", "17,1,0,right_arm,r_lower_arm_link"),
       map_path + ": line ", "right_leg joint r_elbow_joint does not follow r_ankle_swing_joint"},
      {"a leg ending in a link not fixed to its ankle", urdf,
       replaced(servo_map, "right_leg,r_sole_link", "right_leg,r_upper_leg_link"), map_path + ": line ",
       "not fixed to its last joint r_ankle_lateral_joint"},
      {"a servo map without the limb columns", urdf,
       replaced(servo_map, "urdf_joint,dxl_id,direction,zero_offset_units,limb,tip_link", "urdf_joint,dxl_id,direction,zero_offset_units"),
       map_path + ": line ", "expected the header"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    const RobotFiles files = edited(dir, c.urdf, c.servo_map);
    expect_file_error(compile(dir, "builtin", "out", files, {"--kinematic"}), c.prefix, c.detail);
    EXPECT_FALSE(fs::exists(dir / "out.gtbl"));
  }
  // The export reads the same robot files the same way.
  const RobotFiles project;
  ASSERT_EQ(compile(dir, "builtin", "walk", project, {"--kinematic", "--no-check"}).exit_code, 0);
  const RobotFiles no_sole = edited(dir, replaced(urdf, "\"r_sole_link\"", "\"r_plate_link\""), servo_map);
  expect_file_error(gaitc({"export", (dir / "walk.gtbl").string(), "--robot", no_sole.urdf.string(), "--servo-map",
                           no_sole.servo_map.string(), "-o", (dir / "walk.csv").string()},
                          dir),
                    map_path + ": line ", "right_leg ends in the link r_sole_link");
  EXPECT_FALSE(fs::exists(dir / "walk.csv"));
}
