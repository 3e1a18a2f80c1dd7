#include "guiding/hand_guiding.hpp"

#include <algorithm>
#include <cmath>

namespace cobot_guard {

HandGuidingModel make_hand_guiding(const HandGuidingParams& params) {
  HandGuidingModel m;
  m.params = params;
  m.admittance = make_admittance(params.admittance);
  return m;
}

Eigen::Isometry3d sensor_pose_B(const HandGuidingModel& model, const RobotModel& robot,
                                const RobotData& data) noexcept {
  return data.X_BL[robot.dof()] * model.params.wrench.X_NS;
}

bool hand_guiding_start(const HandGuidingModel& model, HandGuidingData& data,
                        const RobotModel& robot, const RobotData& robot_data,
                        const Wrench& raw_S) noexcept {
  const Eigen::Isometry3d X_BS = sensor_pose_B(model, robot, robot_data);
  hand_guiding_stop(data);
  if (!tare_plausible(model.params.wrench, raw_S, X_BS, robot.g_B))
    return false;
  tare(model.params.wrench, data.wrench, raw_S, X_BS, robot.g_B);
  return true;
}

void hand_guiding_stop(HandGuidingData& data) noexcept {
  admittance_reset(data.admittance);
  data.twist_B.setZero();
  data.qd_cmd.fill(0.0);
}

HandGuidingStep hand_guiding_step(const HandGuidingModel& model, HandGuidingData& data,
                                  const RobotModel& robot, const RobotData& robot_data,
                                  DynamicsData& dyn, std::span<const double> q, const Wrench& raw_S,
                                  double alpha) noexcept {
  HandGuidingStep s;
  const HandGuidingParams& p = model.params;
  s.wrench = check_wrench(p.wrench, raw_S);
  if (s.wrench != WrenchFault::kNone || !std::isfinite(alpha)) {
    hand_guiding_stop(data);
    return s;
  }
  const Vector6d& f =
      process_wrench(p.wrench, data.wrench, raw_S, sensor_pose_B(model, robot, robot_data),
                     robot_data.X_BT.translation(), robot.g_B);
  Vector6d twist = admittance_step(model.admittance, data.admittance, f);
  // Cartesian speed limits on the norms, direction kept.
  const double v = twist.head<3>().norm();
  if (v > p.max_linear_speed_m_per_s) {
    twist.head<3>() *= p.max_linear_speed_m_per_s / v;
    s.speed_limited = true;
  }
  const double w = twist.tail<3>().norm();
  if (w > p.max_angular_speed_rad_per_s) {
    twist.tail<3>() *= p.max_angular_speed_rad_per_s / w;
    s.speed_limited = true;
  }
  twist *= std::clamp(alpha, 0.0, 1.0);
  // The joint-limit null-space motion fades with the guided speed: with no push the robot
  // stays at rest, joints included.
  IkParams ik = p.ik;
  ik.null_space_gain *=
      std::min(1.0, std::max(twist.head<3>().norm() / p.max_linear_speed_m_per_s,
                             twist.tail<3>().norm() / p.max_angular_speed_rad_per_s));
  const std::size_t n = robot.dof();
  data.ik = redundant_ik(robot, robot_data, dyn, q, twist, ik, std::span(data.qd_cmd.data(), n));
  if (!data.ik.ok) {
    hand_guiding_stop(data);
    return s;
  }
  // Anti-windup: the state moves as the robot is commanded to.
  data.twist_B = twist * data.ik.scale;
  data.admittance.xd = data.twist_B;
  s.ok = true;
  return s;
}

}  // namespace cobot_guard
