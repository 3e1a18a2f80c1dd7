#include "safety/ssm.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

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
  // The first row at or above v (lower_bound: at v == vs.back() upper_bound would point past
  // the table, a read beyond it that ASan found).
  const auto it = std::lower_bound(vs.begin(), vs.end(), v);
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
                           const Stopping& stop, const SsmInputs& in, double v_H_lag) noexcept {
  SeparationTerms t;
  t.S_l = (v_H_lag + std::max(0.0, in.v_lag_m_per_s)) * std::max(0.0, in.lag_s);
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

double tool_speed_for_braking_time(const StoppingModel& model, double braking_s) noexcept {
  if (!(braking_s > 0.0))
    return 0.0;
  if (model.kind == StoppingModel::Kind::kConstantDeceleration)
    return model.deceleration_m_per_s2 * braking_s;
  const auto& vs = model.speed_m_per_s;
  const auto& ts = model.stopping_time_s;
  if (vs.empty())
    return std::numeric_limits<double>::infinity();
  if (braking_s <= ts.front())
    return 0.0;
  for (std::size_t k = 1; k < vs.size(); ++k) {
    if (ts[k] >= braking_s) {
      const double f = ts[k] > ts[k - 1] ? (braking_s - ts[k - 1]) / (ts[k] - ts[k - 1]) : 1.0;
      return vs[k - 1] + f * (vs[k] - vs[k - 1]);
    }
  }
  return std::nextafter(vs.back(), std::numeric_limits<double>::infinity());
}

SeparationTerms protective_separation(const SsmParams& p, double v_R, const SsmInputs& in,
                                      double v_T) noexcept {
  const double v = std::max(0.0, v_R);  // moving away never earns distance
  // The tool is at least as fast as the closest point's approach would need (v_T >= v_R keeps
  // the old, point-at-the-tool case exact and never makes the stop shorter).
  const double vt = std::max(v, std::isfinite(v_T) ? v_T : v);
  const double T_r = p.reaction_time_s + std::max(0.0, in.monitor_latency_s);
  Stopping stop = stopping_at(p.stopping, vt);
  const double share = vt > 0.0 ? v / vt : 1.0;  // the closest point's part of the tool speed
  if (stop.known && p.stopping.kind == StoppingModel::Kind::kConstantDeceleration) {
    const double a = p.stopping.deceleration_m_per_s2;
    const double delay = p.stopping.delay_s;
    // Slowing to v_allowed at the closest point only (PFL), else to a stop: the tool brakes at
    // a from v_T to v_T v_a / v_R after the delay, every point in proportion:
    // T = delay + v_T (1 - v_a / v_R) / a, S = v_R delay + (v_R + v_a) / 2 (T - delay).
    // With v_T = v_R: T = delay + (v - v_a) / a, S = v delay + (v^2 - v_a^2) / (2 a).
    const double va = in.v_allowed_m_per_s > 0.0 ? std::min(v, in.v_allowed_m_per_s) : 0.0;
    const double brake = v > 0.0 ? vt * (1.0 - va / v) / a : vt / a;
    stop.time_s = delay + brake;
    stop.distance_m = v * delay + 0.5 * (v + va) * brake;
  } else if (stop.known) {
    // Table data (measured at the tool): the full stop, the distance in the closest point's
    // share. The table does not say how the speed falls, so PFL keeps the full stop.
    stop.distance_m *= share;
  }
  if (in.v_H_m_per_s >= 0.0) {
    // Measured human speed, never below the configured floor.
    const double v_H = std::max(in.v_H_m_per_s, p.human_speed_floor_m_per_s);
    return terms_with(p, v, v_H, T_r, stop, in, v_H);
  }
  // ISO 13855: first with the close speed; if that distance exceeds the threshold, the walking
  // speed applies, but the distance is then at least the threshold. The rule picks v_H on the
  // stop's S_p; the lag takes the larger speed whichever applies (with the branch's speed S_p
  // fell by 0.4 x lag_s where the rule switches, and the pruning's bound at the largest speed
  // failed: review).
  const double v_H_lag = p.iso_human_speed_max_m_per_s();
  SeparationTerms close = terms_with(p, v, p.human_speed_close_m_per_s, T_r, stop, in, v_H_lag);
  if (close.S_p() - close.S_l <= p.close_distance_m)  // the stop's S_p, without the lag
    return close;
  SeparationTerms walk = terms_with(p, v, p.human_speed_m_per_s, T_r, stop, in, v_H_lag);
  walk.minimum_m = p.close_distance_m;
  return walk;
}

namespace {

bool finite_inputs(const SsmInputs& in) noexcept {
  return std::isfinite(in.distance_m) && std::isfinite(in.v_R_nominal_m_per_s) &&
         std::isfinite(in.v_H_m_per_s) && std::isfinite(in.monitor_latency_s) &&
         std::isfinite(in.v_allowed_m_per_s) && std::isfinite(in.lag_s) &&
         std::isfinite(in.v_lag_m_per_s);
}

/// PFL: a speed at or below v_allowed is harmless at contact: the scale that keeps the pair's
/// speed there.
double contact_alpha(const SsmInputs& in, bool finite) noexcept {
  const double vR = std::max(0.0, in.v_R_nominal_m_per_s);
  return !finite || in.v_allowed_m_per_s <= 0.0 ? 0.0
         : vR > 0.0                             ? std::min(1.0, in.v_allowed_m_per_s / vR)
                                                : 1.0;
}

double tool_at(const SsmInputs& in, double alpha) noexcept {
  return in.v_tool_nominal_m_per_s >= 0.0 ? alpha * in.v_tool_nominal_m_per_s : -1.0;
}

/// The separation holds at scale alpha.
bool holds_at(const SsmParams& p, const SsmInputs& in, double alpha) noexcept {
  const double vR = std::max(0.0, in.v_R_nominal_m_per_s);
  const SeparationTerms t = protective_separation(p, alpha * vR, in, tool_at(in, alpha));
  return t.known && in.distance_m >= t.S_p();
}

}  // namespace

bool ssm_permits(const SsmParams& p, const SsmInputs& in, double alpha) noexcept {
  const bool finite = finite_inputs(in);
  if (!(alpha > 0.0) || !finite || !std::isfinite(in.v_tool_nominal_m_per_s))
    return false;
  if (contact_alpha(in, finite) >= alpha)
    return true;
  const SeparationTerms at_rest = protective_separation(p, 0.0, in, 0.0);
  if (!at_rest.known || in.distance_m < at_rest.S_p())
    return false;  // ssm_scale gives the contact alpha alone there, below alpha
  return holds_at(p, in, std::min(alpha, 1.0));
}

SsmVerdict ssm_scale(const SsmParams& p, const SsmInputs& in) noexcept {
  SsmVerdict v;
  const bool finite = finite_inputs(in);
  const double vR = std::max(0.0, in.v_R_nominal_m_per_s);
  const double alpha_contact = contact_alpha(in, finite);
  const double vT = in.v_tool_nominal_m_per_s;
  v.at_alpha = protective_separation(p, 0.0, in, 0.0);
  if (!finite || !std::isfinite(vT) || !v.at_alpha.known || in.distance_m < v.at_alpha.S_p()) {
    v.alpha = alpha_contact;
    // Too close to start within the reaction lag, but not for a standstill now: scale 0, no
    // protective stop.
    SsmInputs now = in;
    now.lag_s = 0.0;
    const SeparationTerms at_rest_now = protective_separation(p, 0.0, now, 0.0);
    const bool too_close_now = !finite || !at_rest_now.known || in.distance_m < at_rest_now.S_p();
    if (alpha_contact <= 0.0 && !too_close_now && std::isfinite(vT))
      return v;  // alpha 0, at_alpha at standstill
    v.violated = alpha_contact <= 0.0 || !std::isfinite(vT);
    v.contact_speed_binding = !v.violated;
    if (v.violated)
      v.alpha = 0.0;
    else
      v.at_alpha = protective_separation(p, v.alpha * vR, in, tool_at(in, v.alpha));
    return v;
  }
  const auto ok = [&](double alpha) { return holds_at(p, in, alpha); };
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
  v.at_alpha = protective_separation(p, v.alpha * vR, in, tool_at(in, v.alpha));
  return v;
}

}  // namespace cobot_guard
