// cobot-guard: the command line (CLI11). Each subcommand lives in a file of its own
// (app/cli.hpp, app/commands.hpp). Exit codes: 0 success, 1 runtime failure (DDS, timeout),
// 2 bad configuration or usage.

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <iostream>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "transport/security.hpp"
#include "transport/topics.hpp"
#include "transport/transport.hpp"

namespace cg = cobot_guard;
using namespace cobot_guard::app;

int main(int argc, char** argv) {
  spdlog::set_default_logger(spdlog::stderr_color_mt("cobot-guard"));
  spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");

  CLI::App app{"cobot-guard: ISO/TS 15066 safety monitor for collaborative robots"};
  app.require_subcommand(1);
  app.set_version_flag("--version", kProgramVersion);

  std::string check_file;
  auto* check = app.add_subcommand("check-config",
                                   "Validate a robot or cell YAML and print it "
                                   "resolved, as JSON; a cell's deviations from the standard "
                                   "and less safe options are warnings on stderr");
  check->add_option("FILE", check_file, "Robot model or cell YAML")->required();

  std::string model_file, q_text, qd_text, qdd_text;
  auto* model = app.add_subcommand(
      "model", "Kinematics and dynamics of a robot model at q, qd, qdd, as JSON");
  model->add_option("ROBOT", model_file, "Robot model YAML")->required();
  model->add_option("--q", q_text, "Joint positions q1,q2,... [rad or m]")->required();
  model->add_option("--qd", qd_text, "Joint velocities [rad/s or m/s] (default 0)");
  model->add_option("--qdd", qdd_text, "Joint accelerations [rad/s^2 or m/s^2] (default 0)");

  std::string topic(cg::topics::kSpeedScaling.name);
  EchoOptions echo_opts;
  DdsOptions echo_dds;
  auto* echo = app.add_subcommand("echo", "Print each sample of a topic as one JSON line");
  echo->add_option("TOPIC", topic, "ROS topic name")->capture_default_str();
  echo->add_option("--count", echo_opts.count, "Stop after N samples (default: run until SIGINT)")
      ->check(CLI::NonNegativeNumber);
  echo->add_option("--fields", echo_opts.fields, "Print only these top-level keys")->delimiter(',');
  echo->add_option("--timeout", echo_opts.timeout_s,
                   "Fail (exit 1) if not done within this many seconds")
      ->check(CLI::NonNegativeNumber);
  add_dds_options(echo, echo_dds, false);

  DdsOptions serve_dds;
  auto* serve = app.add_subcommand("serve", "Run the monitor until SIGINT or SIGTERM");
  add_dds_options(serve, serve_dds, true);
  bool serve_sim_time = false;
  serve->add_flag("--sim-time", serve_sim_time,
                  "Follow simulated time on /clock (for `replay` in lockstep): timeouts count "
                  "it and every input is answered; never on a real cell");
  std::string serve_audit_log;
  serve->add_option("--audit-log", serve_audit_log,
                    "Keep the safety record in this file (JSON lines), instead of the cell's "
                    "audit.path; a log that cannot be written stops the robot");
  bool serve_no_audit_log = false;
  serve->add_flag("--no-audit-log", serve_no_audit_log,
                  "Run without a safety record, and so without the restart interlock (a "
                  "warning); without it, serve needs an audit log");

  auto* security = app.add_subcommand("security", "DDS Security for a cell (docs/security.md)");
  security->require_subcommand(1);
  std::string security_dir, security_cell;
  int security_days = 365;
  auto* security_init = security->add_subcommand(
      "init",
      "Create a keystore: an identity CA and a permissions CA, a certificate, key and signed "
      "permissions per role, the signed governance (never overwrites)");
  security_init->add_option("dir", security_dir, "Keystore folder (new or empty)")->required();
  security_init->add_option("--config", security_cell, "The cell (its sensors, DDS domain)")
      ->required()
      ->check(CLI::ExistingFile);
  security_init->add_option("--days", security_days, "Validity of certificates and permissions")
      ->check(CLI::Range(1, 3650));
  bool security_simulation = false;
  security_init->add_flag("--simulation", security_simulation,
                          "Also the role simulated_cell (run, replay, feed), which may publish "
                          "every input of the monitor: for test and simulation keystores only");
  std::optional<int> security_domain;
  security_init
      ->add_option("--domain", security_domain,
                   "DDS domain the governance and permissions name (default: the "
                   "cell's)")
      ->check(CLI::Range(0, 232));

  std::vector<std::string> log_files;
  LogFilter log_filter;
  auto* log = app.add_subcommand(
      "log", "Print an audit log (serve's JSON lines), oldest first, optionally filtered");
  log->add_option("files", log_files, "Audit log files (FILE.2 FILE.1 FILE: oldest first)")
      ->required()
      ->check(CLI::ExistingFile);
  log->add_option("--kind", log_filter.kinds,
                  "Only these events (start, stop, mode, fault, reset); repeatable");
  log->add_option("--since", log_filter.since,
                  "Only events at or after this UTC time (2026-12-25T11:00:00, a prefix is "
                  "enough)");
  log->add_option("--until", log_filter.until, "Only events before this UTC time (as --since)");
  log->add_flag("--json", log_filter.json, "Print the selected lines as they are (JSON lines)");

  DdsOptions feed_dds;
  double feed_duration_s = 3.0, feed_rate_hz = 100.0;
  bool feed_walk = false;
  auto* feed = app.add_subcommand("feed",
                                  "Publish a short built-in joint-state feed for the "
                                  "cell's robot, optionally with a walking person (demo)");
  add_dds_options(feed, feed_dds, true);
  feed->add_option("--duration", feed_duration_s, "How long to publish [s]")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();
  feed->add_flag("--walk", feed_walk,
                 "Also publish /human/points from the cell's first sensor: a person walking "
                 "along -x from 2.6 m to 1.1 m from the robot base in 60 % of the duration");
  bool feed_no_joints = false;
  feed->add_flag("--no-joints", feed_no_joints,
                 "With --walk: publish only the cameras' clouds (a camera's host), no joint "
                 "states");
  feed->add_option("--rate", feed_rate_hz, "Publication rate [Hz]")
      ->check(CLI::Range(1.0, 2000.0))
      ->capture_default_str();

  DdsOptions teach_dds;
  std::string teach_sensor, teach_output;
  int teach_frames = 30;
  double teach_timeout_s = 10.0;
  auto* teach = app.add_subcommand(
      "teach-background",
      "Teach a sensor's reference background from its frames of the static cell (no people, "
      "the robot parked): the per-pixel median, checked against the cell's floor and boxes, "
      "written as a PCD file the cell's background.taught names");
  add_dds_options(teach, teach_dds, true);
  teach->add_option("--sensor", teach_sensor, "Sensor name in the cell")->required();
  teach->add_option("--output", teach_output, "PCD file to write")->required();
  teach->add_option("--frames", teach_frames, "Frames to take the median of")
      ->check(CLI::Range(3, 1000))
      ->capture_default_str();
  teach->add_option("--timeout", teach_timeout_s, "Fail (exit 1) without them within this [s]")
      ->check(CLI::Range(0.1, 600.0))
      ->capture_default_str();

  std::vector<std::string> run_files;
  bool run_json = false;
  int run_domain = -1;
  auto* run = app.add_subcommand(
      "run",
      "Run scenarios end to end: the monitor and the simulated cell on a private DDS "
      "domain; exit 0 only if every expectation holds (default: scenarios/demo.yaml)");
  run->add_option("SCENARIO", run_files, "Scenario YAML files (docs/formats.md)")
      ->check(CLI::ExistingFile);
  run->add_flag("--json", run_json, "One JSON summary object per scenario per line");
  bool run_realtime = false;
  run->add_flag("--realtime", run_realtime,
                "Pace on the wall clock, the monitor on its own clock, instead of lockstep in "
                "simulated time");
  bool run_direct = false;
  run->add_flag("--direct", run_direct,
                "Call the monitor law in this process without DDS (lockstep: the same timeline "
                "as over DDS, faster)");
  std::string run_report;
  run->add_option("--report", run_report,
                  "Write an HTML report: distance, S_p, scale and mode over time, top view");
  std::string run_timeline;
  run->add_option("--timeline", run_timeline,
                  "Write a CSV of every robot step of every scenario (docs/formats.md)");
  run->add_option("--domain", run_domain, "DDS domain (default: a private one per process)")
      ->check(CLI::Range(0, 232));
  std::string run_keystore;
  run->add_option("--keystore", run_keystore,
                  "DDS Security keystore made for the run's --domain (default: the cell's "
                  "security.keystore)")
      ->check(CLI::ExistingDirectory);

  std::string replay_file;
  bool replay_json = false;
  int replay_domain = 0;
  auto* replay = app.add_subcommand(
      "replay",
      "Publish a scenario's simulated cell against a running `serve` and check its "
      "expectations (lockstep with `serve --sim-time`, or --realtime)");
  replay->add_option("SCENARIO", replay_file, "Scenario YAML")
      ->required()
      ->check(CLI::ExistingFile);
  replay->add_flag("--json", replay_json, "One JSON summary object");
  bool replay_realtime = false;
  replay->add_flag("--realtime", replay_realtime,
                   "Pace on the wall clock against a live `serve` instead of lockstep");
  replay->add_option("--domain", replay_domain, "DDS domain of the running serve")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  std::string replay_keystore;
  replay
      ->add_option("--keystore", replay_keystore,
                   "DDS Security keystore (default: the cell's security.keystore)")
      ->check(CLI::ExistingDirectory);

  DdsOptions reset_dds;
  double reset_timeout_s = 5.0;
  auto* reset =
      app.add_subcommand("reset", "Ask the monitor to clear a latched fault stop (/safety/reset)");
  add_dds_options(reset, reset_dds, false);
  reset->add_option("--timeout", reset_timeout_s, "Fail if no monitor is found within [s]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();

  std::string id_robot, id_log;
  int id_window = 5;
  auto* identify = app.add_subcommand(
      "identify", "Identify the base dynamic parameters from a CSV log (docs/formats.md)");
  identify->add_option("--robot", id_robot, "Robot model YAML")->required();
  identify->add_option("--log", id_log, "CSV of q, tau and optionally qd, qdd")->required();
  identify
      ->add_option("--window", id_window,
                   "Half-width h of the Savitzky-Golay window (2h+1 samples) used when the "
                   "log has no qd, qdd")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();

  std::string cal_robot, cal_meas, cal_out;
  double cal_threshold = 1e-10;
  auto* calibrate = app.add_subcommand(
      "calibrate", "Calibrate the DH parameters from measured tool poses (docs/formats.md)");
  calibrate->add_option("--robot", cal_robot, "Nominal robot model YAML")->required();
  calibrate->add_option("--measurements", cal_meas, "CSV of q and measured tool poses")->required();
  calibrate->add_option("--output", cal_out, "Where to write the corrected robot YAML")->required();
  calibrate->add_option("--threshold", cal_threshold, "Stop when |Delta zeta| < this [m, rad]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : kExitConfig;
  }

  try {
    if (check->parsed()) {
      return cmd_check_config(check_file);
    }
    if (model->parsed()) {
      return cmd_model(model_file, q_text, qd_text, qdd_text);
    }
    if (echo->parsed()) {
      return cmd_echo(topic, echo_opts, echo_dds);
    }
    if (serve->parsed()) {
      return cmd_serve(serve_dds, serve_sim_time, serve_audit_log, serve_no_audit_log);
    }
    if (security_init->parsed()) {
      return cmd_security_init(security_dir, security_cell, security_domain, security_days,
                               security_simulation);
    }
    if (log->parsed()) {
      return cmd_log(log_files, log_filter);
    }
    if (feed->parsed()) {
      return cmd_feed(feed_dds, feed_duration_s, feed_rate_hz, feed_walk, feed_no_joints);
    }
    if (teach->parsed()) {
      return cmd_teach_background(teach_dds, teach_sensor, teach_output, teach_frames,
                                  teach_timeout_s);
    }
    if (run->parsed()) {
      return cg::app::cmd_run(run_files, run_json, run_domain, run_report, run_timeline,
                              run_realtime, run_direct, run_keystore);
    }
    if (replay->parsed()) {
      return cg::app::cmd_replay(replay_file, replay_json, replay_domain, replay_realtime,
                                 replay_keystore);
    }
    if (reset->parsed()) {
      return cmd_reset(reset_dds, reset_timeout_s);
    }
    if (identify->parsed()) {
      return cg::app::cmd_identify(id_robot, id_log, id_window);
    }
    if (calibrate->parsed()) {
      return cg::app::cmd_calibrate(cal_robot, cal_meas, cal_out, cal_threshold);
    }
  } catch (const cg::ConfigError& e) {
    std::cerr << "configuration error: " << e.what() << "\n";
    return kExitConfig;
  } catch (const cg::transport::SecurityError& e) {
    std::cerr << "security error: " << e.what() << "\n";
    return kExitConfig;
  } catch (const CLI::ParseError& e) {
    std::cerr << "usage error: " << e.what() << "\n";
    return kExitConfig;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitRuntime;
  }
  std::cerr << "internal error: no subcommand ran\n";
  return kExitRuntime;
}
