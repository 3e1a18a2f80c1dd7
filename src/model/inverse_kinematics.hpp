#pragma once
/// Redundant inverse kinematics at velocity level (seed Ex.2.4):
///   qd = J# xd + (I - J# J) qd0,
/// with J the tool Jacobian (6 x n), J# its right pseudoinverse J^T (J J^T + lambda^2 I)^-1,
/// damped only near singularities, qd0 a null-space velocity that keeps the joints away from
/// their limits, then scaled uniformly so every joint respects its velocity limit and stays
/// within its position limits over the next step. Real-time safe: fixed-size, no allocation.

#include <Eigen/Core>
#include <span>

#include "model/dynamics.hpp"

namespace cobot_guard {

using Vector6 = Eigen::Matrix<double, 6, 1>;

struct IkParams {
  /// Damping starts when the smallest singular value of J falls below this [m/rad or m].
  double singular_threshold = 0.04;
  double damping_max = 0.04;     ///< lambda at a singularity (Nakamura-Hanafusa schedule)
  double null_space_gain = 1.0;  ///< k0 in qd0 = -k0 grad w(q) [1/s]
  double dt_s = 0.002;           ///< control period: position limits are kept over one step
};

struct IkResult {
  double scale = 1.0;      ///< uniform factor applied for the limits (1 = none)
  double sigma_min = 0.0;  ///< smallest singular value of J
  double lambda = 0.0;     ///< damping used
  bool ok = false;         ///< false: non-finite input or result (qd set to zero)
};

/// Joint-limit avoidance measure w(q) = 1/(2n) sum ((q_i - mid_i) / range_i)^2 (Liegeois).
[[nodiscard]] double joint_limit_measure(const RobotModel& model,
                                         std::span<const double> q) noexcept;

/// Solves for qd (size n) given the tool twist xd = [v; w] in B. Needs forward_kinematics at q.
[[nodiscard]] IkResult redundant_ik(const RobotModel& model, const RobotData& data,
                                    DynamicsData& dyn, std::span<const double> q, const Vector6& xd,
                                    const IkParams& params, std::span<double> qd) noexcept;

}  // namespace cobot_guard
