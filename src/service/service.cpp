#include "service/service.hpp"

#include <cmath>
#include <limits>

#include "core/clock.hpp"
#include "model/robot_model.hpp"
#include "perception/cloud_layout.hpp"
#include "safety/input_health.hpp"
#include "transport/transport.hpp"

namespace cobot_guard {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

struct Service::Impl {
  Impl(const CellConfig& c, const ServiceOptions& o)
      : cell(c),
        options(o),
        participant(o.domain, o.dds_config),
        joint_reader(participant, "/joint_states", transport::qos::sensor_input()),
        cloud_reader(participant, "/human/points", transport::qos::sensor_input()),
        scaling_writer(participant, "/safety/speed_scaling",
                       transport::qos::safety_output(2 * o.heartbeat_ns, 4 * o.heartbeat_ns)),
        status_writer(participant, "/safety/status",
                      transport::qos::safety_output(2 * o.heartbeat_ns, 4 * o.heartbeat_ns)),
        waitset(participant) {
    waitset.attach(joint_reader.handle());
    waitset.attach(cloud_reader.handle());
    limits.joint_state_timeout_ns = seconds_to_ns(cell.safety.timeouts.joint_state_s);
    limits.human_points_timeout_ns = seconds_to_ns(cell.safety.timeouts.human_points_s);
    status.fault_reason.reserve(1024);
    health.joint_state.fault = JointStateFault::kNone;
  }

  /// One cycle: take new inputs, decide, publish. Returns after publishing or when nothing
  /// was due.
  void cycle(ServiceCounters& counters);

  const CellConfig& cell;
  ServiceOptions options;
  transport::Participant participant;
  transport::Reader<JointStateSample> joint_reader;
  transport::Reader<PointCloudSample> cloud_reader;
  transport::Writer<transport::Float64Sample> scaling_writer;
  transport::Writer<SafetyStatusSample> status_writer;
  transport::Waitset waitset;

  InputHealthLimits limits;
  InputHealthInputs health;
  JointStateSample joint_state;
  PointCloudSample cloud;
  std::array<double, kMaxJoints> q{};
  std::array<double, kMaxJoints> qd{};
  RobotData data;
  SafetyStatusSample status;
  std::int64_t last_publish_ns = std::numeric_limits<std::int64_t>::min() / 2;
};

void Service::Impl::cycle(ServiceCounters& counters) {
  const std::int64_t start_ns = steady_now_ns();
  const std::size_t n = cell.robot.dof();
  bool new_joint_state = false;
  if (joint_reader.take_latest(joint_state) > 0) {
    health.joint_state_rx_ns = start_ns;
    health.joint_state = validate_joint_state(cell.robot, joint_state, std::span(q.data(), n),
                                              std::span(qd.data(), n));
    new_joint_state = true;
    counters.joint_states.fetch_add(1, std::memory_order_relaxed);
  }
  if (cloud_reader.take_latest(cloud) > 0) {
    health.human_points_rx_ns = start_ns;
    const CloudLayoutCheck c = check_cloud_layout(cloud);
    health.human_points_valid = c.ok;
    health.human_points_error = c.error;
    counters.clouds.fetch_add(1, std::memory_order_relaxed);
  }
  if (!new_joint_state && start_ns - last_publish_ns < options.heartbeat_ns)
    return;

  health.now_ns = start_ns;
  status.fault_reason.clear();
  const bool healthy = inputs_healthy(cell.robot, limits, health, status.fault_reason);
  bool kinematics_ok = false;
  if (health.joint_state_rx_ns >= 0 && health.joint_state.fault == JointStateFault::kNone) {
    forward_kinematics(cell.robot, data, std::span<const double>(q.data(), n));
    kinematics_ok = data.X_BT.matrix().allFinite();
    if (!kinematics_ok) {
      if (!status.fault_reason.empty())
        status.fault_reason += "; ";
      status.fault_reason += "forward kinematics not finite";
    }
  }

  // moveit_servo's lesson inverted: the scale is decided here, then written once.
  // This build has no separation law yet: with healthy inputs it still holds the robot.
  if (healthy && kinematics_ok) {
    status.mode = Mode::kProtectiveStop;
    status.limiting_rule = "none";
    status.fault_reason =
        "no separation-monitoring law in this build: inputs are healthy, robot held at zero";
  } else {
    status.mode = Mode::kFaultStop;
    status.limiting_rule = "input_health";
  }
  status.speed_scaling = 0.0;
  status.min_distance_m = kNaN;
  status.protective_distance_m = kNaN;
  status.closest_point_robot_m = {kNaN, kNaN, kNaN};
  status.closest_point_human_m = {kNaN, kNaN, kNaN};
  status.human_speed_m_per_s = kNaN;
  status.robot_speed_m_per_s = kNaN;
  status.v_rel_max_m_per_s = kNaN;
  status.effective_mass_kg = kNaN;
  status.reflected_mass_kg = kNaN;

  const transport::Float64Sample scale{status.speed_scaling};
  status.stamp_ns = wall_now_ns();
  status.cycle_latency_s = static_cast<double>(steady_now_ns() - start_ns) * 1e-9;
  const bool ok_scale = scaling_writer.write(scale);
  const bool ok_status = status_writer.write(status);
  if (!ok_scale || !ok_status)
    counters.publish_failures.fetch_add(1, std::memory_order_relaxed);
  last_publish_ns = start_ns;
  counters.cycles.fetch_add(1, std::memory_order_relaxed);
}

Service::Service(const CellConfig& cell, const ServiceOptions& options)
    : impl_(std::make_unique<Impl>(cell, options)) {}

Service::~Service() = default;

void Service::run(const std::atomic<bool>& stop) {
  while (!stop.load(std::memory_order_relaxed)) {
    const std::int64_t since = steady_now_ns() - impl_->last_publish_ns;
    const std::int64_t wait_ns = std::clamp<std::int64_t>(impl_->options.heartbeat_ns - since, 0,
                                                          impl_->options.heartbeat_ns);
    (void)impl_->waitset.wait(wait_ns);
    impl_->cycle(counters_);
  }
}

}  // namespace cobot_guard
