// Scenario files: every bundled one loads; bad ones get file, line, key and exit code 2; the
// JSON summary of a run carries the documented fields.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "scenario/scenario.hpp"
#include "support/test_support.hpp"

namespace cg = cobot_guard;

namespace {

std::string valid(const std::string& cell) {
  return "name: t\ncell: " + cell +
         "\nduration_s: 1.0\nseed: 1\nrobot:\n  trajectory:\n"
         "    - {t_s: 0.0, q: [0, -1.2, 1.5, -1.9, -1.57, 0]}\n"
         "    - {t_s: 1.0, q: [0.5, -1.2, 1.5, -1.9, -1.57, 0]}\n"
         "humans:\n  - id: a\n    height_m: 1.7\n    keyframes:\n"
         "      - {t_s: 0.0, xy_m: [-2, 0], yaw_deg: 0}\n"
         "faults:\n  - {t_s: 0.5, kind: drop_points, duration_s: 0.1}\n"
         "expect:\n  - {kind: no_contact}\n";
}

}  // namespace

TEST(Scenario, BundledFilesLoadEachNamedAfterItsFile) {
  // Every bundled scenario loads, and its name is its file's (reports and timelines name a
  // scenario by it: two files of one name would be mixed up).
  std::size_t count = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(cg::test::source_path("scenarios"))) {
    if (entry.path().extension() != ".yaml")
      continue;
    ++count;
    cg::Scenario sc;
    ASSERT_NO_THROW(sc = cg::load_scenario(entry.path())) << entry.path();
    EXPECT_EQ(sc.name, entry.path().stem().string()) << entry.path();
  }
  EXPECT_GE(count, 20u);
}

TEST(Scenario, BadFieldsAreNamedWithLineAndExitTwo) {
  const std::string cell = cg::test::source_path("config/cells/default.yaml").string();
  struct Case {
    const char* name;
    const char* from;
    const char* to;
    const char* expected;
  };
  const Case cases[] = {
      {"unknown key", "seed: 1", "seeed: 1", "seed: required key is missing"},
      {"q beyond a limit", "[0.5, -1.2, 1.5", "[0.5, -1.2, 3.5",
       "robot.trajectory[1].q: a list: joint elbow_joint value 3.500000 is outside its limits"},
      {"time going back", "{t_s: 1.0, q: [0.5", "{t_s: 0.0, q: [0.5",
       "robot.trajectory: a list: t_s must increase strictly"},
      {"unknown fault", "kind: drop_points", "kind: drop_everything",
       "faults[0].kind: "
       "'drop_everything': unknown fault kind"},
      {"unknown expectation", "kind: no_contact", "kind: be_safe",
       "expect[0].kind: 'be_safe': unknown expectation kind"},
      {"open loop", "humans:", "  loop: true\nhumans:",
       "robot.loop: 'true': a looped trajectory must end where it starts"},
      {"short position", "xy_m: [-2, 0]", "xy_m: [-2]",
       "humans[0].keyframes[0].xy_m: a list: expected a list of 2 numbers"},
      {"too tall", "height_m: 1.7", "height_m: 3.0",
       "humans[0].height_m: '3.0': must be in [1, 2.2]"},
      {"hidden from no sensor", "kind: no_contact",
       "kind: hidden_from, sensor: side, human: a, from_s: 0, to_s: 1",
       "expect[0].sensor: 'side': names no sensor of the cell: 'side'"},
      {"seen by nobody", "kind: no_contact",
       "kind: seen_by, sensor: overhead, human: b, from_s: 0, to_s: 1, pixels: 5",
       "expect[0].human: 'b': no human with this id: 'b'"},
      {"seen by, no pixels", "kind: no_contact",
       "kind: seen_by, sensor: overhead, human: a, from_s: 0, to_s: 1",
       "expect[0].pixels: required key is missing"},
      {"an object kept clear that is not there", "kind: no_contact",
       "kind: object_kept_clear, object: cart", "expect[0].object: 'cart': no object with this id"},
      {"an object without a size", "faults:",
       "objects:\n  - id: cart\n    keyframes:\n      - {t_s: 0.0, xy_m: [1, 1]}\nfaults:",
       "objects[0].size_m: required key is missing"},
      {"an object on a heading", "faults:",
       "objects:\n  - id: cart\n    size_m: [0.5, 0.5, 1]\n    keyframes:\n"
       "      - {t_s: 0.0, xy_m: [1, 1], yaw_deg: 0}\nfaults:",
       "objects[0].keyframes[0].yaw_deg: unknown key"},
      {"resets out of order",
       "faults:", "resets: [0.5, 0.2]\nfaults:", "resets: a list: the times must increase"},
      {"a reset after the end", "faults:", "resets: [99]\nfaults:", "resets"},
      {"mode never, no such mode", "kind: no_contact",
       "kind: mode_never, mode: asleep, from_s: 0, to_s: 1",
       "expect[0].mode: 'asleep': unknown mode"},
  };
  for (const Case& c : cases) {
    std::string text = valid(cell);
    text.replace(text.find(c.from), std::string(c.from).size(), c.to);
    const auto file = cg::test::write_temp("bad_scenario.yaml", text);
    std::string msg;
    try {
      (void)cg::load_scenario(file);
    } catch (const cg::ConfigError& e) {
      msg = e.what();
    }
    EXPECT_EQ(msg.rfind(file.string() + ":", 0), 0u) << c.name << ": " << msg;
    EXPECT_NE(msg.find(c.expected), std::string::npos) << c.name << ": " << msg;
    const auto r = cg::test::run_command({cg::test::binary_path().string(), "run", file.string()});
    EXPECT_EQ(r.exit_code, 2) << c.name;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << c.name << ": " << r.err;
  }
  // stops_when_too_close holds only under pure SSM: PFL allows contact at a limited speed.
  std::string pfl = valid(cg::test::source_path("config/cells/collaborative.yaml").string());
  pfl.replace(pfl.find("kind: no_contact"), 16, "kind: stops_when_too_close");
  std::string msg;
  try {
    (void)cg::load_scenario(cg::test::write_temp("pfl_scenario.yaml", pfl));
  } catch (const cg::ConfigError& e) {
    msg = e.what();
  }
  EXPECT_NE(
      msg.find("expect[0].kind: 'stops_when_too_close': needs a cell with collaboration: ssm"),
      std::string::npos)
      << msg;
}

TEST(Scenario, RunJsonSummaryHasTheDocumentedFields) {
  const std::string cell = cg::test::source_path("config/cells/default.yaml").string();
  const auto file = cg::test::write_temp("short_scenario.yaml", valid(cell));
  const auto r = cg::test::run_command(
      {cg::test::binary_path().string(), "run", file.string(), "--json", "--domain", "149"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key :
       {"scenario", "passed", "min_true_separation_m", "min_speed_scaling", "mean_speed_scaling",
        "time_stopped_s", "task_time_s", "nominal_task_time_s", "contacts", "expectations",
        "max_cycle_latency_ms"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["scenario"], "t");
  EXPECT_TRUE(j["passed"].get<bool>());
  EXPECT_DOUBLE_EQ(j["nominal_task_time_s"].get<double>(), 1.0);
  ASSERT_EQ(j["expectations"].size(), 1u);
  EXPECT_EQ(j["expectations"][0]["kind"], "no_contact");
}

TEST(Scenario, RunWritesTheHtmlReport) {
  const std::string cell = cg::test::source_path("config/cells/default.yaml").string();
  const auto file = cg::test::write_temp("report_scenario.yaml", valid(cell));
  const auto html = cg::test::write_temp("report.html", "");
  const auto r = cg::test::run_command({cg::test::binary_path().string(), "run", file.string(),
                                        "--report", html.string(), "--domain", "145"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::string text = cg::test::read_text(html);
  const auto count = [&](const std::string& needle) {
    std::size_t n = 0;
    for (std::size_t at = text.find(needle); at != std::string::npos;
         at = text.find(needle, at + 1)) {
      ++n;
    }
    return n;
  };
  EXPECT_EQ(count("<svg"), 3u);  // distance plot, scale plot, top view
  EXPECT_GE(count("<polyline"), 4u);
  EXPECT_EQ(count("<h2>t "), 1u);
  EXPECT_NE(text.find("<td>no_contact</td>"), std::string::npos);
  EXPECT_EQ(text.find("<script"), std::string::npos);  // self-contained, nothing runs
}

// ISO/TS 15066 combined with PFL lets close collaboration go on where SSM stops (issue: "the
// task goes faster than under pure SSM"): a hand held in the path keeps the robot stopped under
// SSM (S_p from the hand) for the whole run; under SSM with PFL the arm may come up to the hand
// (its contact speed is above the sweep's; a touch would stop it, pfl_hand_pinned.yaml) and
// works on once the hand is lowered. Neither touches anybody while moving.
TEST(Scenario, PflKeepsTheRobotWorkingWhereSsmStops) {
  const auto run = [](const char* name, int domain) {
    const auto r = cg::test::run_command(
        {cg::test::binary_path().string(), "run",
         cg::test::source_path(std::string("scenarios/") + name + ".yaml").string(), "--json",
         "--domain", std::to_string(domain)});
    EXPECT_EQ(r.exit_code, 0) << name << r.err;
    return nlohmann::json::parse(r.out);
  };
  const auto pfl = run("pfl_hand_reach", 147);
  const auto ssm = run("ssm_hand_reach", 148);
  EXPECT_EQ(ssm["mean_speed_scaling"].get<double>(), 0.0);  // stopped for the whole run
  // Slowly (the head, about 0.45 m away, leaves D less the law's reaction lag just above S_p at
  // standstill: pfl_hand_reach.yaml), but moving.
  EXPECT_GT(pfl["mean_speed_scaling"].get<double>(), 0.0);
  // Closer to the hand than SSM's S_p lets it, and never touching it while moving.
  EXPECT_LT(pfl["min_true_separation_m"].get<double>(), ssm["min_true_separation_m"].get<double>());
  for (const auto& c : pfl["contacts"])
    EXPECT_LE(c["robot_speed_m_per_s"].get<double>(), 0.0);
}

/// A run's JSON summary without the one wall-clock figure (the cycle's measured duration).
nlohmann::json summary_without_latency(const std::string& out) {
  nlohmann::json j = nlohmann::json::parse(out);
  j.erase("max_cycle_latency_ms");
  j.erase("file");
  return j;
}

// Lockstep: simulated time on /clock and an answer awaited for every input, so two runs give
// the same timeline sample for sample, although the machine (two cores, the other ctest job
// running) never times them alike.
TEST(Scenario, LockstepRunsAreIdentical) {
  const std::string scenario = cg::test::source_path("scenarios/two_people.yaml").string();
  std::string timelines[2];
  for (int i = 0; i < 2; ++i) {
    const auto csv = cg::test::write_temp("lockstep_" + std::to_string(i) + ".csv", "");
    const auto r = cg::test::run_command({cg::test::binary_path().string(), "run", scenario,
                                          "--timeline", csv.string(), "--domain", "144"});
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    timelines[i] = cg::test::read_text(csv);
  }
  EXPECT_GT(std::count(timelines[0].begin(), timelines[0].end(), '\n'), 2000);  // 5 s at 500 Hz
  EXPECT_TRUE(timelines[0] == timelines[1]) << "lockstep runs differ";
}

// replay sends the operator's resets to the serve it drives: a latched fault after a camera
// dropout ends with the reset as it does in one process (replay never sent them: the monitor
// counted as not running when it ran in another process, and the fault stayed latched).
TEST(Scenario, ReplaySendsTheOperatorsResets) {
  const std::string scenario = cg::test::source_path("scenarios/reset_after_dropout.yaml").string();
  const auto in_process = cg::test::run_command(
      {cg::test::binary_path().string(), "run", scenario, "--json", "--domain", "147"});
  ASSERT_EQ(in_process.exit_code, 0) << in_process.out << in_process.err;
  cg::test::ChildProcess serve(
      {cg::test::binary_path().string(), "serve", "--no-audit-log", "--sim-time", "--config",
       cg::test::source_path("config/cells/default.yaml").string(), "--domain", "147"},
      ::testing::TempDir() + "replay_reset_serve.log");
  const auto r = cg::test::run_command(
      {cg::test::binary_path().string(), "replay", scenario, "--json", "--domain", "147"});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(summary_without_latency(r.out), summary_without_latency(in_process.out));
  EXPECT_EQ(serve.terminate(), 0);
}

// replay: the simulated cell against a separately running serve (another process). In lockstep
// (serve --sim-time) it gives exactly what `run` gives in one process; against a live serve it
// needs --realtime and says so otherwise.
TEST(Scenario, ReplayAgainstARunningServe) {
  const std::string scenario = cg::test::source_path("scenarios/standing_still.yaml").string();
  const auto in_process = cg::test::run_command(
      {cg::test::binary_path().string(), "run", scenario, "--json", "--domain", "143"});
  ASSERT_EQ(in_process.exit_code, 0) << in_process.err;
  {
    cg::test::ChildProcess serve(
        {cg::test::binary_path().string(), "serve", "--no-audit-log", "--sim-time", "--config",
         cg::test::source_path("config/cells/default.yaml").string(), "--domain", "146"},
        ::testing::TempDir() + "replay_sim_serve.log");
    const auto r = cg::test::run_command(
        {cg::test::binary_path().string(), "replay", scenario, "--json", "--domain", "146"});
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    EXPECT_EQ(summary_without_latency(r.out), summary_without_latency(in_process.out));
    EXPECT_EQ(serve.terminate(), 0);
  }
  // The live serve with the input timeouts widened (0.5 s, 1 s), so that a replay stalled for a
  // moment on a loaded machine does not latch a fault for the rest of the run.
  const auto live_cell = cg::test::edited_cell("default.yaml", "replay_live",
                                               {{"joint_state_s: 0.05", "joint_state_s: 0.5"},
                                                {"human_points_s: 0.15", "human_points_s: 1.0"}});
  cg::test::ChildProcess serve({cg::test::binary_path().string(), "serve", "--no-audit-log",
                                "--config", live_cell.string(), "--domain", "146"},
                               ::testing::TempDir() + "replay_serve.log");
  const auto live = cg::test::run_command(
      {cg::test::binary_path().string(), "replay", scenario, "--domain", "146"});
  EXPECT_EQ(live.exit_code, 2);
  EXPECT_NE(live.err.find("serve --sim-time"), std::string::npos) << live.err;
  // In real time the timings depend on the machine's load (a stalled monitor is a stale one,
  // and stops the robot, rightly), so not every expectation of a scenario holds exactly; what
  // must hold is safety: arm_reach's hand reaching into the sweep is never touched, and the
  // live monitor answered and let the robot move some of the time.
  const auto r = cg::test::run_command({cg::test::binary_path().string(), "replay",
                                        cg::test::source_path("scenarios/arm_reach.yaml").string(),
                                        "--json", "--realtime", "--domain", "146"});
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.out << r.err;
  const nlohmann::json live_summary = nlohmann::json::parse(r.out);
  EXPECT_GT(live_summary["mean_speed_scaling"].get<double>(), 0.0) << r.out;
  EXPECT_EQ(live_summary["contacts"].size(), 0u) << r.out;
  bool no_contact_checked = false;
  for (const auto& x : live_summary["expectations"]) {
    if (x["kind"] == "no_contact") {
      no_contact_checked = true;
      EXPECT_TRUE(x["passed"].get<bool>()) << x.dump();
    }
  }
  EXPECT_TRUE(no_contact_checked);
  EXPECT_EQ(serve.terminate(), 0);
  // A monitor that replay did not start cannot be killed by it.
  const auto killed = cg::test::run_command(
      {cg::test::binary_path().string(), "replay",
       cg::test::source_path("scenarios/monitor_killed.yaml").string(), "--domain", "146"});
  EXPECT_EQ(killed.exit_code, 2);
  EXPECT_NE(killed.err.find("kill_monitor needs `cobot-guard run`"), std::string::npos)
      << killed.err;
}

namespace {
struct Verdict {
  bool passed = false;
  double measured = 0.0;
};
/// demo.yaml replayed against `serve --sim-time` on the default cell with `edits`: each
/// expectation's verdict, by kind. The replay must exit with `exit_code` (1: it fails).
std::map<std::string, Verdict> demo_against(const std::string& name,
                                            std::vector<std::pair<std::string, std::string>> edits,
                                            int domain, int exit_code = 1) {
  const auto cell = cg::test::edited_cell("default.yaml", name, std::move(edits));
  cg::test::ChildProcess serve(
      {cg::test::binary_path().string(), "serve", "--no-audit-log", "--sim-time", "--config",
       cell.string(), "--domain", std::to_string(domain)},
      ::testing::TempDir() + name + "_serve.log");
  const auto r = cg::test::run_command({cg::test::binary_path().string(), "replay",
                                        cg::test::source_path("scenarios/demo.yaml").string(),
                                        "--json", "--domain", std::to_string(domain)});
  EXPECT_EQ(r.exit_code, exit_code) << r.out << r.err;
  std::map<std::string, Verdict> out;
  if (r.exit_code == 0 || r.exit_code == 1) {
    const nlohmann::json summary = nlohmann::json::parse(r.out);
    for (const auto& x : summary["expectations"])
      out[x["kind"].get<std::string>()] = {x["passed"].get<bool>(), x["measured"].get<double>()};
  }
  EXPECT_EQ(serve.terminate(), 0);
  return out;
}
}  // namespace

// stops_when_too_close and separation_kept can fail: replayed against a monitor whose cell
// assumes people 8 to 10 times slower (0.2 m/s, named as deviations from ISO 13855, which the
// cell must do since issue 13 item 15) and no sensing margin, demo's arm keeps moving with the
// walker closer than the bound the scenario's own (correct) cell gives, 0.15 m =
// 2.0 m/s x (0.05 + 0.02) s + 0.01 m, for far longer than the grace (a frame, the camera's
// latency and a step), and comes closer than the simulated robot's true stop needs (by more
// than 0.2 m beyond Z_d, where the correct monitor keeps 0.07 m to spare). The lax monitor
// commits no moving contact here, so no_moving_contact alone would not see it; nor does the
// check at the measured speed, which takes v_H from the same cell.
TEST(Scenario, StopsWhenTooCloseAndSeparationKeptFailAgainstALaxMonitor) {
  auto v = demo_against(
      "lax_ssm",
      {{"human_speed_m_per_s: 1.6 ", "human_speed_m_per_s: 0.2 "},
       {"human_speed_close_m_per_s: 2.0", "human_speed_close_m_per_s: 0.2"},
       {"human_uncertainty_m: 0.04", "human_uncertainty_m: 0.0"},
       {"  body_regions:\n",
        "  deviations:\n    - {parameter: ssm.human_speed_m_per_s, reason: 'a lax monitor'}\n"
        "    - {parameter: ssm.human_speed_close_m_per_s, reason: 'a lax monitor'}\n"
        "  body_regions:\n"}},
      147);
  ASSERT_EQ(v.count("stops_when_too_close"), 1u);
  EXPECT_FALSE(v["stops_when_too_close"].passed);
  // Beyond the grace (0.065 s), though less than before: the plant arrives at rest on its
  // turning waypoints (issue 13 item 3), the lax law too adds the reaction lag of a new scale,
  // and its check at the measured speed, a stop decided now without grace, stops the arm
  // sooner (0.094 s; 0.38 s with the grace, 0.5 s and more with the instant reversal).
  EXPECT_GT(v["stops_when_too_close"].measured, 0.065);
  ASSERT_EQ(v.count("separation_kept"), 1u);
  EXPECT_FALSE(v["separation_kept"].passed);
  EXPECT_GT(v["separation_kept"].measured, 0.2);
  EXPECT_TRUE(v["no_moving_contact"].passed);
}

// Issue 13 item 4 in the closed loop: a monitor whose cell claims a robot that reacts in 1 ms
// and starts braking at once (no stopping delay), with no sensing allowance, let the scenario's
// simulated robot (10 ms controller delay, braking within its joint limits) come closer to the
// walker than its true stop needs: separation_kept failed by 0.04 m beyond Z_d (0.06 m before
// the camera's latency was read from the frames' stamps). The check at the measured speed sees
// a robot slower to follow the scale than the cell claims and stops it: every expectation of
// demo now holds against that monitor.
TEST(Scenario, AMonitorThatAssumesAnInstantReactionIsCaughtAtTheMeasuredSpeed) {
  auto v = demo_against("instant_stop",
                        {{"delay_s: 0.02", "delay_s: 0.0"},
                         {"reaction_time_s: 0.05 ", "reaction_time_s: 0.001"},
                         {"human_uncertainty_m: 0.04", "human_uncertainty_m: 0.0"}},
                        129, /*exit_code=*/0);
  ASSERT_EQ(v.count("separation_kept"), 1u);
  EXPECT_TRUE(v["separation_kept"].passed);
  EXPECT_TRUE(v["stops_when_too_close"].passed);
  EXPECT_TRUE(v["no_moving_contact"].passed);
}

namespace {
/// The fields of one CSV line (the timeline's: no quoting), an empty last one included.
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream l(line);
  for (std::string c; std::getline(l, c, ',');)
    out.push_back(c);
  if (!line.empty() && line.back() == ',')
    out.emplace_back();
  return out;
}
/// Column `name` of a timeline CSV written by `run --timeline`, as text.
std::vector<std::string> timeline_text(const std::filesystem::path& csv, const std::string& name) {
  std::istringstream lines(cg::test::read_text(csv));
  std::string header;
  std::getline(lines, header);
  const std::vector<std::string> names = csv_fields(header);
  const auto column =
      static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
  EXPECT_LT(column, names.size()) << "no column " << name;
  std::vector<std::string> out;
  for (std::string line; std::getline(lines, line);) {
    const std::vector<std::string> cells = csv_fields(line);
    EXPECT_EQ(cells.size(), names.size()) << line;
    out.push_back(column < cells.size() ? cells[column] : std::string());
  }
  return out;
}
/// The same, as numbers (NaN kept).
std::vector<double> timeline_column(const std::filesystem::path& csv, const std::string& name) {
  std::vector<double> out;
  for (const std::string& cell : timeline_text(csv, name))
    out.push_back(std::strtod(cell.c_str(), nullptr));
  return out;
}
}  // namespace

// Measured human speed (ISO/TS 15066 5.5.4 allows it): a slow walker who stops outside the sweep
// costs less speed than under the ISO 13855 constants, with the same safety; a runner at
// 2.2 m/s, faster than the constant assumes, is measured at least that fast while running.
TEST(Scenario, MeasuredHumanSpeedIsFasterForSlowWalkersAndCoversARunner) {
  const auto run = [](const char* name, int domain) {
    const auto csv = cg::test::write_temp(std::string(name) + ".csv", "");
    const auto r = cg::test::run_command(
        {cg::test::binary_path().string(), "run",
         cg::test::source_path(std::string("scenarios/") + name + ".yaml").string(), "--json",
         "--timeline", csv.string(), "--domain", std::to_string(domain)});
    EXPECT_EQ(r.exit_code, 0) << name << r.out << r.err;
    return std::make_pair(nlohmann::json::parse(r.out), csv);
  };
  const auto [iso, iso_csv] = run("slow_approach_iso", 142);
  const auto [measured, measured_csv] = run("slow_approach_measured", 141);
  EXPECT_GT(measured["mean_speed_scaling"].get<double>(),
            iso["mean_speed_scaling"].get<double>() + 0.2);
  EXPECT_TRUE(iso["contacts"].empty());
  EXPECT_TRUE(measured["contacts"].empty());
  // While the slow walker stands (3.5 s on), the measured v_H is the floor, 0.8 m/s.
  const std::vector<double> t = timeline_column(measured_csv, "t_s");
  const std::vector<double> vh = timeline_column(measured_csv, "human_speed_m_per_s");
  double standing_max = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] > 3.8 && std::isfinite(vh[i]))
      standing_max = std::max(standing_max, vh[i]);
  }
  EXPECT_NEAR(standing_max, 0.8, 1e-9);
  const auto [runner, runner_csv] = run("fast_approach_measured", 140);
  const std::vector<double> rt = timeline_column(runner_csv, "t_s");
  const std::vector<double> rv = timeline_column(runner_csv, "human_speed_m_per_s");
  double running_min = 10.0;
  for (std::size_t i = 0; i < rt.size(); ++i) {
    if (rt[i] > 1.2 && rt[i] < 1.6)  // running at 2.2 m/s from 1.0 s to 1.75 s
      running_min = std::min(running_min, rv[i]);
  }
  EXPECT_GE(running_min, 2.0) << "the measured v_H fell under the runner's speed";
}

// Speed and separation against a fixed-distance rule (the issue's "walk-by keeps the robot faster
// than a fixed-distance rule would"). The fixed rule stops the robot whenever anyone is closer
// than the worst-case S_p of the default cell: the robot's tool speed limit 2.0 m/s towards the
// person, v_H = 1.6 m/s, T_r = 0.05 s, T_s = 0.02 + 2.0 / 2.5 = 0.82 s:
// S = 1.6 (0.05 + 0.82) + 2.0 * 0.05 + (2.0 * 0.02 + 2.0 * 0.8 / 2) + 0.04 + 0.01 = 2.382 m.
// Applied along the same run (the true separation at each step), it would leave the robot
// stopped for much of the walk-by that SSM drives at full speed.
TEST(Scenario, WalkByIsFasterThanAFixedDistanceRule) {
  const auto csv = cg::test::write_temp("walk_by.csv", "");
  const auto r = cg::test::run_command({cg::test::binary_path().string(), "run",
                                        cg::test::source_path("scenarios/walk_by.yaml").string(),
                                        "--timeline", csv.string(), "--domain", "139"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const double fixed_distance = 1.6 * (0.05 + 0.82) + 2.0 * 0.05 + (2.0 * 0.02 + 0.8) + 0.05;
  ASSERT_NEAR(fixed_distance, 2.382, 1e-12);
  const std::vector<double> t = timeline_column(csv, "t_s");
  const std::vector<double> sep = timeline_column(csv, "true_separation_m");
  const std::vector<double> scale = timeline_column(csv, "speed_scaling");
  double ssm = 0.0, fixed = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < 1.2)  // the start-up hold and the scale's ramp to full (2 per second)
      continue;
    ssm += scale[i];
    fixed += sep[i] >= fixed_distance ? 1.0 : 0.0;
    ++count;
  }
  ASSERT_GT(count, 1800u);  // 3.8 s at 500 Hz
  ssm /= static_cast<double>(count);
  fixed /= static_cast<double>(count);
  EXPECT_DOUBLE_EQ(ssm, 1.0);
  EXPECT_LT(fixed, 0.5) << "the fixed rule would have kept the robot going: a weak comparison";
  // The timeline's closest pair (robot base frame B, the base 0.8 m up on the table): the two
  // points are D apart, and the human's lies on the walker (1.75 m tall: from the floor, 0.8 m
  // below B's origin, to 0.95 m above it, within its voxel's 0.04 m).
  const std::vector<double> d = timeline_column(csv, "measured_distance_m");
  std::array<std::vector<double>, 6> p;
  const char* names[6] = {"closest_robot_x_m", "closest_robot_y_m", "closest_robot_z_m",
                          "closest_human_x_m", "closest_human_y_m", "closest_human_z_m"};
  for (std::size_t a = 0; a < 6; ++a)
    p[a] = timeline_column(csv, names[a]);
  std::size_t pairs = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(d[i]) || !std::isfinite(p[3][i]))
      continue;
    const Eigen::Vector3d rp(p[0][i], p[1][i], p[2][i]), h(p[3][i], p[4][i], p[5][i]);
    EXPECT_NEAR((rp - h).norm(), d[i], 1e-6) << "at t = " << t[i];
    EXPECT_GE(h.z(), -0.8 - 0.04);
    EXPECT_LE(h.z(), 0.95 + 0.04);
    ++pairs;
  }
  EXPECT_GT(pairs, 1000u);
  const std::vector<std::string> link = timeline_text(csv, "limiting_link");
  EXPECT_TRUE(
      std::any_of(link.begin(), link.end(), [](const std::string& l) { return !l.empty(); }));
}

// The simulated robot's /joint_states carry efforts from the model's dynamics (Newton-Euler in
// the runner): at rest before guiding starts they equal g(q), which `model` computes from the
// link Jacobians (seed Ex.1.2), an independent formulation.
TEST(Scenario, SimulatedJointStatesCarryDynamicEfforts) {
  cg::test::ChildProcess run({cg::test::binary_path().string(), "run",
                              cg::test::source_path("scenarios/hand_guiding_push.yaml").string(),
                              "--realtime", "--domain", "138"},
                             ::testing::TempDir() + "effort_run.log");
  const auto echo =
      cg::test::run_command({cg::test::binary_path().string(), "echo", "/joint_states", "--count",
                             "1", "--timeout", "10", "--domain", "138"});
  ASSERT_EQ(echo.exit_code, 0) << echo.err;
  const auto js = nlohmann::json::parse(echo.out);
  std::string q;
  for (const auto& v : js["position"])
    q += (q.empty() ? "" : ",") + std::to_string(v.get<double>());
  const auto model =
      cg::test::run_command({cg::test::binary_path().string(), "model",
                             cg::test::source_path("config/robots/panda.yaml").string(), "--q", q});
  ASSERT_EQ(model.exit_code, 0) << model.err;
  const auto g = nlohmann::json::parse(model.out)["gravity_torques"];
  ASSERT_EQ(js["effort"].size(), 7u);
  for (std::size_t i = 0; i < 7; ++i) {
    EXPECT_DOUBLE_EQ(js["velocity"][i].get<double>(), 0.0);
    EXPECT_NEAR(js["effort"][i].get<double>(), g[i].get<double>(), 1e-6) << "joint " << i + 1;
  }
  EXPECT_GT(std::abs(js["effort"][1].get<double>()), 1.0);  // gravity loads the shoulder
}

/// Reversals of direction of a series, each counted once the series has moved back by more than
/// `h` from its last extreme (a zigzag with hysteresis): slow rises and sudden falls both count.
int zigzag_reversals(const std::vector<double>& x, double h) {
  if (x.empty())
    return 0;
  int reversals = 0, dir = 0;
  double ext = x[0];
  for (const double v : x) {
    if (dir == 0) {
      if (std::abs(v - ext) > h) {
        dir = v > ext ? 1 : -1;
        ext = v;
      }
    } else if ((v - ext) * dir > 0) {
      ext = v;  // further the same way
    } else if (std::abs(v - ext) > h) {
      ++reversals;
      dir = -dir;
      ext = v;
    }
  }
  return reversals;
}

TEST(Scenario, ZigzagCountsSlowRisesAndSuddenFalls) {
  // 0 -> 0.3 by 0.004 steps, a drop to 0.1, a slow rise to 0.3 again: two reversals.
  std::vector<double> x;
  for (double v = 0.0; v < 0.3; v += 0.004)
    x.push_back(v);
  x.push_back(0.1);
  for (double v = 0.1; v < 0.3; v += 0.004)
    x.push_back(v);
  EXPECT_EQ(zigzag_reversals(x, 0.05), 2);
  EXPECT_EQ(zigzag_reversals({0.5, 0.52, 0.49, 0.51, 0.5}, 0.05), 0);  // within the hysteresis
}

// The scale does not oscillate in closed loop with the simulated robot (rate-limited, path
// scaled): in pfl_hand_reach.yaml, once the hand is lowered, the arm works on past the
// reacher's head, slowed where the head's separation binds. The camera's frames come at 30 Hz
// and the law takes the map's age into S_p ((v_H + v_R) x up to 33 ms, about 0.04 m here), so
// the scale has a forced sawtooth at the frame rate (about +-0.05 around 0.4 here); sampled
// once per frame period, at one phase, that ripple drops out and what is left is the scale's
// response to the geometry: within each stretch of reduced speed it falls while the arm closes
// in and rises while it leaves, one turn at most, never a turn back and forth beyond 0.1 (a
// limit cycle of the loop). With the rise limit of the published scale raised to 1000 per
// second (checked by hand) this test counts reversals.
// The loop is judged with one camera (the cell's second left out): with two, the fused map's
// nearest voxel is the nearer of two noisy views, which moves by up to a voxel from frame to
// frame (a ripple of about +-0.07 at 0.4, perception's, not the loop's).
TEST(Scenario, ScaleDoesNotOscillateWhileTheArmCreepsIn) {
  const auto csv = cg::test::write_temp("creep.csv", "");
  const std::filesystem::path one =
      cg::test::one_camera_cell("collaborative_tracking.yaml", "creep_one_camera");
  std::string text = cg::test::read_text(cg::test::source_path("scenarios/pfl_hand_reach.yaml"));
  const std::string from = "cell: ../config/cells/collaborative_tracking.yaml";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "cell: " + one.string());
  const auto scenario = cg::test::write_temp("creep_one_camera/pfl_hand_reach.yaml", text);
  const auto r = cg::test::run_command({cg::test::binary_path().string(), "run", scenario.string(),
                                        "--timeline", csv.string(), "--domain", "136"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const cg::CellConfig cell = cg::load_scenario(scenario).cell;
  const double frame_s = 1.0 / cell.sensors.at(0).rate_hz;
  const std::vector<double> t = timeline_column(csv, "t_s");
  const std::vector<double> scale = timeline_column(csv, "speed_scaling");
  const std::vector<std::string> mode = timeline_text(csv, "mode");
  // From 3.5 s (the hand down, the resume hold over): the first sample of each frame period,
  // in stretches of reduced speed.
  std::vector<std::vector<double>> stretches(1);
  long period = -1;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const long k = static_cast<long>(std::floor(t[i] / frame_s));
    if (t[i] < 3.5 || k == period)
      continue;
    period = k;
    if (mode[i] == "reduced")
      stretches.back().push_back(scale[i]);
    else if (!stretches.back().empty())
      stretches.emplace_back();
  }
  std::size_t longest = 0;
  for (const std::vector<double>& s : stretches) {
    if (s.empty())
      continue;
    longest = std::max(longest, s.size());
    EXPECT_LE(zigzag_reversals(s, 0.1), 1);
    EXPECT_GT(*std::min_element(s.begin(), s.end()), 0.0);  // slowed, not stopped
  }
  EXPECT_GE(longest, 30u) << "the arm must work on under the head's separation for 1 s";
}

// Issue 13 item 4, over every bundled scenario (run here with the direct link): while the
// simulated robot moves, D stays at or above S_p at its measured speed (a stop decided now, no
// grace: monitor/monitor.hpp, separation_at_measured_speed), i.e. the timeline's
// measured_speed_margin_m >= 0: the law, which adds a new scale's reaction lag, never leaves an
// obeying robot faster than that check allows, and the check never fires for one here (it did
// in folded_sweep.yaml and corner_toward_bystander.yaml before the lag). Hand-guiding
// scenarios count only while guiding (after it the operator's hand is at the tool by design).
// "Moves": its fastest point above 1 cm/s.
TEST(Scenario, EveryBundledScenarioKeepsTheSeparationAtTheMeasuredSpeed) {
  std::vector<std::string> args{cg::test::binary_path().string(), "run", "--direct"};
  for (const auto& f : std::filesystem::directory_iterator(cg::test::source_path("scenarios"))) {
    if (f.path().extension() == ".yaml")
      args.push_back(f.path().string());
  }
  ASSERT_GT(args.size(), 20u);
  const auto csv = cg::test::write_temp("all_bundled.csv", "");
  args.insert(args.end(), {"--timeline", csv.string()});
  const auto r = cg::test::run_command(args);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  std::istringstream lines(cg::test::read_text(csv));
  std::string line;
  std::getline(lines, line);
  const std::vector<std::string> header = csv_fields(line);
  const auto at = [&](const char* name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t c_name = at("scenario"), c_t = at("t_s"), c_mode = at("mode"),
                    c_v = at("robot_speed_m_per_s"), c_margin = at("measured_speed_margin_m");
  ASSERT_LT(c_margin, header.size());
  std::size_t judged = 0;
  std::map<std::string, std::size_t> per_scenario;
  while (std::getline(lines, line)) {
    const std::vector<std::string> cell = csv_fields(line);
    ASSERT_EQ(cell.size(), header.size()) << line;
    const double v = std::strtod(cell[c_v].c_str(), nullptr);
    const double margin = std::strtod(cell[c_margin].c_str(), nullptr);
    const bool guided_scenario = cell[c_name].rfind("hand_guiding", 0) == 0;
    if (!(v > 0.01) || !std::isfinite(margin) ||
        (guided_scenario && cell[c_mode] != "hand_guiding"))
      continue;
    ++judged;
    ++per_scenario[cell[c_name]];
    EXPECT_GE(margin, -1e-9) << cell[c_name] << " at t " << cell[c_t] << " s (mode " << cell[c_mode]
                             << ", robot at " << v << " m/s)";
  }
  // Most scenarios have someone in view while the robot moves.
  EXPECT_GT(judged, 10000u);
  EXPECT_GE(per_scenario.size(), 15u);
}

// The direct link (the monitor law in the runner's process, no DDS) answers every input as
// `serve --sim-time` does: a run gives the DDS lockstep run's timeline byte for byte, here for
// faults (NaN, joint states dropped: heartbeat-only evaluations, a frozen camera), a killed
// monitor (its end seen through DDS liveliness on one side), hand guiding with wrench faults,
// PFL with labels and measured human speed.
TEST(Scenario, DirectEqualsLockstep) {
  int domain = 130;
  for (const char* name : {"demo", "nan_joint", "joint_dropout", "frozen_points", "monitor_killed",
                           "hand_guiding_release", "hand_guiding_wrench_faults", "pfl_hand_reach",
                           "fast_approach_measured"}) {
    const std::string scenario = cg::test::source_path(std::string("scenarios/") + name + ".yaml");
    const auto dds_csv = cg::test::write_temp(std::string("dds_") + name + ".csv", "");
    const auto direct_csv = cg::test::write_temp(std::string("direct_") + name + ".csv", "");
    const auto over_dds =
        cg::test::run_command({cg::test::binary_path().string(), "run", scenario, "--timeline",
                               dds_csv.string(), "--domain", std::to_string(domain++)});
    ASSERT_EQ(over_dds.exit_code, 0) << name << over_dds.out << over_dds.err;
    const auto direct = cg::test::run_command({cg::test::binary_path().string(), "run", scenario,
                                               "--direct", "--timeline", direct_csv.string()});
    ASSERT_EQ(direct.exit_code, 0) << name << direct.out << direct.err;
    const std::string a = cg::test::read_text(dds_csv), b = cg::test::read_text(direct_csv);
    EXPECT_GT(a.size(), 10000u) << name;
    EXPECT_EQ(a, b) << name;
  }
  const auto both =
      cg::test::run_command({cg::test::binary_path().string(), "run", "--direct", "--realtime"});
  EXPECT_EQ(both.exit_code, 2) << both.err;
}
