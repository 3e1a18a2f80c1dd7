#include "sim/plant.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace cobot_guard::sim {

namespace {
/// The share of the joints' acceleration limit the rate may rise at (the rest is for the joints'
/// own tracking of the path).
constexpr double kRiseShare = 0.9;
}  // namespace

RobotPlant::RobotPlant(std::vector<TrajectoryPoint> trajectory, const PlantParams& params)
    : traj_(std::move(trajectory)), params_(params) {
  const std::size_t n = traj_.empty() ? 0 : traj_.front().q.size();
  q_.assign(n, 0.0);
  qd_.assign(n, 0.0);
  if (!traj_.empty())
    sample(0.0, q_);
  path_q_ = q_;
  // Each interior waypoint's change of nominal joint velocity, |q'_after - q'_before| per joint:
  // the robot may cross it only as slowly as makes that change within its limits (a reversal,
  // twice the speed, is a stop; a slight bend costs little).
  jump_.assign(traj_.size(), std::vector<double>(n, 0.0));
  for (std::size_t k = 1; k + 1 < traj_.size(); ++k) {
    const TrajectoryPoint &a = traj_[k - 1], &b = traj_[k], &c = traj_[k + 1];
    for (std::size_t j = 0; j < n; ++j) {
      const double before = b.t_s > a.t_s ? (b.q[j] - a.q[j]) / (b.t_s - a.t_s) : 0.0;
      const double after = c.t_s > b.t_s ? (c.q[j] - b.q[j]) / (c.t_s - b.t_s) : 0.0;
      jump_[k][j] = std::abs(after - before);
    }
  }
}

double RobotPlant::corner_rate(std::size_t k, double dt_s) const noexcept {
  if (k + 1 >= traj_.size())
    return 0.0;  // the end (or the turn back to the start of a loop): at rest
  double cap = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < jump_[k].size() && j < params_.joint_accel_max.size(); ++j) {
    if (jump_[k][j] > 0.0)
      cap = std::min(cap, params_.joint_accel_max[j] * dt_s / jump_[k][j]);
  }
  return cap;
}

void RobotPlant::on_scaling(double now_s, double scale) noexcept {
  const double s = std::isfinite(scale) ? std::clamp(scale, 0.0, 1.0) : 0.0;
  if (params_.command_delay_s <= 0.0) {
    commanded_ = s;
    last_scaling_s_ = now_s;
    return;
  }
  pending_.push_back({now_s + params_.command_delay_s, s});
}

double RobotPlant::joint_rate_limit(double s) const noexcept {
  double limit = std::numeric_limits<double>::infinity();
  if (params_.joint_accel_max.empty() || traj_.size() < 2)
    return limit;
  auto it = std::upper_bound(traj_.begin(), traj_.end(), s,
                             [](double v, const TrajectoryPoint& p) { return v < p.t_s; });
  if (it == traj_.begin())
    ++it;
  if (it == traj_.end())
    --it;
  const TrajectoryPoint& b = *it;
  const TrajectoryPoint& a = *(it - 1);
  const double T = b.t_s - a.t_s;
  for (std::size_t j = 0; j < a.q.size() && j < params_.joint_accel_max.size(); ++j) {
    const double q_rate = T > 0.0 ? std::abs(b.q[j] - a.q[j]) / T : 0.0;
    if (q_rate > 0.0)
      limit = std::min(limit, params_.joint_accel_max[j] / q_rate);
  }
  return limit;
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

double RobotPlant::rate_fall_limit_per_s() const noexcept {
  const double joints = joint_rate_limit(s_);
  return params_.scale_decel_per_s > 0.0 ? std::min(params_.scale_decel_per_s, joints) : joints;
}

double RobotPlant::rate_rise_limit_per_s() const noexcept {
  return std::min(params_.scale_accel_per_s, joint_rate_limit(s_));
}

void RobotPlant::step(double now_s, double dt_s) noexcept {
  if (traj_.empty())
    return;
  // The controller takes a scaling once its delay has passed (in the order received).
  std::size_t applied = 0;
  while (applied < pending_.size() && pending_[applied].apply_s <= now_s - dt_s + 1e-12) {
    commanded_ = pending_[applied].scale;
    last_scaling_s_ = pending_[applied].apply_s;
    ++applied;
  }
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(applied));
  // Fail safe: no fresh scaling, no motion.
  const bool fresh = last_scaling_s_ >= 0.0 && now_s - last_scaling_s_ <= params_.scaling_timeout_s;
  const double target = fresh ? commanded_ : 0.0;
  const double joints = joint_rate_limit(s_);
  const double decel = rate_fall_limit_per_s();
  if (target < rate_) {
    rate_ = std::max(target, rate_ - decel * dt_s);
  } else {
    // Rising, the rate keeps a tenth of the joints' limit to spare, for the joints to work off
    // what they lag behind the path (braking uses the whole limit: it is the robot's stop).
    rate_ =
        std::min(target, rate_ + std::min(params_.scale_accel_per_s, kRiseShare * joints) * dt_s);
  }
  // Cross each waypoint ahead no faster than its corner rate: the largest rate from which
  // braking by decel dt a step still gets there at that rate (the steps advance r dt,
  // (r - decel dt) dt, ...: (r^2 - r_c^2) / (2 decel) + r dt / 2 in all). A waypoint whose
  // corner rate is below one step's braking is a stop: the robot lands on it at rest, and
  // nothing beyond it matters yet.
  // On a segment where no joint moves (a hold) the rate is free (decel infinite): it is then
  // only capped on the step that crosses the next waypoint.
  double stop_at = traj_.back().t_s;
  const bool finite = decel > 0.0 && std::isfinite(decel);
  const double h = finite ? 0.5 * decel * dt_s : 0.0;
  auto it = std::upper_bound(traj_.begin(), traj_.end(), s_,
                             [](double v, const TrajectoryPoint& p) { return v < p.t_s; });
  for (; it != traj_.end(); ++it) {
    const std::size_t k = static_cast<std::size_t>(it - traj_.begin());
    const double r_c = corner_rate(k, dt_s);
    if (std::isfinite(r_c)) {
      if (finite)
        rate_ = std::min(rate_, std::sqrt(h * h + r_c * r_c + 2.0 * decel * (it->t_s - s_)) - h);
      else if (s_ + rate_ * dt_s >= it->t_s && r_c > 0.0)
        rate_ = std::min(rate_, r_c);  // (into the end from a hold: nothing moves, no cap)
    }
    if (r_c <= 0.0 || (finite && r_c <= decel * dt_s)) {
      stop_at = it->t_s;
      break;
    }
    if (!finite)
      break;  // the next waypoint is the only one a free rate must mind this step
  }
  // One step at rest on a stop waypoint: the joints pass through zero velocity there, not from
  // +decel dt to -decel dt within a step.
  if (resting_) {
    rate_ = 0.0;
    resting_ = false;
  }
  const double end = traj_.back().t_s;
  double s = s_ + rate_ * dt_s;
  step_rate_ = rate_;
  // Land at rest on a stop (the end too when looping: the turn back to the start).
  if (s >= stop_at && (stop_at < end || params_.loop)) {
    step_rate_ = dt_s > 0.0 ? (stop_at - s_) / dt_s : 0.0;  // the landing step still moves
    s = stop_at;
    rate_ = 0.0;
    resting_ = true;
  }
  if (s >= end) {
    if (params_.loop && end > traj_.front().t_s) {
      s = traj_.front().t_s + std::fmod(s - traj_.front().t_s, end - traj_.front().t_s);
    } else {
      s = end;
      finished_ = true;
    }
  }
  s_ = s;
  path_prev_ = path_q_;  // the same size: no allocation after the first step
  sample(s_, path_q_);
  // The joints follow the path within their acceleration limits: each takes the path's own
  // velocity of the step plus a correction of its lag behind the path (time constant
  // kTrackTauS), its change from the last step's velocity at most a_j dt. Crossing a corner
  // mixes two segments' velocities within a step and the rate falls at the joint's limit, so a
  // lag of a few mrad builds up there; it is worked off with the tenth of the limit the rising
  // rate leaves to spare (a catching-up that closed the whole lag in one step swung the joint
  // for ever: second review; one without a spare drifted off at low limits: third). The
  // velocity is the step's own motion: at the trajectory's end the last step moves part of a
  // step, every later one none.
  constexpr double kTrackTauS = 0.02;
  for (std::size_t i = 0; i < q_.size(); ++i) {
    double qd = dt_s > 0.0
                    ? (path_q_[i] - path_prev_[i]) / dt_s + (path_prev_[i] - q_[i]) / kTrackTauS
                    : 0.0;
    if (i < params_.joint_accel_max.size() && dt_s > 0.0) {
      const double lim = params_.joint_accel_max[i] * dt_s;
      qd = std::clamp(qd, qd_[i] - lim, qd_[i] + lim);
    }
    const double dq = qd * dt_s;
    q_[i] += dq;
    qd_[i] = qd;
  }
}

}  // namespace cobot_guard::sim
