// Configuration errors: every bad field gives a message naming file, line, key, value and what
// was expected. Table style: each case mutates one line of a valid file.

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <sstream>

#include "config/config.hpp"
#include "support/test_support.hpp"

namespace cg = cobot_guard;

namespace {

const char* kRobot = R"(name: two_link
dh_convention: standard
joints:
  - name: j1
    type: revolute
    a_m: 0.5
    alpha_deg: 0
    d_m: 0.1
    theta_deg: 0
    limits: {position_min_rad: -3, position_max_rad: 3, velocity_max_rad_per_s: 2, acceleration_max_rad_per_s2: 5}
    link:
      mass_kg: 2.0
      com_m: [-0.25, 0, 0]
      inertia_kg_m2: [0.001, 0.04, 0.04, 0, 0, 0]
      capsules:
        - {a_m: [-0.5, 0, 0], b_m: [0, 0, 0], radius_m: 0.05}
  - name: j2
    type: prismatic
    a_m: 0
    alpha_deg: 0
    d_m: 0
    theta_deg: 0
    limits: {position_min_m: 0, position_max_m: 0.4, velocity_max_m_per_s: 0.5, acceleration_max_m_per_s2: 2}
    link:
      mass_kg: 1.0
      com_m: [0, 0, -0.1]
      inertia_kg_m2: [0.01, 0.01, 0.001, 0, 0, 0]
payload_kg: 0.5
)";

const char* kCell = R"(name: test_cell
robot:
  model: robot.yaml
  base_pose: {xyz_m: [0, 0, 0.8], rpy_deg: [0, 0, 90]}
sensors:
  - name: cam
    pose: {xyz_m: [1, 0, 2], rpy_deg: [180, 0, 0]}
    resolution_px: [64, 48]
    fov_deg: [80, 60]
    rate_hz: 30
    range_min_m: 0.2
    range_max_m: 5
    range_noise_m: 0.01
    dropout: 0.0
    background: {tolerance_m: 0.03, max_mismatch_fraction: 0.05}
scene:
  floor_z_m: 0
safety:
  collaboration: ssm        # ssm | ssm_pfl (PFL combined with SSM) | pfl (PFL alone)
  pfl_robot_mass: reflected # reflected (1 / u^T J B^-1 J^T u) | iso (M/2 + m_L)
  unlabelled_region: most_restrictive  # or {height_bands: [{below_m, region}, ...]}
  timeouts:
    joint_state_s: 0.02
    human_points_s: 0.1
    clock_offset_max_s: 0.002
  resume:
    hold_s: 0.5
    margin_m: 0.05
  ssm:
    human_speed_m_per_s: 1.6
    human_speed_source: iso_13855
    human_speed_close_m_per_s: 2.0
    close_distance_m: 0.5
    human_speed_floor_m_per_s: 0.8
    reaction_time_s: 0.05
    intrusion_distance_m: 0.0
    human_uncertainty_m: 0.04
    robot_uncertainty_m: 0.01
    max_tool_speed_m_per_s: 2.0
    stopping:
      model: constant_deceleration
      deceleration_m_per_s2: 2.5
      delay_s: 0.02
  body_regions:
    - {id: 1, name: skull, quasi_static_force_n: 130, transient_force_n: not_permitted, effective_mass_kg: 4.4, spring_constant_n_per_mm: 150}
    - {id: 10, name: hand, quasi_static_force_n: 140, transient_force_n: 280, effective_mass_kg: 0.6, spring_constant_n_per_mm: 75}
perception:
  voxel_size_m: 0.04               # map resolution; a voxel counts as occupied whole
  self_filter_margin_m: 0.03       # robot capsules grow by this before removing its points
  scene_margin_m: 0.03             # floor and boxes grow by this
  monitored_volume: {min_m: [-2, -2, 0], max_m: [2, 2, 2.5]}
  max_non_finite_fraction: 0.6     # more NaN than this: a blind sensor, not an empty room
  max_points: 400000               # 640 x 480 with margin; buffers are sized to it
  channel_tolerance_m: 0.01        # FCL and the direct channel must agree to this
  occluded_space: possibly_occupied  # what no camera sees may hold a person
  unseen: {open_faces: [x_min, x_max, y_min, y_max, z_max], min_person_volume_m3: 0.03, depth_margin_m: 0.03}
dds:
  domain: 3
)";

std::string replace_once(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test setup: '" << from << "' not in the file";
  if (at != std::string::npos)
    text.replace(at, from.size(), to);
  return text;
}

/// 1-based line of the first occurrence of `needle`.
int line_of(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  if (at == std::string::npos)
    return -1;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

struct Case {
  const char* name;
  const char* from;               ///< text of the valid file to replace
  const char* to;                 ///< its replacement
  const char* expected;           ///< must appear in the message after "file:line: "
  const char* line_at = nullptr;  ///< text on the reported line, when not `to` (missing keys)
};

std::string error_of(const std::function<void()>& load) {
  try {
    load();
  } catch (const cg::ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

/// Expects `load` of `base` with the case's edit to fail as the case says; returns the message.
std::string expect_error(const Case& c, const std::string& base, const std::string& file_name,
                         const std::function<void(const std::filesystem::path&)>& load) {
  const std::string text = replace_once(base, c.from, c.to);
  const std::filesystem::path file = cg::test::write_temp(file_name, text);
  const std::string msg = error_of([&] { load(file); });
  const int line = line_of(text, c.line_at != nullptr ? c.line_at : c.to);
  const std::string where = file.string() + ":" + std::to_string(line) + ": ";
  EXPECT_EQ(msg.rfind(where, 0), 0u)
      << c.name << ": expected to start with '" << where << "', got: " << msg;
  EXPECT_NE(msg.find(c.expected), std::string::npos)
      << c.name << ": expected '" << c.expected << "' in: " << msg;
  // The command says the same and exits 2.
  const auto r =
      cg::test::run_command({cg::test::binary_path().string(), "check-config", file.string()});
  EXPECT_EQ(r.exit_code, 2) << c.name;
  EXPECT_EQ(r.err, "configuration error: " + msg + "\n") << c.name;
  EXPECT_TRUE(r.out.empty()) << c.name;
  return msg;
}

/// The test cell (kCell, with kRobot beside it in `dir`) with the case's edit must fail so.
std::string expect_cell_error(const Case& c, const std::string& dir) {
  cg::test::write_temp(dir + "/robot.yaml", kRobot);
  return expect_error(c, kCell, dir + "/cell.yaml", [](const auto& f) { (void)cg::load_cell(f); });
}

}  // namespace

TEST(RobotConfig, ValidFileLoads) {
  const auto file = cg::test::write_temp("valid/robot.yaml", kRobot);
  const cg::RobotModel m = cg::load_robot_model(file);
  ASSERT_EQ(m.dof(), 2u);
  EXPECT_EQ(m.joints[1].type, cg::JointType::kPrismatic);
  EXPECT_DOUBLE_EQ(m.links[0].inertia.mass_kg, 2.0);
  EXPECT_DOUBLE_EQ(m.links[0].capsules.at(0).radius_m, 0.05);
  EXPECT_DOUBLE_EQ(m.payload_kg, 0.5);
}

TEST(RobotConfig, EachBadFieldIsNamed) {
  const Case cases[] = {
      {"negative mass", "mass_kg: 2.0", "mass_kg: -1.2",
       "joints[0].link.mass_kg: '-1.2': must be >= 0"},
      {"unknown joint type", "type: prismatic", "type: spherical",
       "joints[1].type: 'spherical': expected revolute or prismatic"},
      {"unknown convention", "dh_convention: standard", "dh_convention: craig",
       "dh_convention: 'craig': expected standard or modified"},
      {"limits reversed", "position_max_m: 0.4", "position_max_m: -0.4",
       "joints[1].limits.position_max_m: '-0.4': must be greater than position_min_m"},
      {"zero velocity limit", "velocity_max_rad_per_s: 2", "velocity_max_rad_per_s: 0",
       "joints[0].limits.velocity_max_rad_per_s: '0': must be > 0"},
      {"not a number", "a_m: 0.5", "a_m: half", "joints[0].a_m: 'half': expected a number"},
      {"not finite", "d_m: 0.1", "d_m: .nan", "joints[0].d_m: '.nan': must be a finite number"},
      {"typo in a key", "payload_kg: 0.5", "payload_kgs: 0.5", "payload_kgs: unknown key"},
      {"impossible inertia", "inertia_kg_m2: [0.001, 0.04, 0.04, 0, 0, 0]",
       "inertia_kg_m2: [0.001, 0.04, 0.5, 0, 0, 0]",
       "joints[0].link.inertia_kg_m2: a list: must be positive semi-definite"},
      {"zero capsule radius", "radius_m: 0.05", "radius_m: 0",
       "joints[0].link.capsules[0].radius_m: '0': must be > 0"},
      {"short vector", "com_m: [0, 0, -0.1]", "com_m: [0, 0]",
       "joints[1].link.com_m: a list: expected a list of 3 numbers"},
      {"duplicate joint", "- name: j2", "- name: \"j1\"",
       "joints[1].name: 'j1': duplicate joint name"},
      {"unit of the wrong joint type", "position_min_m: 0,", "position_min_rad: 0,",
       "joints[1].limits.position_min_m: required key is missing"},
  };
  for (const Case& c : cases) {
    expect_error(c, kRobot, std::string("robot_") + std::to_string(&c - cases) + ".yaml",
                 [](const auto& f) { (void)cg::load_robot_model(f); });
  }
}

TEST(RobotConfig, SyntaxErrorNamesTheLine) {
  const std::string text = replace_once(kRobot, "a_m: 0.5", "a_m: [0.5");
  const auto file = cg::test::write_temp("syntax.yaml", text);
  const std::string msg = error_of([&] { (void)cg::load_robot_model(file); });
  EXPECT_NE(msg.find(file.string() + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not valid YAML"), std::string::npos) << msg;
}

TEST(RobotConfig, MissingFileIsAnError) {
  const std::string msg = error_of([] { (void)cg::load_robot_model("/nonexistent/r.yaml"); });
  EXPECT_EQ(msg, "/nonexistent/r.yaml: cannot open file");
}

TEST(CellConfig, ValidFileLoadsWithItsRobot) {
  cg::test::write_temp("cell_ok/robot.yaml", kRobot);
  const auto file = cg::test::write_temp("cell_ok/cell.yaml", kCell);
  const cg::CellConfig cell = cg::load_cell(file);
  EXPECT_EQ(cell.robot.name, "two_link");
  EXPECT_EQ(cell.dds_domain, 3);
  ASSERT_EQ(cell.safety.body_regions.size(), 2u);
  EXPECT_FALSE(cell.safety.body_regions[0].transient_force_n.has_value());
  EXPECT_DOUBLE_EQ(cell.safety.body_regions[1].spring_constant_n_per_m, 75000.0);
  // Base yawed 90 deg about the vertical: gravity stays straight down in the base frame.
  EXPECT_NEAR((cell.robot.g_B - Eigen::Vector3d(0, 0, -9.81)).norm(), 0.0, 1e-12);
}

TEST(CellConfig, TheAuditLogIsRelativeToTheCellWithItsDefaults) {
  cg::test::write_temp("cell_audit/robot.yaml", kRobot);
  const auto file = cg::test::write_temp(
      "cell_audit/cell.yaml",
      replace_once(kCell, "domain: 3", "domain: 3\naudit: {path: log/a.jsonl}"));
  const cg::CellConfig cell = cg::load_cell(file);
  EXPECT_EQ(cell.audit.path, file.parent_path() / "log/a.jsonl");
  EXPECT_EQ(cell.audit.max_bytes, 10'000'000u);
  EXPECT_EQ(cell.audit.keep, 5);
  const auto none = cg::test::write_temp("cell_audit/none.yaml", kCell);
  EXPECT_TRUE(cg::load_cell(none).audit.path.empty());
}

TEST(CellConfig, GravityFollowsATiltedBase) {
  cg::test::write_temp("cell_tilt/robot.yaml", kRobot);
  const auto file = cg::test::write_temp(
      "cell_tilt/cell.yaml", replace_once(kCell, "rpy_deg: [0, 0, 90]", "rpy_deg: [90, 0, 0]"));
  const cg::CellConfig cell = cg::load_cell(file);
  // Base rolled +90 deg about x (a wall mount): world -z is base +y... R^T (0,0,-g).
  EXPECT_NEAR((cell.robot.g_B - Eigen::Vector3d(0, -9.81, 0)).norm(), 0.0, 1e-12);
}

TEST(CellConfig, EachBadFieldIsNamed) {
  const Case cases[] = {
      {"zero timeout", "joint_state_s: 0.02", "joint_state_s: 0",
       "safety.timeouts.joint_state_s: '0': must be in (0, 1]"},
      {"negative uncertainty", "human_uncertainty_m: 0.04", "human_uncertainty_m: -0.04",
       "safety.ssm.human_uncertainty_m: '-0.04': must be >= 0"},
      {"missing safety parameter", "    reaction_time_s: 0.05\n", "    reaction_timee_s: 0.05\n",
       "safety.ssm.reaction_time_s: required key is missing", "human_speed_m_per_s: 1.6"},
      {"negative force", "transient_force_n: 280", "transient_force_n: -280",
       "safety.body_regions[1].transient_force_n: '-280': must be > 0"},
      {"duplicate region", "{id: 10,", "{id:  1,",
       "safety.body_regions[1].id: '1': duplicate body region id"},
      {"domain out of range", "domain: 3", "domain: 300",
       "dds.domain: '300': must be an integer in [0, 232]"},
      {"missing robot file", "model: robot.yaml", "model: nope.yaml",
       "robot.model: 'nope.yaml': no such file"},
      {"unknown stopping model", "model: constant_deceleration", "model: magic",
       "safety.ssm.stopping.model: 'magic': expected constant_deceleration or table"},
      {"dropout of one", "dropout: 0.0", "dropout: 1.0",
       "sensors[0].dropout: '1.0': must be in [0, 1)"},
      {"inverted volume", "max_m: [2, 2, 2.5]", "max_m: [2, -2, 2.5]",
       "perception.monitored_volume.max_m: a list: must exceed min_m on every axis"},
      {"voxel too small", "voxel_size_m: 0.04", "voxel_size_m: 0.001",
       "perception.voxel_size_m: '0.001': must be in [0.005, 0.5]"},
      {"volume beyond the octree", "{min_m: [-2, -2, 0], max_m: [2, 2, 2.5]}",
       "{min_m: [1396, -2, 0], max_m: [1400, 2, 2.5]}",
       "perception.monitored_volume.max_m: a list: reaches 1400 m from the robot's base on an "
       "axis: more than 32000 voxels of perception.voxel_size_m, beyond the map's octree"},
      {"audit log too small to rotate", "domain: 3",
       "domain: 3\naudit: {path: a.jsonl, max_bytes: 100}",
       "audit.max_bytes: '100': must be in [65536, 1e+12]", "audit:"},
      {"audit log without a file", "domain: 3", "domain: 3\naudit: {path: '', keep: 2}",
       "audit.path: '': expected a non-empty string", "audit:"},
      {"audit log keeping none", "domain: 3", "domain: 3\naudit: {path: a.jsonl, keep: 0}",
       "audit.keep: '0': must be an integer in [1, 100]", "audit:"},
      {"missing resume hold", "    hold_s: 0.5\n", "    hold: 0.5\n",
       "safety.resume.hold_s: required key is missing", "hold: 0.5"},
      {"fractional resolution", "resolution_px: [64, 48]", "resolution_px: [64.5, 48]",
       "sensors[0].resolution_px: a list: expected two whole numbers"},
      {"pressure limit on the head", "transient_force_n: not_permitted, effective_mass_kg: 4.4,",
       "transient_force_n: not_permitted, transient_pressure_n_per_cm2: 100, "
       "effective_mass_kg: 4.4,",
       "safety.body_regions[0].transient_pressure_n_per_cm2: '100': a region without transient "
       "contact has no limit"},
      {"unknown human speed source", "human_speed_source: iso_13855", "human_speed_source: guess",
       "safety.ssm.human_speed_source: 'guess': expected iso_13855 or measured"},
      {"measured without tracking", "human_speed_source: iso_13855", "human_speed_source: measured",
       "safety.ssm.human_speed_tracking: required key is missing", "human_speed_m_per_s: 1.6"},
      {"two cameras on the default topic", "scene:\n",
       "  - name: cam2\n    pose: {xyz_m: [1, 0, 2], rpy_deg: [180, 0, 0]}\n"
       "    resolution_px: [64, 48]\n    fov_deg: [80, 60]\n    rate_hz: 30\n"
       "    range_min_m: 0.2\n    range_max_m: 5\n    range_noise_m: 0.01\n"
       "    dropout: 0.0\n    background: {tolerance_m: 0.03, max_mismatch_fraction: "
       "0.05}\nscene:\n",
       "sensors: a list: sensors 'cam' and 'cam2' share the topic /human/points",
       "  - name: cam\n"},
      {"two cameras on one topic", "  - name: cam\n",
       "  - name: cam0\n    topic: /a\n"
       "    pose: {xyz_m: [1, 0, 2], rpy_deg: [180, 0, 0]}\n"
       "    resolution_px: [64, 48]\n    fov_deg: [80, 60]\n    rate_hz: 30\n"
       "    range_min_m: 0.2\n    range_max_m: 5\n    range_noise_m: 0.01\n"
       "    dropout: 0.0\n    background: {tolerance_m: 0.03, max_mismatch_fraction: 0.05}\n"
       "  - name: cam\n    topic: /a\n",
       "sensors: a list: sensors 'cam0' and 'cam' share the topic /a", "  - name: cam0\n"},
      {"two cameras of one name", "  - name: cam\n",
       "  - name: cam\n    topic: /a\n"
       "    pose: {xyz_m: [1, 0, 2], rpy_deg: [180, 0, 0]}\n"
       "    resolution_px: [64, 48]\n    fov_deg: [80, 60]\n    rate_hz: 30\n"
       "    range_min_m: 0.2\n    range_max_m: 5\n    range_noise_m: 0.01\n"
       "    dropout: 0.0\n    background: {tolerance_m: 0.03, max_mismatch_fraction: 0.05}\n"
       "  - name: cam\n    topic: /b\n",
       "sensors: a list: two sensors named 'cam'", "  - name: cam\n    topic: /a\n"},
      {"a sensor on the monitor's topic", "  - name: cam\n",
       "  - name: cam\n    topic: /safety/speed_scaling\n",
       "sensors: a list: sensor 'cam': topic /safety/speed_scaling is one of the monitor's own "
       "topics",
       "  - name: cam\n"},
      {"a background tolerance below the noise", "background: {tolerance_m: 0.03,",
       "background: {tolerance_m: 0.02,",
       "sensors[0].background.tolerance_m: '0.02': below 3 range_noise_m"},
      {"a background of another shape",
       "background: {tolerance_m: 0.03, max_mismatch_fraction: 0.05}", "background: off",
       "sensors[0].background: 'off': expected {tolerance_m, max_mismatch_fraction} or none"},
      {"a topic that is no topic", "  - name: cam\n", "  - name: cam\n    topic: points\n",
       "sensors[0].topic: 'points': expected a topic name such as /cameras/side/points",
       "    topic: points\n"},
      {"a topic that grants every topic", "  - name: cam\n", "  - name: cam\n    topic: /*\n",
       "sensors[0].topic: '/*': expected a topic name such as /cameras/side/points",
       "    topic: /*\n"},
      {"a camera named as no role can be", "  - name: cam\n", "  - name: cam,OU=x\n",
       "sensors[0].name: 'cam,OU=x': expected letters, digits and '_' only", "  - name: cam,"},
      {"a security section without a keystore", "domain: 3", "domain: 3\nsecurity: {}",
       "security.keystore: required key is missing", "security:"},
      {"a runtime folder glued to a name", "domain: 3",
       "domain: 3\nsecurity: {keystore: '${RUNTIME_DIR}x'}",
       "security.keystore: '${RUNTIME_DIR}x': ${RUNTIME_DIR} must be followed by / or nothing",
       "security:"},
      {"window of two frames", "human_speed_source: iso_13855",
       "human_speed_source: measured\n    human_speed_tracking: {window_frames: 2, "
       "confidence_k: 2, max_gap_s: 0.2}",
       "safety.ssm.human_speed_tracking.window_frames: '2': must be an integer in [3, 64]",
       "human_speed_tracking"},
  };
  for (const Case& c : cases)
    (void)expect_cell_error(c, "cell_bad_" + std::to_string(&c - cases));
}

// Issue 13 item 2: a stopping model the robot's joints cannot deliver in any configuration is
// refused. The test robot's tool moves at most (0.5 + 0.1 + 0.4) m x qd_1 + qd_2 (the reach
// from joint 1's axis: link 1's a and d and joint 2's 0.4 m stroke; joint 2 prismatic), so a
// stop within 5 rad/s^2 and 2 m/s^2 decelerates the tool by at most 1.0 x 5 + 2 = 7 m/s^2.
TEST(CellConfig, AStopTheJointsCannotDeliverIsRefused) {
  const Case cases[] = {
      {"constant deceleration", "deceleration_m_per_s2: 2.5", "deceleration_m_per_s2: 8",
       "safety.ssm.stopping: a mapping: deceleration_m_per_s2 8 m/s^2 is beyond what the robot's "
       "joints can deliver at the tool: at most 7 m/s^2",
       "model: constant_deceleration"},
      {"table",
       "model: constant_deceleration\n      deceleration_m_per_s2: 2.5\n      delay_s: 0.02",
       "model: table\n      speed_m_per_s: [0.5, 1.0]\n      stopping_time_s: [0.05, 0.2]\n"
       "      stopping_distance_m: [0.01, 0.1]",
       "stopping 0.5 m/s in 0.05 s is beyond what the robot's joints can deliver", "model: table"},
  };
  for (const Case& c : cases)
    (void)expect_cell_error(c, "cell_stop_" + std::to_string(&c - cases));
  // 7 m/s^2 itself is accepted.
  cg::test::write_temp("cell_stop_ok/robot.yaml", kRobot);
  const auto ok = cg::test::write_temp(
      "cell_stop_ok/cell.yaml",
      replace_once(kCell, "deceleration_m_per_s2: 2.5", "deceleration_m_per_s2: 7"));
  EXPECT_NO_THROW((void)cg::load_cell(ok));
}

// A robot whose joints cannot follow the monitor's rising scale (2 /s): a_j / qd_max,j = 3 / 2
// = 1.5 /s for j1 is refused by the cell that uses it, naming the joint.
TEST(CellConfig, JointsThatCannotFollowTheScaleAreRefused) {
  std::string robot = kRobot;
  const std::string from = "velocity_max_rad_per_s: 2, acceleration_max_rad_per_s2: 5";
  robot.replace(robot.find(from), from.size(),
                "velocity_max_rad_per_s: 2, acceleration_max_rad_per_s2: 3");
  cg::test::write_temp("cell_slow_ramp/robot.yaml", robot);
  const auto file = cg::test::write_temp("cell_slow_ramp/cell.yaml", kCell);
  std::string msg;
  try {
    (void)cg::load_cell(file);
  } catch (const cg::ConfigError& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find("robot.model: 'robot.yaml': joint j1: acceleration_max / velocity_max = 1.5"),
            std::string::npos)
      << msg;
}

// Item 15 of issue 13: the standard's numbers (ISO 13855's approach speeds and close
// distance, ISO/TS 15066 Tables A.2 and A.3; ../shared/reference/iso_ts_15066.md) are the
// least a cell may use unless it names a deviation with its reason. On the code before, every
// one of these loaded without a word.
TEST(CellConfig, TheStandardsNumbersNeedANamedDeviation) {
  const char* kAdvice = "; to run below the standard, name it in safety.deviations";
  const Case cases[] = {
      {"walking speed", "human_speed_m_per_s: 1.6", "human_speed_m_per_s: 1.2",
       "safety.ssm.human_speed_m_per_s: '1.2': 1.2 m/s is below ISO 13855's 1.6 m/s"},
      {"close speed", "human_speed_close_m_per_s: 2.0", "human_speed_close_m_per_s: 1.8",
       "safety.ssm.human_speed_close_m_per_s: '1.8': 1.8 m/s is below ISO 13855's 2 m/s"},
      {"close distance", "close_distance_m: 0.5", "close_distance_m: 0.4",
       "safety.ssm.close_distance_m: '0.4': 0.4 m is below ISO 13855's 0.5 m"},
      {"hand force", "transient_force_n: 280", "transient_force_n: 300",
       "safety.body_regions[1].transient_force_n: '300': 300 N is above 280 N (ISO/TS 15066 "
       "Table A.2/A.3, hand_fingers)"},
      {"hand quasi-static force", "quasi_static_force_n: 140", "quasi_static_force_n: 150",
       "safety.body_regions[1].quasi_static_force_n: '150': 150 N is above 140 N"},
      {"hand mass", "effective_mass_kg: 0.6", "effective_mass_kg: 0.4",
       "safety.body_regions[1].effective_mass_kg: '0.4': 0.4 kg is below 0.6 kg"},
      {"hand spring", "spring_constant_n_per_mm: 75}\nperception",
       "spring_constant_n_per_mm: 50}\nperception",
       "safety.body_regions[1].spring_constant_n_per_mm: '50': 50 N/mm is below 75 N/mm"},
      {"transient contact with the skull", "transient_force_n: not_permitted",
       "transient_force_n: 200",
       "safety.body_regions[0].transient_force_n: '200': transient contact is not permitted"},
      {"a region the table does not have", "{id: 10,", "{id: 13,",
       "safety.body_regions[1].id: '13': region 13 is not in ISO/TS 15066 Table A.2"},
      {"a deviation that relaxes nothing", "  body_regions:\n",
       "  deviations:\n    - {parameter: ssm.human_speed_m_per_s, reason: fenced aisle}\n"
       "  body_regions:\n",
       "safety.deviations[0].parameter: 'ssm.human_speed_m_per_s': "
       "'ssm.human_speed_m_per_s' meets the standard or is no parameter it bounds",
       "    - {parameter"},
      {"a deviation without its reason", "  body_regions:\n",
       "  deviations:\n    - {parameter: ssm.human_speed_m_per_s, reason: ''}\n"
       "  body_regions:\n",
       "safety.deviations[0].reason: '': expected a non-empty string", "    - {parameter"},
  };
  for (const Case& c : cases) {
    const std::string msg = expect_cell_error(c, "cell_iso_" + std::to_string(&c - cases));
    if (&c - cases < 9) {  // the values below the standard also say how to proceed
      EXPECT_NE(msg.find(kAdvice), std::string::npos) << c.name << ": " << msg;
    }
  }
}

// Issue 13 item 7: a cell that permits contact (collaboration ssm_pfl or pfl) must say where
// a body part may be clamped against the scene: within a positive distance of it.
TEST(CellConfig, ContactNeedsTheClampingDistance) {
  const char* kPfl = "collaboration: ssm_pfl  #";
  const Case cases[] = {
      {"contact without clamping", "collaboration: ssm        #", kPfl,
       "safety.clamping: required key is missing"},
      {"no clamping distance", "collaboration: ssm        #",
       "clamping: {distance_m: 0}\n  collaboration: ssm_pfl  #", "safety.clamping.distance_m: '0'"},
      {"a negative clamping distance", "collaboration: ssm        #",
       "clamping: {distance_m: -0.1}\n  collaboration: ssm_pfl  #",
       "safety.clamping.distance_m: '-0.1'"},
      {"a clamping distance within the scene margin and a voxel", "collaboration: ssm        #",
       "clamping: {distance_m: 0.001}\n  collaboration: ssm_pfl  #",
       "safety.clamping.distance_m: '0.001': below perception.scene_margin_m + voxel_size_m"},
  };
  for (const Case& c : cases)
    (void)expect_cell_error(c, "cell_clamp_" + std::to_string(&c - cases));
  cg::test::write_temp("cell_clamp_ok/robot.yaml", kRobot);
  const auto ok = cg::test::write_temp(
      "cell_clamp_ok/cell.yaml",
      replace_once(kCell, "collaboration: ssm        #",
                   "clamping: {distance_m: 0.1}\n  collaboration: ssm_pfl  #"));
  const cg::CellConfig cell = cg::load_cell(ok);
  EXPECT_TRUE(cell.safety.clamping.configured);
  EXPECT_DOUBLE_EQ(cell.safety.clamping.distance_m, 0.1);
}

// Named with its reason, the same values load, and the cell reports each deviation; the
// check-config command prints it as a warning on stderr.
TEST(CellConfig, ANamedDeviationLoadsAndIsReported) {
  cg::test::write_temp("cell_deviation/robot.yaml", kRobot);
  std::string text = replace_once(kCell, "human_speed_m_per_s: 1.6", "human_speed_m_per_s: 1.2");
  text = replace_once(text, "transient_force_n: 280", "transient_force_n: 300");
  text = replace_once(text, "  body_regions:\n",
                      "  deviations:\n"
                      "    - {parameter: ssm.human_speed_m_per_s, reason: 'walkway fenced to a "
                      "walking pace, risk assessment RA-12'}\n"
                      "    - {parameter: body_regions.10.transient_force_n, reason: 'gloves'}\n"
                      "  body_regions:\n");
  const auto file = cg::test::write_temp("cell_deviation/cell.yaml", text);
  const cg::CellConfig cell = cg::load_cell(file);
  EXPECT_DOUBLE_EQ(cell.safety.ssm.human_speed_m_per_s, 1.2);
  ASSERT_EQ(cell.safety.deviations.size(), 2u);
  EXPECT_EQ(cell.safety.deviations[0],
            "ssm.human_speed_m_per_s: 1.2 m/s is below ISO 13855's 1.6 m/s (deviation: walkway "
            "fenced to a walking pace, risk assessment RA-12)");
  EXPECT_EQ(cell.safety.deviations[1],
            "body_regions.10.transient_force_n: 300 N is above 280 N (ISO/TS 15066 Table "
            "A.2/A.3, hand_fingers) (deviation: gloves)");
  // Both are among the cell's warnings; this cell counts hidden space as occupied, so there
  // is no other.
  ASSERT_EQ(cell.warnings.size(), 2u);
  EXPECT_EQ(cell.warnings[0], "deviation from the standard: " + cell.safety.deviations[0]);
  const auto r =
      cg::test::run_command({cg::test::binary_path().string(), "check-config", file.string()});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.err.find(file.string() + ": warning: deviation from the standard: "
                                       "ssm.human_speed_m_per_s: 1.2 m/s"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.out.find("\"warnings\""), std::string::npos);
}

// Space hidden from the camera counted as free, or free unless just behind a person, is the
// less safe choice: a warning (issue 15: possibly_occupied is the safe one).
TEST(CellConfig, HiddenSpaceCountedFreeIsAWarning) {
  cg::test::write_temp("cell_free/robot.yaml", kRobot);
  const std::string unseen =
      "occluded_space: possibly_occupied  # what no camera sees may hold a person\n"
      "  unseen: {open_faces: [x_min, x_max, y_min, y_max, z_max], min_person_volume_m3: 0.03, "
      "depth_margin_m: 0.03}";
  for (const auto& [to, start] : std::vector<std::pair<std::string, std::string>>{
           {"occluded_space: free", "perception.occluded_space: free"},
           {"occluded_space: occupied_behind_people\n  occlusion_depth_m: 0.4",
            "perception.occluded_space: occupied_behind_people"}}) {
    const auto file = cg::test::write_temp("cell_free/cell.yaml", replace_once(kCell, unseen, to));
    const cg::CellConfig cell = cg::load_cell(file);
    ASSERT_EQ(cell.warnings.size(), 1u) << to;
    EXPECT_EQ(cell.warnings[0].rfind(start, 0), 0u) << cell.warnings[0];
  }
}

// The unseen-space model's keys are checked: a face that is none, a missing volume.
TEST(CellConfig, UnseenSpaceKeysAreChecked) {
  cg::test::write_temp("cell_unseen/robot.yaml", kRobot);
  const auto fails = [&](const std::string& from, const std::string& to) {
    const auto file = cg::test::write_temp("cell_unseen/cell.yaml", replace_once(kCell, from, to));
    try {
      (void)cg::load_cell(file);
    } catch (const cg::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("loaded");
  };
  const std::string face = fails("z_max]", "ceiling]");
  EXPECT_NE(face.find("perception.unseen.open_faces"), std::string::npos) << face;
  EXPECT_NE(face.find("'ceiling' is no face"), std::string::npos) << face;
  EXPECT_NE(fails("min_person_volume_m3: 0.03, ", "").find("min_person_volume_m3"),
            std::string::npos);
  EXPECT_NE(fails("open_faces: [x_min, x_max, y_min, y_max, z_max]", "open_faces: x_min")
                .find("expected a list of faces"),
            std::string::npos);
  EXPECT_NE(fails("depth_margin_m: 0.03", "depth_margin_m: 0").find("depth_margin_m"),
            std::string::npos);
  // A grid the model cannot hold is refused, not allocated (5 mm voxels over the volume).
  const std::string huge = fails("voxel_size_m: ", "voxel_size_m: 0.005  # ");
  EXPECT_NE(huge.find("more than 16 million"), std::string::npos) << huge;
  // The restart interlock: off unless the cell says so, a boolean, and warned about when on.
  const auto load = [&](const std::string& from, const std::string& to) {
    return cg::load_cell(
        cg::test::write_temp("cell_unseen/cell.yaml", replace_once(kCell, from, to)));
  };
  EXPECT_FALSE(load("", "").perception.unseen_reset_confirms_clear);
  const cg::CellConfig on =
      load("depth_margin_m: 0.03", "depth_margin_m: 0.03, reset_confirms_clear: true");
  EXPECT_TRUE(on.perception.unseen_reset_confirms_clear);
  EXPECT_TRUE(std::any_of(on.warnings.begin(), on.warnings.end(), [](const std::string& w) {
    return w.find("perception.unseen.reset_confirms_clear") != std::string::npos &&
           w.find("outside the cell") != std::string::npos;
  }));
  const std::string word =
      fails("depth_margin_m: 0.03", "depth_margin_m: 0.03, reset_confirms_clear: maybe");
  EXPECT_NE(word.find("perception.unseen.reset_confirms_clear"), std::string::npos) << word;
}

// A camera without a reference background, or with a lax one, is warned about (issue 14).
TEST(CellConfig, NoOrALaxBackgroundIsAWarning) {
  cg::test::write_temp("cell_bg/robot.yaml", kRobot);
  const std::string bg = "background: {tolerance_m: 0.03, max_mismatch_fraction: 0.05}";
  for (const auto& [to, start] : std::vector<std::pair<std::string, std::string>>{
           {"background: none", "sensors: 'cam': background: none"},
           {"background: {tolerance_m: 0.2, max_mismatch_fraction: 0.05}",
            "sensors: 'cam': background tolerance above 0.1 m"},
           {"background: {tolerance_m: 0.03, max_mismatch_fraction: 0.3}",
            "sensors: 'cam': background tolerance above 0.1 m or mismatch fraction above 0.1"}}) {
    const cg::CellConfig cell =
        cg::load_cell(cg::test::write_temp("cell_bg/cell.yaml", replace_once(kCell, bg, to)));
    // Without a background its frames show no space free either (possibly_occupied).
    const bool none = to == "background: none";
    ASSERT_EQ(cell.warnings.size(), none ? 2u : 1u) << to;
    EXPECT_EQ(cell.warnings[0].rfind(start, 0), 0u) << cell.warnings[0];
    if (none) {
      EXPECT_EQ(cell.warnings[1].rfind("sensors 'cam': background: none: its frames show no "
                                       "space free",
                                       0),
                0u)
          << cell.warnings[1];
    }
  }
}

// Less safe choices the standard allows are warnings (status, check-config, serve): unlabelled
// points counted as a region that permits contact, and a measured human speed (it may go down
// to its floor, below ISO 13855's constants).
TEST(CellConfig, LessSafeChoicesAreWarnings) {
  cg::test::write_temp("cell_warn/robot.yaml", kRobot);
  std::string text = replace_once(kCell, "unlabelled_region: most_restrictive",
                                  "unlabelled_region: {height_bands: [{below_m: 1.0, region: 10}, "
                                  "{below_m: 2.0, region: 1}]}");
  text = replace_once(text, "human_speed_source: iso_13855",
                      "human_speed_source: measured\n    human_speed_tracking: {window_frames: 5, "
                      "confidence_k: 2, max_gap_s: 0.2}");
  const cg::CellConfig cell = cg::load_cell(cg::test::write_temp("cell_warn/cell.yaml", text));
  ASSERT_EQ(cell.warnings.size(), 2u);
  EXPECT_EQ(cell.warnings[0],
            "safety.unlabelled_region: unlabelled points below 1 m count as region 10 (hand), "
            "which permits contact (most_restrictive is the safe choice)");
  EXPECT_EQ(cell.warnings[1].rfind("safety.ssm.human_speed_source: measured: v_H from tracking, "
                                   "as low as 0.8 m/s",
                                   0),
            0u)
      << cell.warnings[1];
}

TEST(CellConfig, UnlabelledRegionBands) {
  cg::test::write_temp("cell_bands/robot.yaml", kRobot);
  const std::string from = "unlabelled_region: most_restrictive";
  const auto load = [&](const std::string& to) {
    std::string text = kCell;
    text.replace(text.find(from), from.size(), to);
    const auto file = cg::test::write_temp("cell_bands/cell.yaml", text);
    try {
      const cg::CellConfig cell = cg::load_cell(file);
      return std::string("ok ") + std::to_string(cell.safety.unlabelled.bands.size());
    } catch (const cg::ConfigError& e) {
      return std::string(e.what());
    }
  };
  EXPECT_EQ(load("unlabelled_region: {height_bands: [{below_m: 0.5, region: 10}, {below_m: 1.0, "
                 "region: 1}]}"),
            "ok 2");
  EXPECT_NE(load("unlabelled_region: {height_bands: [{below_m: 0.5, region: 4}]}")
                .find("height band names region 4, which body_regions does not define"),
            std::string::npos);
  EXPECT_NE(load("unlabelled_region: {height_bands: [{below_m: 0.9, region: 10}, {below_m: 0.5, "
                 "region: 1}]}")
                .find("bands must rise from band to band"),
            std::string::npos);
}

TEST(CellConfig, StoppingTableMustNotDecrease) {
  cg::test::write_temp("cell_table/robot.yaml", kRobot);
  const std::string table =
      "model: table\n      speed_m_per_s: [0.25, 0.5, 1.0]\n"
      "      stopping_time_s: [0.1, 0.2, 0.15]\n"
      "      stopping_distance_m: [0.01, 0.05, 0.2]\n";
  std::string text = replace_once(kCell, "model: constant_deceleration\n", table);
  text = replace_once(text, "      deceleration_m_per_s2: 2.5\n      delay_s: 0.02\n", "");
  const auto file = cg::test::write_temp("cell_table/cell.yaml", text);
  const std::string msg = error_of([&] { (void)cg::load_cell(file); });
  EXPECT_NE(msg.find("safety.ssm.stopping.stopping_distance_m"), std::string::npos) << msg;
  EXPECT_NE(msg.find("must not decrease with speed"), std::string::npos) << msg;
}

TEST(BundledConfig, EveryBundledFileLoads) {
  for (const char* robot : {"seed_pr", "ur5e", "panda"}) {
    EXPECT_NO_THROW((void)cg::load_robot_model(
        cg::test::source_path(std::string("config/robots/") + robot + ".yaml")))
        << robot;
  }
  const cg::CellConfig cell = cg::load_cell(cg::test::source_path("config/cells/default.yaml"));
  EXPECT_EQ(cell.robot.name, "ur5e");
  // The bundled body-region table is the one of ../shared/reference/iso_ts_15066.md.
  ASSERT_EQ(cell.safety.body_regions.size(), 12u);
  const cg::BodyRegion& hand = cell.safety.body_regions[9];
  EXPECT_EQ(hand.id, 10);
  EXPECT_DOUBLE_EQ(hand.quasi_static_force_n, 140.0);
  EXPECT_DOUBLE_EQ(*hand.transient_force_n, 280.0);
  EXPECT_DOUBLE_EQ(hand.effective_mass_kg, 0.6);
  EXPECT_DOUBLE_EQ(hand.spring_constant_n_per_m, 75e3);
  EXPECT_FALSE(cell.safety.body_regions[0].transient_force_n.has_value());
  EXPECT_FALSE(cell.safety.body_regions[1].transient_force_n.has_value());
  // Every bundled cell meets the standard's numbers: none names a deviation.
  for (const char* name : {"default", "collaborative", "hand_guiding", "tracking"}) {
    const cg::CellConfig c =
        cg::load_cell(cg::test::source_path(std::string("config/cells/") + name + ".yaml"));
    EXPECT_TRUE(c.safety.deviations.empty()) << name;
  }
}

TEST(HandGuidingConfig, EachBadFieldIsNamed) {
  // The bundled hand-guiding cell with its relative paths made absolute, one line broken.
  std::string base = cg::test::read_text(cg::test::source_path("config/cells/hand_guiding.yaml"));
  base = replace_once(base, "model: ../robots/panda.yaml",
                      "model: " + cg::test::source_path("config/robots/panda.yaml").string());
  base = replace_once(base, "config: ../cyclonedds.xml",
                      "config: " + cg::test::source_path("config/cyclonedds.xml").string());
  const Case cases[] = {
      {"faster than ISO 10218-1 reduced speed", "max_linear_speed_m_per_s: 0.25",
       "max_linear_speed_m_per_s: 0.3",
       "hand_guiding.max_linear_speed_m_per_s: '0.3': must be in (0, 0.25]"},
      {"unknown axis", "axes: [x, y, z, rx, ry, rz]", "axes: [x, y, q]",
       "hand_guiding.admittance.axes: a list: 'q' is not one of x, y, z, rx, ry, rz"},
      {"axis twice", "axes: [x, y, z, rx, ry, rz]", "axes: [x, y, x]",
       "hand_guiding.admittance.axes: a list: 'x' is listed twice"},
      {"no damping", "damping_n_s_per_m: 100.0", "damping_n_s_per_m: 0",
       "hand_guiding.admittance.translation.damping_n_s_per_m: '0': must be > 0"},
      {"negative tool mass", "mass_kg: 0.9", "mass_kg: -0.9",
       "hand_guiding.tool.mass_kg: '-0.9': must be >= 0"},
      {"filter above Nyquist", "low_pass_cutoff_hz: 20", "low_pass_cutoff_hz: 300",
       "hand_guiding.low_pass_cutoff_hz: '300': must be in [0, 250]"},
      {"missing wrench timeout", "timeouts: {enable_s: 0.1, wrench_s: 0.02}",
       "timeouts: {enable_s: 0.1, wrench: 0.02}",
       "hand_guiding.timeouts.wrench_s: required key is missing"},
  };
  for (const Case& c : cases) {
    const std::string dir = "guiding_bad_" + std::to_string(&c - cases);
    expect_error(c, base, dir + "/cell.yaml", [](const auto& f) { (void)cg::load_cell(f); });
  }
}

TEST(HandGuidingConfig, NeedsASixJointRobot) {
  cg::test::write_temp("guiding_2dof/robot.yaml", kRobot);
  std::string guiding =
      cg::test::read_text(cg::test::source_path("config/cells/hand_guiding.yaml"));
  guiding = guiding.substr(guiding.find("hand_guiding:\n"));
  guiding = guiding.substr(0, guiding.find("dds:\n"));
  const auto file = cg::test::write_temp("guiding_2dof/cell.yaml", std::string(kCell) + guiding);
  EXPECT_NE(error_of([&] {
              (void)cg::load_cell(file);
            }).find("hand_guiding: a mapping: needs a robot with at least 6 joints"),
            std::string::npos)
      << error_of([&] { (void)cg::load_cell(file); });
}

TEST(CellConfig, PressureLimitAndContactAreaInSi) {
  cg::test::write_temp("cell_pressure/robot.yaml", kRobot);
  std::string text = replace_once(kCell, "pfl_robot_mass: reflected",
                                  "pfl_robot_mass: reflected\n  tool_contact_area_cm2: 1.5");
  text = replace_once(text, "transient_force_n: 280,",
                      "transient_force_n: 280, transient_pressure_n_per_cm2: 190,");
  const auto file = cg::test::write_temp("cell_pressure/cell.yaml", text);
  const cg::CellConfig cell = cg::load_cell(file);
  ASSERT_TRUE(cell.safety.tool_contact_area_m2.has_value());
  EXPECT_DOUBLE_EQ(*cell.safety.tool_contact_area_m2, 1.5e-4);
  const cg::BodyRegion& hand = cell.safety.body_regions.at(1);
  ASSERT_TRUE(hand.transient_pressure_n_per_m2.has_value());
  EXPECT_DOUBLE_EQ(*hand.transient_pressure_n_per_m2, 190e4);
  EXPECT_FALSE(cell.safety.body_regions.at(0).transient_pressure_n_per_m2.has_value());
}
