#include "guiding/impedance.hpp"

namespace cobot_guard {

double explicit_impedance_1dof(const Impedance1Dof& law, double M, double p, double v,
                               double f) noexcept {
  return M / law.M_d * (-law.k1 * p - law.k2 * v + f) - f;
}

void explicit_impedance_joint(const RobotModel& model, const RobotData& data, DynamicsData& dyn,
                              const JointImpedance& law, std::span<const double> q,
                              std::span<const double> qd, std::span<const double> tau_ext,
                              std::span<double> tau) noexcept {
  const std::size_t n = model.dof();
  const auto N = static_cast<Eigen::Index>(n);
  inertia_matrix(model, data, dyn);
  gravity_torques(model, data, dyn);
  coriolis_torques(model, data, dyn, qd);
  VectorXn y(N);
  for (std::size_t i = 0; i < n; ++i) {
    y[static_cast<Eigen::Index>(i)] =
        (-law.K[i] * (q[i] - law.q_0[i]) - law.D[i] * qd[i] + tau_ext[i]) / law.M_d[i];
  }
  dyn.tau = dyn.B * y;
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    tau[i] = dyn.tau[k] - tau_ext[i] + dyn.c[k] + dyn.g[k];
  }
}

}  // namespace cobot_guard
