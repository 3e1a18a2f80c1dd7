// `feed`: a built-in joint-state feed and a walking person, for a first look at `serve`.

#include <spdlog/spdlog.h>

#include <cmath>
#include <thread>

#include "app/cli.hpp"
#include "core/clock.hpp"
#include "model/dynamics.hpp"
#include "transport/topics.hpp"
#include "transport/transport.hpp"

namespace cobot_guard::app {

namespace cg = cobot_guard;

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

}  // namespace cobot_guard::app
