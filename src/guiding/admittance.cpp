#include "guiding/admittance.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>

namespace cobot_guard {

AdmittanceModel make_admittance(const AdmittanceParams& params) {
  if (!(params.dt_s > 0.0) || !std::isfinite(params.dt_s))
    throw std::invalid_argument("admittance dt_s must be > 0");
  AdmittanceModel m;
  m.dt_s = params.dt_s;
  for (std::size_t i = 0; i < 6; ++i) {
    const AdmittanceAxis& a = params.axes[i];
    m.enabled[i] = a.enabled;
    if (!a.enabled) {
      m.Ad[i].setZero();
      m.bd[i].setZero();
      continue;
    }
    if (!(a.mass > 0.0) || !std::isfinite(a.mass) || !(a.damping >= 0.0) ||
        !std::isfinite(a.damping) || !(a.stiffness >= 0.0) || !std::isfinite(a.stiffness)) {
      throw std::invalid_argument("admittance axis " + std::to_string(i) +
                                  ": mass must be > 0, damping and stiffness >= 0");
    }
    // exp([A b; 0 0] dt) = [Ad bd; 0 1]
    Eigen::Matrix3d aug = Eigen::Matrix3d::Zero();
    aug(0, 1) = 1.0;
    aug(1, 0) = -a.stiffness / a.mass;
    aug(1, 1) = -a.damping / a.mass;
    aug(1, 2) = 1.0 / a.mass;
    const Eigen::Matrix3d e = (aug * params.dt_s).exp();
    m.Ad[i] = e.topLeftCorner<2, 2>();
    m.bd[i] = e.topRightCorner<2, 1>();
  }
  return m;
}

void admittance_reset(AdmittanceData& data) noexcept {
  data.x.setZero();
  data.xd.setZero();
}

const Vector6d& admittance_step(const AdmittanceModel& model, AdmittanceData& data,
                                const Vector6d& f) noexcept {
  for (Eigen::Index i = 0; i < 6; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!model.enabled[k]) {
      data.x[i] = 0.0;
      data.xd[i] = 0.0;
      continue;
    }
    const Eigen::Vector2d z(data.x[i], data.xd[i]);
    const Eigen::Vector2d next = model.Ad[k] * z + model.bd[k] * f[i];
    data.x[i] = next[0];
    data.xd[i] = next[1];
  }
  return data.xd;
}

}  // namespace cobot_guard
