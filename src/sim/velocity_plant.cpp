#include "sim/velocity_plant.hpp"

#include <algorithm>
#include <cmath>

namespace cobot_guard::sim {

VelocityPlant::VelocityPlant(std::vector<double> q0, const VelocityPlantParams& params)
    : params_(params), q_(std::move(q0)) {
  qd_.assign(q_.size(), 0.0);
  q_ref_ = q_;
  cmd_.assign(q_.size(), 0.0);
}

void VelocityPlant::on_command(double now_s, const std::vector<double>& qd_cmd) noexcept {
  bool ok = qd_cmd.size() == cmd_.size();
  for (std::size_t i = 0; ok && i < qd_cmd.size(); ++i)
    ok = std::isfinite(qd_cmd[i]);
  for (std::size_t i = 0; i < cmd_.size(); ++i)
    cmd_[i] = ok ? qd_cmd[i] : 0.0;
  last_command_s_ = now_s;
}

void VelocityPlant::step(double now_s, double dt_s) noexcept {
  const bool fresh = last_command_s_ >= 0.0 && now_s - last_command_s_ <= params_.command_timeout_s;
  const double decay = std::exp(-2.0 * M_PI * params_.bandwidth_hz * dt_s);
  for (std::size_t i = 0; i < q_.size(); ++i) {
    if (fresh)
      q_ref_[i] += cmd_[i] * dt_s;
    const double before = q_[i];
    q_[i] = q_ref_[i] + (q_[i] - q_ref_[i]) * decay;
    qd_[i] = dt_s > 0.0 ? (q_[i] - before) / dt_s : 0.0;
  }
}

}  // namespace cobot_guard::sim
