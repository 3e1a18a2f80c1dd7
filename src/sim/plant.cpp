#include "sim/plant.hpp"

#include <algorithm>
#include <cmath>

namespace cobot_guard::sim {

RobotPlant::RobotPlant(std::vector<TrajectoryPoint> trajectory, const PlantParams& params)
    : traj_(std::move(trajectory)), params_(params) {
  const std::size_t n = traj_.empty() ? 0 : traj_.front().q.size();
  q_.assign(n, 0.0);
  qd_.assign(n, 0.0);
  q_ahead_.assign(n, 0.0);
  if (!traj_.empty())
    sample(0.0, q_);
}

void RobotPlant::on_scaling(double now_s, double scale) noexcept {
  commanded_ = std::isfinite(scale) ? std::clamp(scale, 0.0, 1.0) : 0.0;
  last_scaling_s_ = now_s;
}

void RobotPlant::sample(double s, std::vector<double>& q) const noexcept {
  if (s <= traj_.front().t_s) {
    q = traj_.front().q;
    return;
  }
  if (s >= traj_.back().t_s) {
    q = traj_.back().q;
    return;
  }
  const auto it = std::upper_bound(traj_.begin(), traj_.end(), s,
                                   [](double v, const TrajectoryPoint& p) { return v < p.t_s; });
  const TrajectoryPoint& b = *it;
  const TrajectoryPoint& a = *(it - 1);
  const double f = (s - a.t_s) / (b.t_s - a.t_s);
  for (std::size_t i = 0; i < q.size(); ++i)
    q[i] = a.q[i] + f * (b.q[i] - a.q[i]);
}

void RobotPlant::step(double now_s, double dt_s) noexcept {
  if (traj_.empty())
    return;
  // Fail safe: no fresh scaling, no motion.
  const bool fresh = last_scaling_s_ >= 0.0 && now_s - last_scaling_s_ <= params_.scaling_timeout_s;
  const double target = fresh ? commanded_ : 0.0;
  if (target < rate_) {
    rate_ = std::max(target, rate_ - params_.scale_decel_per_s * dt_s);
  } else {
    rate_ = std::min(target, rate_ + params_.scale_accel_per_s * dt_s);
  }
  const double end = traj_.back().t_s;
  double s = s_ + rate_ * dt_s;
  if (s >= end) {
    if (params_.loop && end > traj_.front().t_s) {
      s = traj_.front().t_s + std::fmod(s - traj_.front().t_s, end - traj_.front().t_s);
    } else {
      s = end;
      finished_ = true;
    }
  }
  const std::vector<double> before = q_;
  s_ = s;
  sample(s_, q_);
  // The velocity of the step's own motion: at the trajectory's end the last step moves part
  // of a step (its velocity says so, as the position change does), every later one none.
  for (std::size_t i = 0; i < q_.size(); ++i)
    qd_[i] = dt_s > 0 ? (q_[i] - before[i]) / dt_s : 0.0;
}

}  // namespace cobot_guard::sim
