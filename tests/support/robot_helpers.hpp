#pragma once
/// Random joint configurations for the property tests, joint-state samples (header-only).

#include <cstdint>
#include <random>
#include <vector>

#include "core/types.hpp"
#include "model/robot_model.hpp"

namespace cobot_guard::test {

/// Uniform in the middle `fraction` of every joint's range (1: the whole range).
inline std::vector<double> random_q(const RobotModel& m, std::mt19937& rng, double fraction = 1.0) {
  std::vector<double> q(m.dof());
  for (std::size_t i = 0; i < m.dof(); ++i) {
    const JointModel& j = m.joints[i];
    const double mid = 0.5 * (j.position_min + j.position_max);
    const double half = 0.5 * fraction * (j.position_max - j.position_min);
    q[i] = std::uniform_real_distribution<double>(mid - half, mid + half)(rng);
  }
  return q;
}

/// A /joint_states sample as a driver sends it: every joint by name, positions q, velocity
/// `qd1` [rad/s] at the first joint and 0 elsewhere.
inline JointStateSample joint_state(const RobotModel& robot, const std::vector<double>& q,
                                    double qd1, std::int64_t stamp_ns) {
  JointStateSample s;
  s.stamp_ns = stamp_ns;
  s.name_count = s.position_count = s.velocity_count = robot.dof();
  for (std::size_t i = 0; i < robot.dof(); ++i) {
    s.name[i] = robot.joints[i].name;
    s.position[i] = q[i];
    s.velocity[i] = i == 0 ? qd1 : 0.0;
  }
  return s;
}

}  // namespace cobot_guard::test
