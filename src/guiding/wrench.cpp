#include "guiding/wrench.hpp"

#include <cmath>

namespace cobot_guard {

namespace {
Eigen::Vector3d deadband(const Eigen::Vector3d& v, double width) noexcept {
  const double n = v.norm();
  if (n <= width || n == 0.0)
    return Eigen::Vector3d::Zero();
  return v * ((n - width) / n);
}
}  // namespace

Wrench tool_gravity_S(const WrenchParams& params, const Eigen::Matrix3d& R_BS,
                      const Eigen::Vector3d& g_B) noexcept {
  Wrench w;
  w.force = R_BS.transpose() * (params.tool_mass_kg * g_B);
  w.torque = params.p_SC.cross(w.force);
  return w;
}

WrenchFault check_wrench(const WrenchParams& params, const Wrench& raw_S) noexcept {
  if (!raw_S.force.allFinite() || !raw_S.torque.allFinite())
    return WrenchFault::kNonFinite;
  if (raw_S.force.norm() > params.max_force_n || raw_S.torque.norm() > params.max_torque_n_m)
    return WrenchFault::kImplausible;
  return WrenchFault::kNone;
}

bool tare_plausible(const WrenchParams& params, const Wrench& raw_S, const Eigen::Isometry3d& X_BS,
                    const Eigen::Vector3d& g_B) noexcept {
  const Wrench g = tool_gravity_S(params, X_BS.linear(), g_B);
  const double f = (raw_S.force - g.force).norm(), tau = (raw_S.torque - g.torque).norm();
  return std::isfinite(f) && std::isfinite(tau) && f <= params.tare_max_force_n &&
         tau <= params.tare_max_torque_n_m;
}

void tare(const WrenchParams& params, WrenchData& data, const Wrench& raw_S,
          const Eigen::Isometry3d& X_BS, const Eigen::Vector3d& g_B) noexcept {
  const Wrench g = tool_gravity_S(params, X_BS.linear(), g_B);
  data.bias_S.force = raw_S.force - g.force;
  data.bias_S.torque = raw_S.torque - g.torque;
  data.filtered_B.setZero();
  data.output_B.setZero();
  data.primed = true;  // the filter starts from the tared zero, not from a jump
}

const Vector6d& process_wrench(const WrenchParams& params, WrenchData& data, const Wrench& raw_S,
                               const Eigen::Isometry3d& X_BS, const Eigen::Vector3d& p_BT,
                               const Eigen::Vector3d& g_B) noexcept {
  const Eigen::Matrix3d& R_BS = X_BS.linear();
  const Wrench g = tool_gravity_S(params, R_BS, g_B);
  const Eigen::Vector3d f_S = raw_S.force - g.force - data.bias_S.force;
  const Eigen::Vector3d tau_S = raw_S.torque - g.torque - data.bias_S.torque;
  // To the tool centre point, in B: tau_T = tau_S + (p_S - p_T) x f.
  const Eigen::Vector3d f_B = R_BS * f_S;
  const Eigen::Vector3d p_TS_B = X_BS.translation() - p_BT;
  Vector6d u;
  u.head<3>() = f_B;
  u.tail<3>() = R_BS * tau_S + p_TS_B.cross(f_B);
  if (params.cutoff_hz > 0.0 && data.primed) {
    const double k = 1.0 - std::exp(-2.0 * M_PI * params.cutoff_hz * params.dt_s);
    data.filtered_B += k * (u - data.filtered_B);
  } else {
    data.filtered_B = u;
    data.primed = true;
  }
  data.output_B.head<3>() = deadband(data.filtered_B.head<3>(), params.deadband_force_n);
  data.output_B.tail<3>() = deadband(data.filtered_B.tail<3>(), params.deadband_torque_n_m);
  return data.output_B;
}

}  // namespace cobot_guard
