// `feed`: a built-in joint-state feed and a walking person, for a first look at `serve`.

#include <spdlog/spdlog.h>

#include <cmath>
#include <memory>
#include <optional>
#include <random>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/cli.hpp"
#include "core/clock.hpp"
#include "model/dynamics.hpp"
#include "scenario/cell_sim.hpp"
#include "sim/raycast.hpp"
#include "transport/topics.hpp"
#include "transport/transport.hpp"

namespace cobot_guard::app {

namespace cg = cobot_guard;

/// The built-in person of `feed --walk`: a 0.2 m radius, 1.7 m tall vertical capsule standing
/// at (x, y) in the cell frame, with the cell's floor and boxes, as sensor `sensor` sees it
/// (the simulated depth camera: an organized cloud at its resolution, noise and dropout).
void person_cloud(const cg::CellConfig& cell, std::size_t sensor, double x, double y,
                  std::mt19937& rng, std::int64_t stamp_ns, cg::PointCloudSample& c) {
  cg::sim::SceneGeometry scene = cg::simulated_scene(cell);
  scene.capsules.push_back({Eigen::Vector3d(x, y, cell.floor_z_m + 0.2),
                            Eigen::Vector3d(x, y, cell.floor_z_m + 1.5), 0.2, 0});
  cg::sim::render_depth(cg::simulated_sensor(cell.sensors[sensor], false), scene, rng, stamp_ns, c);
}

int cmd_feed(const DdsOptions& o, double duration_s, double rate_hz, bool walk, bool no_joints) {
  if (no_joints && !walk)
    throw CLI::ValidationError("--no-joints", "publishes clouds only: needs --walk");
  const cg::CellConfig cell = cg::load_cell(o.cell_file);
  const DdsSetup dds = resolve_dds(o, &cell);
  cg::transport::Participant p(dds.domain, dds.xml, enclave_for(dds, o, "simulated_cell"));
  namespace topics = cg::topics;
  std::optional<cg::transport::Writer<cg::JointStateSample>> writer;
  if (!no_joints)
    writer.emplace(p, topics::kJointStates.name, topics::kJointStates.writer_qos());
  // One writer per sensor, on its topic (every sensor must send: each has its own health).
  std::vector<std::unique_ptr<cg::transport::Writer<cg::PointCloudSample>>> points;
  if (walk) {
    for (const cg::SensorConfig& sensor : cell.sensors) {
      points.push_back(std::make_unique<cg::transport::Writer<cg::PointCloudSample>>(
          p, sensor.topic, topics::kHumanPoints.writer_qos()));
    }
  }
  std::mt19937 rng(1);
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
  const std::int64_t wall_start = cg::wall_now_ns();
  long sent = 0;
  for (std::int64_t next = start; !stop_flag().load(); next += period) {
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
    // Stamped at the instant the positions are computed for (not when the thread got to send
    // them): positions, velocities and stamps stay consistent, as a driver's are.
    s.stamp_ns = wall_start + (next - start);
    if (writer && writer->write(s)) {
      ++sent;
    }
    if (walk && next - start >= next_cloud) {
      // Walks along the cell's -x axis (where the arm reaches at mid-range joints) from 2.6 m
      // to 1.1 m from the robot base, then stands there.
      // Every sensor at the rate of the first (its noise makes no two frames bit-identical).
      const double x = std::max(1.1, 2.6 - 1.5 * t / std::max(duration_s * 0.6, 1e-3));
      for (std::size_t k = 0; k < points.size(); ++k) {
        person_cloud(cell, k, cell.X_WB.translation().x() - x, cell.X_WB.translation().y(), rng,
                     s.stamp_ns, cloud);
        (void)points[k]->write(cloud);
      }
      next_cloud += cloud_period;
    }
    std::this_thread::sleep_for(std::chrono::nanoseconds(next + period - cg::steady_now_ns()));
  }
  spdlog::info("feed: published {} joint states for '{}' at {} Hz", sent, m.name, rate_hz);
  return 0;
}

}  // namespace cobot_guard::app
