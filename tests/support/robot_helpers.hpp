#pragma once
/// Random joint configurations for the property tests (header-only).

#include <random>
#include <vector>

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

}  // namespace cobot_guard::test
