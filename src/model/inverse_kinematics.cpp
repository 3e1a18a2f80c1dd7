#include "model/inverse_kinematics.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace cobot_guard {

double joint_limit_measure(const RobotModel& model, std::span<const double> q) noexcept {
  const std::size_t n = model.dof();
  double w = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const JointModel& j = model.joints[i];
    const double mid = 0.5 * (j.position_min + j.position_max);
    const double range = j.position_max - j.position_min;
    w += (q[i] - mid) * (q[i] - mid) / (range * range);
  }
  return w / (2.0 * static_cast<double>(n));
}

IkResult redundant_ik(const RobotModel& model, const RobotData& data, DynamicsData& dyn,
                      std::span<const double> q, const Vector6& xd, const IkParams& params,
                      std::span<double> qd) noexcept {
  const std::size_t n = model.dof();
  const auto N = static_cast<Eigen::Index>(n);
  IkResult r;
  std::fill(qd.begin(), qd.end(), 0.0);
  if (!xd.allFinite())
    return r;
  point_jacobian(model, data, n, data.X_BT.translation(), dyn.J);
  const Matrix6Xn& J = dyn.J;
  const Eigen::Matrix<double, 6, 6> JJt = J * J.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(JJt, Eigen::EigenvaluesOnly);
  r.sigma_min = std::sqrt(std::max(0.0, eig.eigenvalues()[0]));
  // Damped least squares near singularities: lambda^2 = (1 - (s/eps)^2) lambda_max^2 below eps.
  const double eps = params.singular_threshold;
  const double ratio = r.sigma_min / eps;
  r.lambda = r.sigma_min < eps ? params.damping_max * std::sqrt(1.0 - ratio * ratio) : 0.0;
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(
      JJt + r.lambda * r.lambda * Eigen::Matrix<double, 6, 6>::Identity());
  // Task part: J# xd = J^T (J J^T + lambda^2 I)^-1 xd.
  VectorXn qd_task = J.transpose() * ldlt.solve(xd);
  // Null-space part: (I - J# J) qd0 with qd0 = -k0 grad w.
  VectorXn qd0(N);
  for (std::size_t i = 0; i < n; ++i) {
    const JointModel& j = model.joints[i];
    const double mid = 0.5 * (j.position_min + j.position_max);
    const double range = j.position_max - j.position_min;
    qd0[static_cast<Eigen::Index>(i)] =
        -params.null_space_gain * (q[i] - mid) / (static_cast<double>(n) * range * range);
  }
  const Vector6 Jqd0 = J * qd0;
  VectorXn qd_all = qd_task + qd0 - J.transpose() * ldlt.solve(Jqd0);
  // One uniform scale for velocity limits and for the position limits over the next step,
  // so the joint motion keeps its direction (the task is followed more slowly, not elsewhere).
  double scale = 1.0;
  for (std::size_t i = 0; i < n; ++i) {
    const JointModel& j = model.joints[i];
    const double v = qd_all[static_cast<Eigen::Index>(i)];
    if (std::abs(v) > j.velocity_max)
      scale = std::min(scale, j.velocity_max / std::abs(v));
    const double room = v > 0 ? j.position_max - q[i] : q[i] - j.position_min;
    if (v != 0.0 && std::abs(v) * params.dt_s > room) {
      scale = std::min(scale, std::max(0.0, room) / (std::abs(v) * params.dt_s));
    }
  }
  qd_all *= scale;
  r.scale = scale;
  if (!qd_all.allFinite())
    return r;
  for (std::size_t i = 0; i < n; ++i)
    qd[i] = qd_all[static_cast<Eigen::Index>(i)];
  r.ok = true;
  return r;
}

}  // namespace cobot_guard
