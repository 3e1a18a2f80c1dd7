#pragma once
/// Speed-and-separation monitoring law, ISO/TS 15066 5.5.4 (seed Ex.3.4 writes the simplified
/// form D(t0) - v_R (T_r + T_B) - v_H (T_r + T_B) >= S). Pure: no DDS, no geometry library.
///
///   S_p(t0) = S_h + S_r + S_s + C + Z_d + Z_r
///   S_h = v_H (T_r + T_s),  S_r = v_R T_r,  T_s the time the robot takes to stop, S_s the
///   distance its closest point travels towards the human meanwhile.
///
/// T_s belongs to the whole robot: the stopping model gives it at the tool speed v_T (its
/// data are measured at the tool), not at v_R, the component of the closest point's velocity
/// towards the human, which is 0 for an arm sweeping past a person who still walks in for the
/// whole stop. Under a path-consistent stop every point slows in proportion, so the closest
/// point covers S_s = v_R delay + v_R (T_s - delay) / 2 (constant deceleration), or the
/// table's distance scaled by v_R / v_T.
///
/// The speed scaling alpha is the largest value in [0, 1] such that the robot moving at
/// alpha times its nominal speed keeps D >= S_p.

#include "safety/safety_params.hpp"

namespace cobot_guard {

/// Stopping time and distance of the robot from speed v [m/s] at the monitored point.
struct Stopping {
  double time_s = 0.0;      ///< T_s
  double distance_m = 0.0;  ///< S_s
  bool known = false;       ///< false: v beyond the stopping data (treat as "cannot stop")
};

/// Constant deceleration: T_s = delay + v / a, S_s = v delay + v^2 / (2 a). Table: linear
/// interpolation between the measured speeds; beyond the last speed the stop is unknown
/// (a doubt: the scale is kept within the measured data). ISO 10218-1 Annex B style.
[[nodiscard]] Stopping stopping_at(const StoppingModel& model, double v_m_per_s) noexcept;

/// The smallest tool speed whose stop, by the model, lasts at least `braking_s` beyond the
/// model's delay (constant deceleration: a braking_s; table: the first speed whose stopping
/// time reaches braking_s, interpolated; beyond the table: a speed above its last, which the
/// model cannot answer). For a stop the joints make longer than the tool's data say: the law
/// takes the stopping time of the whole robot (issue 13 item 2).
[[nodiscard]] double tool_speed_for_braking_time(const StoppingModel& model,
                                                 double braking_s) noexcept;

/// Terms of one S_p evaluation, for the status and for tests.
struct SeparationTerms {
  double S_h = 0.0, S_r = 0.0, S_s = 0.0, C = 0.0, Z_d = 0.0, Z_r = 0.0;
  /// The reaction lag of a new scale: (v_H + v_lag) lag_s (SsmInputs), 0 for a stop decided now.
  double S_l = 0.0;
  double v_H = 0.0;  ///< human speed used [m/s]
  double T_r = 0.0;  ///< reaction time used, monitor latency included [s]
  double T_s = 0.0;
  double minimum_m = 0.0;  ///< ISO 13855: with the walking speed, S_p is at least this
  bool known = false;      ///< false when the stopping model cannot answer
  [[nodiscard]] double S_p() const noexcept {
    // The ISO 13855 minimum bounds the separation of a stop; the lag comes on top of it.
    const double sum = S_h + S_r + S_s + C + Z_d + Z_r;
    return (sum > minimum_m ? sum : minimum_m) + S_l;
  }
};

/// Inputs of the law at one instant.
struct SsmInputs {
  double distance_m = 0.0;           ///< D: minimum human-robot distance
  double v_R_nominal_m_per_s = 0.0;  ///< robot speed towards the human at full scale (>= 0)
  /// Speed of the tool at full scale, for the stopping time; < 0: take v_R (a robot whose
  /// closest point is its tool moving straight at the human) [m/s].
  double v_tool_nominal_m_per_s = -1.0;
  double v_H_m_per_s = -1.0;  ///< measured human speed towards the robot; < 0: ISO 13855 constants
  double monitor_latency_s = 0.0;  ///< added to T_r
  /// Power-and-force limiting combined with SSM (Lucci et al., RA-L 2020): the robot need only
  /// be able to slow to this speed before contact, not to zero (0: plain SSM) [m/s].
  double v_allowed_m_per_s = 0.0;
  /// A scale chosen now takes effect only after the robot's reaction to it (the cell's
  /// reaction_time_s), during which the robot keeps its present speed towards the human,
  /// v_lag, and the human comes on at v_H: the separation the new speed needs is that much
  /// larger, S_l = (v_H + v_lag) lag_s, added to S_p of the stop at the new speed (the ISO
  /// 13855 rule picks v_H on that S_p alone: taken on the sum, the lag pushed sums just under
  /// 0.5 m over it, to v_H 1.6 and the 0.5 m floor, and was swallowed, review); under the ISO
  /// constants S_l takes the larger of the two speeds, so S_p never falls with v.
  /// 0 for S_p of a stop decided now [s].
  double lag_s = 0.0;
  double v_lag_m_per_s = 0.0;  ///< the robot's speed towards the human until then [m/s]
};

/// S_p for the robot moving at v_R [m/s] towards the human with its tool at v_T [m/s] (< 0: v_R;
/// never below v_R). Without a measured human speed,
/// the ISO 13855 rule: v_H = human_speed_close when the result is at most close_distance, else
/// human_speed with S_p at least close_distance. A measured v_H is used, but never below
/// human_speed_floor.
[[nodiscard]] SeparationTerms protective_separation(const SsmParams& p, double v_R_m_per_s,
                                                    const SsmInputs& in,
                                                    double v_T_m_per_s = -1.0) noexcept;

/// Result of the law.
struct SsmVerdict {
  double alpha = 0.0;                  ///< speed scaling in [0, 1]
  SeparationTerms at_alpha;            ///< S_p at the returned alpha
  bool violated = false;               ///< D < S_p even at alpha = 0: protective stop
  bool contact_speed_binding = false;  ///< alpha is the PFL contact-speed bound v_a / v_R
};

/// Largest alpha in [0, 1] with D >= S_p(alpha v_R_nominal); S_p never decreases with alpha,
/// so bisection finds it (to 1e-9). Returns alpha = 0 when even a standstill does not meet
/// the inequality, violated when it does not without the reaction lag either (a standstill
/// too close now: a protective stop), or when an input is not finite.
/// With v_allowed > 0 (SSM combined with PFL) S_s and T_s are those of slowing from alpha v_R
/// to v_allowed only (constant deceleration; a stopping table keeps the full stop), and a speed
/// alpha v_R <= v_allowed is admissible at any distance (a contact at that speed stays within the
/// body region's limit): alpha = max(alpha_SSM', min(1, v_allowed / v_R)). The verdict is violated
/// only when v_allowed is 0.
[[nodiscard]] SsmVerdict ssm_scale(const SsmParams& p, const SsmInputs& in) noexcept;

/// Whether ssm_scale(p, in) would give at least `alpha` > 0 without violation, at the cost of
/// one S_p evaluation instead of a bisection: the law over many robot-human pairs needs the full
/// verdict only for a pair that may lower the smallest alpha so far. False for alpha <= 0 or
/// non-finite inputs (judge those in full).
[[nodiscard]] bool ssm_permits(const SsmParams& p, const SsmInputs& in, double alpha) noexcept;

}  // namespace cobot_guard
