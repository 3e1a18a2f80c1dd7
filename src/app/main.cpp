// cobot-guard: the command line. Exit codes: 0 success, 1 runtime failure (DDS, timeout),
// 2 bad configuration or usage.

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstring>
#include <iostream>
#include <optional>
#include <sstream>
#include <thread>

#include "app/commands.hpp"
#include "app/json_out.hpp"
#include "config/config.hpp"
#include "core/clock.hpp"
#include "model/dynamics.hpp"
#include "model/robot_model.hpp"
#include "service/service.hpp"
#include "transport/topics.hpp"
#include "transport/transport.hpp"

namespace cg = cobot_guard;
using nlohmann::json;

namespace {

constexpr int kExitRuntime = 1;
constexpr int kExitConfig = 2;

std::atomic<bool> g_stop{false};

extern "C" void on_signal(int) {
  g_stop.store(true);
}

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

/// Options shared by every subcommand that touches DDS.
struct DdsOptions {
  std::optional<int> domain;
  std::string dds_config;
  std::string cell_file;
};

void add_dds_options(CLI::App* cmd, DdsOptions& o, bool cell_required) {
  auto* cfg = cmd->add_option("--config", o.cell_file, "Cell YAML (gives the robot and domain)")
                  ->check(CLI::ExistingFile);
  if (cell_required)
    cfg->required();
  cmd->add_option("--domain", o.domain, "DDS domain id (default: the cell's, else 0)")
      ->check(CLI::Range(0, 232));
  cmd->add_option("--dds-config", o.dds_config,
                  "Cyclone DDS XML (default: the cell's dds.config, else the bundled "
                  "config/cyclonedds.xml)")
      ->check(CLI::ExistingFile);
}

std::filesystem::path default_dds_config() {
#ifdef COBOT_GUARD_DEFAULT_DDS_CONFIG
  const std::filesystem::path p = COBOT_GUARD_DEFAULT_DDS_CONFIG;
  if (std::filesystem::exists(p))
    return p;
#endif
  return {};
}

struct DdsSetup {
  int domain = 0;
  std::filesystem::path xml;
};

DdsSetup resolve_dds(const DdsOptions& o, const cg::CellConfig* cell) {
  DdsSetup s;
  s.domain = o.domain ? *o.domain : (cell != nullptr ? cell->dds_domain : 0);
  if (!o.dds_config.empty()) {
    s.xml = o.dds_config;
  } else if (cell != nullptr && !cell->dds_config.empty()) {
    s.xml = cell->dds_config;
  } else {
    s.xml = default_dds_config();
  }
  return s;
}

std::vector<double> parse_list(const std::string& text, const char* what) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    while (used < item.size() && std::isspace(static_cast<unsigned char>(item[used])))
      ++used;
    if (item.empty() || used != item.size() || !std::isfinite(v)) {
      throw CLI::ValidationError(what, "'" + item + "' is not a finite number");
    }
    out.push_back(v);
  }
  return out;
}

int cmd_check_config(const std::string& file) {
  if (cg::detect_config_kind(file) == cg::ConfigKind::kRobot) {
    std::cout << cg::app::to_json(cg::load_robot_model(file)).dump(2) << "\n";
  } else {
    std::cout << cg::app::to_json(cg::load_cell(file)).dump(2) << "\n";
  }
  return 0;
}

json rows(const Eigen::Ref<const Eigen::MatrixXd>& m) {
  json out = json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c)
      row.push_back(m(r, c));
    out.push_back(row);
  }
  return out;
}

json list(const Eigen::Ref<const Eigen::VectorXd>& v) {
  return json(std::vector<double>(v.data(), v.data() + v.size()));
}

std::vector<double> joint_values(const std::string& text, const char* option,
                                 const cg::RobotModel& model) {
  if (text.empty())
    return std::vector<double>(model.dof(), 0.0);
  std::vector<double> v = parse_list(text, option);
  if (v.size() != model.dof()) {
    throw CLI::ValidationError(option, "expected " + std::to_string(model.dof()) +
                                           " joint values for " + model.name + ", got " +
                                           std::to_string(v.size()));
  }
  return v;
}

int cmd_model(const std::string& file, const std::string& q_text, const std::string& qd_text,
              const std::string& qdd_text) {
  const cg::RobotModel model = cg::load_robot_model(file);
  const std::vector<double> q = joint_values(q_text, "--q", model);
  const std::vector<double> qd = joint_values(qd_text, "--qd", model);
  const std::vector<double> qdd = joint_values(qdd_text, "--qdd", model);
  const std::size_t n = model.dof();
  cg::RobotData data;
  cg::DynamicsData dyn;
  cg::forward_kinematics(model, data, q);
  json frames = json::array();
  for (std::size_t i = 1; i <= n; ++i) {
    frames.push_back(cg::app::matrix_rows(data.X_BL[i].matrix()));
  }
  cg::point_jacobian(model, data, n, data.X_BL[n].translation(), dyn.J);
  const Eigen::MatrixXd J = dyn.J;
  cg::inertia_matrix(model, data, dyn);
  cg::gravity_torques(model, data, dyn);
  cg::coriolis_torques(model, data, dyn, qd);
  std::array<cg::LinkParams, cg::kMaxJoints> params{};
  cg::link_params(model, std::span(params.data(), n));
  const Eigen::MatrixXd B = dyn.B;
  const Eigen::VectorXd g = dyn.g, c = dyn.c;
  const double T = cg::kinetic_energy(model, data, dyn, qd);
  cg::inverse_dynamics(model, data, dyn, std::span<const cg::LinkParams>(params.data(), n), qd, qdd,
                       model.g_B);
  const json out = {{"robot", model.name},
                    {"q", q},
                    {"qd", qd},
                    {"qdd", qdd},
                    {"T_base_flange", cg::app::matrix_rows(data.X_BL[n].matrix())},
                    {"T_base_tool", cg::app::matrix_rows(data.X_BT.matrix())},
                    {"link_frames", frames},
                    {"jacobian_flange", rows(J)},
                    {"inertia_matrix", rows(B)},
                    {"gravity_torques", list(g)},
                    {"coriolis_torques", list(c)},
                    {"torques", list(dyn.tau)},
                    {"kinetic_energy_J", T},
                    {"potential_energy_J", cg::potential_energy(model, data)}};
  std::cout << out.dump(2) << "\n";
  return 0;
}

/// What echo prints: every sample, or only the named top-level keys of each.
struct EchoOptions {
  long count = 0;
  double timeout_s = 0.0;
  std::vector<std::string> fields;
};

json select_fields(const json& j, const std::vector<std::string>& fields) {
  if (fields.empty())
    return j;
  json out = json::object();
  for (const std::string& f : fields) {
    if (!j.contains(f))
      throw CLI::ValidationError("--fields", "no field '" + f + "' in " + j.dump());
    out[f] = j[f];
  }
  return out;
}

template <class T, class ToJson>
int echo_loop(const cg::transport::Participant& p, const std::string& topic,
              const cg::transport::Qos& qos, const EchoOptions& o, ToJson to_json) {
  const long count = o.count;
  const double timeout_s = o.timeout_s;
  cg::transport::Reader<T> reader(p, topic, qos);
  cg::transport::Waitset ws(p);
  ws.attach(reader.handle());
  T sample{};
  long printed = 0;
  const std::int64_t start = cg::steady_now_ns();
  while (!g_stop.load() && (count <= 0 || printed < count)) {
    if (timeout_s > 0 && cg::steady_now_ns() - start > cg::seconds_to_ns(timeout_s)) {
      spdlog::error("echo: {} sample(s) of {} within {} s, wanted {}", printed, topic, timeout_s,
                    count);
      return kExitRuntime;
    }
    (void)ws.wait(50'000'000);
    // The reader keeps the newest sample (history depth 1), as the monitor's own readers do.
    while (reader.take_latest(sample) > 0 && (count <= 0 || printed < count)) {
      std::cout << select_fields(to_json(sample), o.fields).dump() << "\n" << std::flush;
      ++printed;
    }
  }
  return 0;
}

int cmd_echo(const std::string& topic, const EchoOptions& e, const DdsOptions& o) {
  std::optional<cg::CellConfig> cell;
  if (!o.cell_file.empty())
    cell = cg::load_cell(o.cell_file);
  const DdsSetup dds = resolve_dds(o, cell ? &*cell : nullptr);
  cg::transport::Participant p(dds.domain, dds.xml);
  namespace t = cg::transport;
  namespace topics = cg::topics;
  const topics::Topic* known = topics::find(topic);
  if (known == nullptr) {
    throw CLI::ValidationError("TOPIC",
                               "unknown topic " + topic + " (see docs/topics.md for the list)");
  }
  // Subscribed as the topic's subscribers are (transport/topics.hpp).
  const t::Qos qos = known->reader_qos();
  if (known == &topics::kSpeedScaling) {
    return echo_loop<t::Float64Sample>(p, topic, qos, e, [](const auto& s) {
      return json{{"data", cg::app::number(s.data)}};
    });
  }
  if (known == &topics::kStatus) {
    return echo_loop<cg::SafetyStatusSample>(p, topic, qos, e,
                                             [](const auto& s) { return cg::app::to_json(s); });
  }
  if (known == &topics::kJointStates) {
    return echo_loop<cg::JointStateSample>(p, topic, qos, e,
                                           [](const auto& s) { return cg::app::to_json(s); });
  }
  if (known == &topics::kHumanPoints) {
    return echo_loop<cg::PointCloudSample>(p, topic, qos, e,
                                           [](const auto& s) { return cg::app::to_json(s); });
  }
  if (known == &topics::kWrench) {
    return echo_loop<cg::WrenchSample>(p, topic, qos, e,
                                       [](const auto& s) { return cg::app::to_json(s); });
  }
  if (known == &topics::kGuidingEnable || known == &topics::kReset) {
    return echo_loop<t::BoolSample>(p, topic, qos, e, [](const auto& s) {
      return json{{"data", s.data}};
    });
  }
  if (known == &topics::kClock) {
    return echo_loop<t::ClockSample>(p, topic, qos, e, [](const auto& s) {
      return json{{"clock_ns", s.clock_ns}};
    });
  }
  if (known == &topics::kGuidingCommand) {
    return echo_loop<t::Float64ArraySample>(p, topic, qos, e, [](const auto& s) {
      return json{{"data", s.data}};
    });
  }
  throw CLI::ValidationError("TOPIC",
                             "unknown topic " + topic + " (see docs/topics.md for the list)");
}

int cmd_serve(const DdsOptions& o, bool sim_time) {
  const cg::CellConfig cell = cg::load_cell(o.cell_file);
  const DdsSetup dds = resolve_dds(o, &cell);
  cg::ServiceOptions options;
  options.domain = dds.domain;
  options.dds_config = dds.xml;
  options.sim_time = sim_time;
  spdlog::info("serve: cell '{}', robot '{}' ({} joints), DDS domain {}, config {}, {}", cell.name,
               cell.robot.name, cell.robot.dof(), dds.domain,
               dds.xml.empty() ? std::string("(Cyclone defaults)") : dds.xml.string(),
               sim_time ? "simulated time from /clock" : "CLOCK_MONOTONIC");
  cg::Service service(cell, options);
  install_signal_handlers();
  service.run(g_stop);
  spdlog::info("serve: stopped after {} cycles, {} joint states, {} clouds",
               service.counters().cycles.load(), service.counters().joint_states.load(),
               service.counters().clouds.load());
  return 0;
}

/// The built-in person of `feed --walk`: points on a 0.2 m radius, 1.7 m tall cylinder
/// standing at (x, y) in the cell frame, expressed in the sensor frame S, as a PointCloud2.
void person_cloud(const cg::SensorConfig& sensor, double x, double y, cg::PointCloudSample& c) {
  c.frame_id = sensor.name;
  c.height = 1;
  c.point_step = 12;
  c.fields = {{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}};
  c.data.clear();
  const Eigen::Isometry3d X_SW = sensor.X_WS.inverse();
  for (double z = 0.1; z <= 1.7; z += 0.05) {
    for (int k = 0; k < 24; ++k) {
      const double a = 2 * M_PI * k / 24.0;
      const Eigen::Vector3f p_S =
          (X_SW * Eigen::Vector3d(x + 0.2 * std::cos(a), y + 0.2 * std::sin(a), z)).cast<float>();
      const auto* bytes = reinterpret_cast<const std::uint8_t*>(p_S.data());
      c.data.insert(c.data.end(), bytes, bytes + 12);
    }
  }
  c.width = static_cast<std::uint32_t>(c.data.size() / 12);
  c.row_step = c.width * 12;
}

int cmd_feed(const DdsOptions& o, double duration_s, double rate_hz, bool walk) {
  const cg::CellConfig cell = cg::load_cell(o.cell_file);
  const DdsSetup dds = resolve_dds(o, &cell);
  cg::transport::Participant p(dds.domain, dds.xml);
  namespace topics = cg::topics;
  cg::transport::Writer<cg::JointStateSample> writer(p, topics::kJointStates.name,
                                                     topics::kJointStates.writer_qos());
  cg::transport::Writer<cg::PointCloudSample> points(p, topics::kHumanPoints.name,
                                                     topics::kHumanPoints.writer_qos());
  if (walk && cell.sensors.empty()) {
    throw cg::ConfigError(o.cell_file + ": feed --walk needs a sensor in the cell");
  }
  cg::PointCloudSample cloud;
  const std::int64_t cloud_period = walk ? cg::seconds_to_ns(1.0 / cell.sensors[0].rate_hz) : 0;
  std::int64_t next_cloud = 0;
  install_signal_handlers();
  const cg::RobotModel& m = cell.robot;
  cg::JointStateSample s;
  s.name_count = s.position_count = s.velocity_count = m.dof();
  for (std::size_t i = 0; i < m.dof(); ++i)
    s.name[i] = m.joints[i].name;
  const std::int64_t period = cg::seconds_to_ns(1.0 / rate_hz);
  const std::int64_t start = cg::steady_now_ns();
  long sent = 0;
  for (std::int64_t next = start; !g_stop.load(); next += period) {
    const double t = static_cast<double>(next - start) * 1e-9;
    if (t > duration_s)
      break;
    // Every joint swings around the middle of its range (at most 0.4 rad or 5 % of the range,
    // 1.5 rad/s): the tool moves at a few tenths of a metre per second. The feed is not a
    // robot plant: it does not obey /safety/speed_scaling (the cell simulator will).
    for (std::size_t i = 0; i < m.dof(); ++i) {
      const cg::JointModel& j = m.joints[i];
      const double mid = 0.5 * (j.position_min + j.position_max);
      const double amp = std::min(0.4, 0.05 * (j.position_max - j.position_min));
      s.position[i] = mid + amp * std::sin(1.5 * t);
      s.velocity[i] = 1.5 * amp * std::cos(1.5 * t);
    }
    s.stamp_ns = cg::wall_now_ns();
    if (writer.write(s)) {
      ++sent;
    }
    if (walk && next - start >= next_cloud) {
      // Walks along the cell's -x axis (where the arm reaches at mid-range joints) from 2.6 m
      // to 1.1 m from the robot base, then stands there.
      const double x = std::max(1.1, 2.6 - 1.5 * t / std::max(duration_s * 0.6, 1e-3));
      person_cloud(cell.sensors[0], cell.X_WB.translation().x() - x, cell.X_WB.translation().y(),
                   cloud);
      cloud.stamp_ns = s.stamp_ns;
      // A real sensor never sends two bit-identical frames (range noise); the monitor takes
      // identical frames for a frozen sensor. Wobble the first point by 0.1 mm.
      float x0;
      std::memcpy(&x0, cloud.data.data(), 4);
      x0 += (next_cloud / cloud_period) % 2 == 0 ? 1e-4f : -1e-4f;
      std::memcpy(cloud.data.data(), &x0, 4);
      (void)points.write(cloud);
      next_cloud += cloud_period;
    }
    std::this_thread::sleep_for(std::chrono::nanoseconds(next + period - cg::steady_now_ns()));
  }
  spdlog::info("feed: published {} joint states for '{}' at {} Hz", sent, m.name, rate_hz);
  return 0;
}

int cmd_reset(const DdsOptions& o, double timeout_s) {
  std::optional<cg::CellConfig> cell;
  if (!o.cell_file.empty())
    cell = cg::load_cell(o.cell_file);
  const DdsSetup dds = resolve_dds(o, cell ? &*cell : nullptr);
  cg::transport::Participant p(dds.domain, dds.xml);
  cg::transport::Writer<cg::transport::BoolSample> writer(p, cg::topics::kReset.name,
                                                          cg::topics::kReset.writer_qos());
  const std::int64_t start = cg::steady_now_ns();
  while (writer.matched_subscribers() == 0) {
    if (cg::steady_now_ns() - start > cg::seconds_to_ns(timeout_s)) {
      spdlog::error("reset: no monitor subscribed to /safety/reset within {} s", timeout_s);
      return kExitRuntime;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!writer.write(cg::transport::BoolSample{true})) {
    spdlog::error("reset: the write was refused");
    return kExitRuntime;
  }
  // Reliable delivery: the sample must be acknowledged before the writer goes.
  if (!writer.wait_for_acks(cg::seconds_to_ns(timeout_s))) {
    spdlog::error("reset: the monitor did not acknowledge within {} s", timeout_s);
    return kExitRuntime;
  }
  spdlog::info("reset: sent; a latched fault clears only if the inputs are valid again");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  spdlog::set_default_logger(spdlog::stderr_color_mt("cobot-guard"));
  spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");

  CLI::App app{"cobot-guard: ISO/TS 15066 safety monitor for collaborative robots"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "cobot-guard 0.1.0");

  std::string check_file;
  auto* check = app.add_subcommand("check-config",
                                   "Validate a robot or cell YAML and print it "
                                   "resolved, as JSON");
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
  feed->add_option("--rate", feed_rate_hz, "Publication rate [Hz]")
      ->check(CLI::Range(1.0, 2000.0))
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
  std::string run_report;
  run->add_option("--report", run_report,
                  "Write an HTML report: distance, S_p, scale and mode over time, top view");
  std::string run_timeline;
  run->add_option("--timeline", run_timeline,
                  "Write a CSV of every robot step of every scenario (docs/formats.md)");
  run->add_option("--domain", run_domain, "DDS domain (default: a private one per process)")
      ->check(CLI::Range(0, 232));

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
      return cmd_serve(serve_dds, serve_sim_time);
    }
    if (feed->parsed()) {
      return cmd_feed(feed_dds, feed_duration_s, feed_rate_hz, feed_walk);
    }
    if (run->parsed()) {
      return cg::app::cmd_run(run_files, run_json, run_domain, run_report, run_timeline,
                              run_realtime);
    }
    if (replay->parsed()) {
      return cg::app::cmd_replay(replay_file, replay_json, replay_domain, replay_realtime);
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
