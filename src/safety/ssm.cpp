#include "safety/ssm.hpp"

#include <algorithm>
#include <cmath>

namespace cobot_guard {

Stopping stopping_at(const StoppingModel& model, double v) noexcept {
  Stopping s;
  if (!std::isfinite(v) || v < 0.0)
    return s;
  if (model.kind == StoppingModel::Kind::kConstantDeceleration) {
    const double a = model.deceleration_m_per_s2;
    s.time_s = model.delay_s + v / a;
    s.distance_m = v * model.delay_s + v * v / (2.0 * a);
    s.known = true;
    return s;
  }
  const auto& vs = model.speed_m_per_s;
  if (vs.empty() || v > vs.back())
    return s;
  if (v <= vs.front()) {
    // Below the first measured speed: the first point bounds the stop from above.
    s.time_s = model.stopping_time_s.front();
    s.distance_m = model.stopping_distance_m.front();
    s.known = true;
    return s;
  }
  const auto it = std::upper_bound(vs.begin(), vs.end(), v);
  const std::size_t k = static_cast<std::size_t>(it - vs.begin());  // vs[k-1] < v <= vs[k]
  const double f = (v - vs[k - 1]) / (vs[k] - vs[k - 1]);
  s.time_s =
      model.stopping_time_s[k - 1] + f * (model.stopping_time_s[k] - model.stopping_time_s[k - 1]);
  s.distance_m = model.stopping_distance_m[k - 1] +
                 f * (model.stopping_distance_m[k] - model.stopping_distance_m[k - 1]);
  s.known = true;
  return s;
}

namespace {

SeparationTerms terms_with(const SsmParams& p, double v_R, double v_H, double T_r,
                           const Stopping& stop) noexcept {
  SeparationTerms t;
  t.v_H = v_H;
  t.T_r = T_r;
  t.T_s = stop.time_s;
  t.known = stop.known;
  t.S_h = v_H * (T_r + stop.time_s);
  t.S_r = v_R * T_r;
  t.S_s = stop.distance_m;
  t.C = p.intrusion_distance_m;
  t.Z_d = p.human_uncertainty_m;
  t.Z_r = p.robot_uncertainty_m;
  return t;
}

}  // namespace

SeparationTerms protective_separation(const SsmParams& p, double v_R,
                                      const SsmInputs& in) noexcept {
  const double v = std::max(0.0, v_R);  // moving away never earns distance
  const double T_r = p.reaction_time_s + std::max(0.0, in.monitor_latency_s);
  Stopping stop = stopping_at(p.stopping, v);
  if (in.v_allowed_m_per_s > 0.0 && stop.known &&
      p.stopping.kind == StoppingModel::Kind::kConstantDeceleration) {
    // Slowing to v_allowed only: the delay at full speed, then braking from v to v_allowed:
    // T = delay + (v - v_a) / a, S = v delay + (v^2 - v_a^2) / (2 a). (With stopping-table
    // data the full stop is kept: the table does not say how the speed falls.)
    const double va = std::min(v, in.v_allowed_m_per_s);
    const double a = p.stopping.deceleration_m_per_s2;
    stop.time_s = p.stopping.delay_s + (v - va) / a;
    stop.distance_m = v * p.stopping.delay_s + (v * v - va * va) / (2.0 * a);
  }
  if (in.v_H_m_per_s >= 0.0) {
    // Measured human speed, never below the configured floor.
    return terms_with(p, v, std::max(in.v_H_m_per_s, p.human_speed_floor_m_per_s), T_r, stop);
  }
  // ISO 13855: first with the close speed; if that distance exceeds the threshold, the walking
  // speed applies, but the distance is then at least the threshold.
  SeparationTerms close = terms_with(p, v, p.human_speed_close_m_per_s, T_r, stop);
  if (close.S_p() <= p.close_distance_m)
    return close;
  SeparationTerms walk = terms_with(p, v, p.human_speed_m_per_s, T_r, stop);
  walk.minimum_m = p.close_distance_m;
  return walk;
}

SsmVerdict ssm_scale(const SsmParams& p, const SsmInputs& in) noexcept {
  SsmVerdict v;
  const bool finite = std::isfinite(in.distance_m) && std::isfinite(in.v_R_nominal_m_per_s) &&
                      std::isfinite(in.v_H_m_per_s) && std::isfinite(in.monitor_latency_s) &&
                      std::isfinite(in.v_allowed_m_per_s);
  const double vR = std::max(0.0, in.v_R_nominal_m_per_s);
  // PFL: a speed at or below v_allowed is harmless at contact.
  const double alpha_contact = !finite || in.v_allowed_m_per_s <= 0.0 ? 0.0
                               : vR > 0.0 ? std::min(1.0, in.v_allowed_m_per_s / vR)
                                          : 1.0;
  v.at_alpha = protective_separation(p, 0.0, in);
  if (!finite || !v.at_alpha.known || in.distance_m < v.at_alpha.S_p()) {
    v.alpha = alpha_contact;
    v.violated = alpha_contact <= 0.0;
    v.contact_speed_binding = !v.violated;
    if (!v.violated)
      v.at_alpha = protective_separation(p, v.alpha * vR, in);
    return v;
  }
  const auto ok = [&](double alpha) {
    const SeparationTerms t = protective_separation(p, alpha * vR, in);
    return t.known && in.distance_m >= t.S_p();
  };
  if (ok(1.0)) {
    v.alpha = 1.0;
  } else {
    double lo = 0.0, hi = 1.0;  // ok(lo), !ok(hi)
    for (int i = 0; i < 40; ++i) {
      const double mid = 0.5 * (lo + hi);
      (ok(mid) ? lo : hi) = mid;
    }
    v.alpha = lo;
  }
  v.contact_speed_binding = alpha_contact > v.alpha;
  v.alpha = std::max(v.alpha, alpha_contact);
  v.at_alpha = protective_separation(p, v.alpha * vR, in);
  return v;
}

}  // namespace cobot_guard
