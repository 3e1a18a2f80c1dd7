// Scenario files: every bundled one loads; bad ones get file, line, key and exit code 2; the
// JSON summary of a run carries the documented fields.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "config/scenario.hpp"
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

TEST(Scenario, BundledFilesLoad) {
  for (const char* f : {"demo", "walk_by", "approach_and_leave", "sensor_dropout", "joint_dropout",
                        "nan_joint", "monitor_killed"}) {
    EXPECT_NO_THROW(
        (void)cg::load_scenario(cg::test::source_path(std::string("scenarios/") + f + ".yaml")))
        << f;
  }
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
      {"short position", "xy_m: [-2, 0]", "xy_m: [-2]",
       "humans[0].keyframes[0].xy_m: a list: expected a list of 2 numbers"},
      {"too tall", "height_m: 1.7", "height_m: 3.0",
       "humans[0].height_m: '3.0': must be in [1, 2.2]"},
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

// ISO/TS 15066 combined with PFL lets close collaboration go faster (issue: "the task finishes
// faster than under pure SSM"): the same hand in the path stops the robot under SSM and lets it
// finish, touching the hand within its limit, under SSM with PFL.
TEST(Scenario, PflFinishesTheTaskThatSsmCannot) {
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
  ASSERT_FALSE(pfl["task_time_s"].is_null());
  EXPECT_TRUE(ssm["task_time_s"].is_null());  // still stopped when the scenario ends
  EXPECT_GT(pfl["mean_speed_scaling"].get<double>(), ssm["mean_speed_scaling"].get<double>());
  EXPECT_GT(pfl["contacts"].size(), 0u);
  for (const auto& c : pfl["contacts"]) {
    EXPECT_LE(c["relative_speed_m_per_s"].get<double>(), 1.32);
  }
}

// replay: the simulated cell against a separately running serve (another process).
TEST(Scenario, ReplayAgainstARunningServe) {
  cg::test::ChildProcess serve(
      {cg::test::binary_path().string(), "serve", "--config",
       cg::test::source_path("config/cells/default.yaml").string(), "--domain", "146"},
      ::testing::TempDir() + "replay_serve.log");
  const auto r =
      cg::test::run_command({cg::test::binary_path().string(), "replay",
                             cg::test::source_path("scenarios/standing_still.yaml").string(),
                             "--json", "--domain", "146"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_TRUE(nlohmann::json::parse(r.out)["passed"].get<bool>());
  EXPECT_EQ(serve.terminate(), 0);
  // A monitor that replay did not start cannot be killed by it.
  const auto killed = cg::test::run_command(
      {cg::test::binary_path().string(), "replay",
       cg::test::source_path("scenarios/monitor_killed.yaml").string(), "--domain", "146"});
  EXPECT_EQ(killed.exit_code, 2);
  EXPECT_NE(killed.err.find("kill_monitor needs `cobot-guard run`"), std::string::npos)
      << killed.err;
}
