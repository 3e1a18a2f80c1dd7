// Speed-and-separation law (ISO/TS 15066 5.5.4): worked examples by hand, the closed form of
// the constant-deceleration case, and properties on seeded random inputs.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "monitor/monitor.hpp"
#include "safety/ssm.hpp"
#include "support/test_support.hpp"

namespace cg = cobot_guard;

namespace {

cg::SsmParams params() {
  cg::SsmParams p;
  p.human_speed_m_per_s = 1.6;
  p.human_speed_close_m_per_s = 2.0;
  p.close_distance_m = 0.5;
  p.human_speed_floor_m_per_s = 0.8;
  p.reaction_time_s = 0.1;
  p.intrusion_distance_m = 0.0;
  p.human_uncertainty_m = 0.05;
  p.robot_uncertainty_m = 0.01;
  p.stopping.kind = cg::StoppingModel::Kind::kConstantDeceleration;
  p.stopping.deceleration_m_per_s2 = 2.5;
  p.stopping.delay_s = 0.02;
  return p;
}

cg::SsmInputs inputs(double D, double vR) {
  cg::SsmInputs in;
  in.distance_m = D;
  in.v_R_nominal_m_per_s = vR;
  return in;
}

}  // namespace

// v_R = 0.5 m/s: T_s = 0.02 + 0.5/2.5 = 0.22 s, S_s = 0.5*0.02 + 0.25/5 = 0.06 m.
// With v_H = 2.0: S_h = 2.0 (0.1 + 0.22) = 0.64, total 0.64 + 0.05 + 0.06 + 0.06 = 0.81 > 0.5,
// so v_H = 1.6: S_h = 0.512, S_p = 0.512 + 0.05 + 0.06 + 0.05 + 0.01 = 0.682 m.
TEST(Separation, WorkedExampleWalkingSpeed) {
  const cg::SeparationTerms t = cg::protective_separation(params(), 0.5, inputs(1.0, 0.5));
  ASSERT_TRUE(t.known);
  EXPECT_DOUBLE_EQ(t.v_H, 1.6);
  EXPECT_NEAR(t.T_s, 0.22, 1e-12);
  EXPECT_NEAR(t.S_s, 0.06, 1e-12);
  EXPECT_NEAR(t.S_h, 0.512, 1e-12);
  EXPECT_NEAR(t.S_r, 0.05, 1e-12);
  EXPECT_NEAR(t.S_p(), 0.682, 1e-12);
}

// The whole robot stops, not only its closest point: an arm sweeping past the person (v_R = 0
// towards them) with its tool at 1.0 m/s takes T_s = 0.02 + 1.0/2.5 = 0.42 s to stop, while the
// person walks in: S_h = 1.6 (0.1 + 0.42) = 0.832, S_r = S_s = 0, S_p = 0.832 + 0.06 = 0.892 m.
// (Taking T_s at v_R, 0.02 s, gave 0.252 m: a 2.2 m/s runner was hit by the moving arm in the
// fast_approach_measured scenario that way.)
TEST(Separation, WorkedExampleStoppingTimeAtTheToolSpeed) {
  const cg::SeparationTerms t =
      cg::protective_separation(params(), 0.0, inputs(1.0, 0.0), /*v_T=*/1.0);
  EXPECT_NEAR(t.T_s, 0.42, 1e-12);
  EXPECT_DOUBLE_EQ(t.v_H, 1.6);
  EXPECT_NEAR(t.S_h, 0.832, 1e-12);
  EXPECT_NEAR(t.S_s, 0.0, 1e-12);
  EXPECT_NEAR(t.S_p(), 0.892, 1e-12);
  // v_R = 0.5 towards the person, tool at 1.0: every point slows in proportion over the
  // 0.4 s of braking: S_s = 0.5 * 0.02 + 0.5 * 0.4 / 2 = 0.11 m (0.06 with the tool at 0.5).
  EXPECT_NEAR(cg::protective_separation(params(), 0.5, inputs(1.0, 0.5), 1.0).S_s, 0.11, 1e-12);
  // A tool slower than the closest point's approach is impossible: taken as v_R (old case).
  EXPECT_NEAR(cg::protective_separation(params(), 0.5, inputs(1.0, 0.5), 0.1).S_p(), 0.682, 1e-12);
  // Through the scale law: at D = 0.8 a robot sweeping past at full tool speed 1.0 m/s must
  // slow although it does not move towards the person; at D = 0.95 it need not.
  cg::SsmInputs in = inputs(0.8, 0.0);
  in.v_tool_nominal_m_per_s = 1.0;
  EXPECT_LT(cg::ssm_scale(params(), in).alpha, 1.0);
  in.distance_m = 0.95;
  EXPECT_DOUBLE_EQ(cg::ssm_scale(params(), in).alpha, 1.0);
}

// A robot at standstill with a short reaction: v_H = 2.0 gives 2.0 * 0.12 + 0.06 = 0.30 m < 0.5,
// so the close speed applies and S_p = 0.30 m.
TEST(Separation, WorkedExampleCloseSpeed) {
  const cg::SeparationTerms t = cg::protective_separation(params(), 0.0, inputs(1.0, 0.0));
  EXPECT_DOUBLE_EQ(t.v_H, 2.0);
  EXPECT_NEAR(t.S_p(), 0.30, 1e-12);
}

// ISO 13855: when the walking speed gives less than 0.5 m but the close speed more, S_p = 0.5.
TEST(Separation, WalkingSpeedNeverBelowTheCloseDistance) {
  cg::SsmParams p = params();
  p.reaction_time_s = 0.15;  // close: 2.0*0.17 + 0.06 = 0.40 < 0.5 -> close applies
  EXPECT_NEAR(cg::protective_separation(p, 0.0, inputs(1, 0)).S_p(), 0.40, 1e-12);
  p.reaction_time_s = 0.2;  // close: 2.0*0.22 + 0.06 = 0.50 -> at the threshold, close applies
  EXPECT_NEAR(cg::protective_separation(p, 0.0, inputs(1, 0)).S_p(), 0.50, 1e-12);
  p.reaction_time_s = 0.21;  // close: 0.52 > 0.5; walk: 1.6*0.23 + 0.06 = 0.428 -> 0.5
  const auto t = cg::protective_separation(p, 0.0, inputs(1, 0));
  EXPECT_DOUBLE_EQ(t.v_H, 1.6);
  EXPECT_NEAR(t.S_p(), 0.5, 1e-12);
}

TEST(Separation, MonitorLatencyAddsToTheReactionTime) {
  // Every millisecond at 1.6 m/s costs 1.6 mm (../shared/reference/iso_ts_15066.md).
  cg::SsmInputs in = inputs(2.0, 0.5);
  const double base = cg::protective_separation(params(), 0.5, in).S_p();
  in.monitor_latency_s = 0.001;
  const double later = cg::protective_separation(params(), 0.5, in).S_p();
  EXPECT_NEAR(later - base, 0.001 * (1.6 + 0.5), 1e-12);  // S_h and S_r both grow
}

// Constant deceleration: S_p(u) = u^2/(2a) + u (v_H/a + T_r + delay) + v_H (T_r + delay) + K,
// u = alpha v_R. Its positive root is the largest admissible u.
TEST(Scale, MatchesTheQuadraticRoot) {
  const cg::SsmParams p = params();
  const double a = 2.5, d = 0.02, Tr = 0.1, vH = 1.6, K = 0.06;
  for (const double D : {0.6, 0.8, 1.0, 1.3}) {
    const double vR = 1.5;
    const double A = 1 / (2 * a), B = vH / a + Tr + d, Cc = vH * (Tr + d) + K - D;
    const double u = (-B + std::sqrt(B * B - 4 * A * Cc)) / (2 * A);
    const double expected = std::clamp(u / vR, 0.0, 1.0);
    const cg::SsmVerdict v = cg::ssm_scale(p, inputs(D, vR));
    EXPECT_FALSE(v.violated);
    EXPECT_NEAR(v.alpha, expected, 1e-8) << "D = " << D;
  }
}

// A new scale acts only after the robot's reaction to it (lag_s): until then the robot keeps
// its present speed v_lag towards the human and the human comes on, so the separation the new
// speed needs is S_p(u) + (v_H + v_lag) lag_s (issue 13, the law short whenever the scale must
// fall: folded_sweep.yaml was 0.08 m short of the simulated robot's true stop). The quadratic
// of MatchesTheQuadraticRoot with that much less distance; v_H = 1.6 in the stop's S_p (every
// one here is above 0.5 m), the larger ISO 13855 speed, 2.0, in the lag (so that S_p never
// falls where the rule switches).
TEST(Scale, ANewScaleNeedsTheReactionLag) {
  const cg::SsmParams p = params();
  const double a = 2.5, d = 0.02, Tr = 0.1, vH = 1.6, vH_lag = 2.0, K = 0.06, lag = 0.05;
  for (const double D : {0.8, 1.0, 1.3}) {
    for (const double v_lag : {0.0, 0.7, 1.5}) {
      const double vR = 1.5;
      const double A = 1 / (2 * a), B = vH / a + Tr + d;
      const double Cc = vH * (Tr + d) + K + (vH_lag + v_lag) * lag - D;
      const double u = (-B + std::sqrt(B * B - 4 * A * Cc)) / (2 * A);
      cg::SsmInputs in = inputs(D, vR);
      in.lag_s = lag;
      in.v_lag_m_per_s = v_lag;
      const cg::SsmVerdict v = cg::ssm_scale(p, in);
      EXPECT_FALSE(v.violated);
      EXPECT_NEAR(v.alpha, std::clamp(u / vR, 0.0, 1.0), 1e-8) << "D " << D << ", v " << v_lag;
      EXPECT_NEAR(v.at_alpha.S_l, (vH_lag + v_lag) * lag, 1e-12);
      // Without the lag the same pair gets more than it may have.
      EXPECT_GT(cg::ssm_scale(p, inputs(D, vR)).alpha, v.alpha);
    }
  }
}

// S_p with the lag never falls with the speed, also where the ISO 13855 rule switches from 2.0
// to 1.6 m/s (review: with the branch's speed in the lag it fell by 0.4 x lag_s there, and the
// pruning, which bounds every pair by S_p at the capsule's largest speed, lost pairs).
TEST(Separation, WithTheLagNeverFallsWithTheSpeed) {
  cg::SsmInputs in = inputs(1.0, 1.0);
  in.lag_s = 0.05;
  in.v_lag_m_per_s = 0.3;
  double last = 0.0;
  bool switched = false;
  for (double v = 0.0; v <= 0.6; v += 0.001) {
    const cg::SeparationTerms t = cg::protective_separation(params(), v, in);
    EXPECT_GE(t.S_p(), last - 1e-12) << "v " << v;
    switched = switched || t.v_H == 1.6;
    last = t.S_p();
  }
  EXPECT_TRUE(switched);  // the sweep crosses the switch
}

// Within S_p at standstill plus the lag, but not within S_p at standstill: the robot must not
// start (alpha 0), but standing still is safe now (no protective stop). Below S_p at
// standstill: a stop. S_p(0) = 2.0 (0.1 + 0.02) + 0.06 = 0.30 m; the lag adds 2.0 x 0.05.
TEST(Scale, InsideTheLagTheScaleIsZeroWithoutAStop) {
  cg::SsmInputs in = inputs(0.35, 1.0);
  in.lag_s = 0.05;
  const cg::SsmVerdict within = cg::ssm_scale(params(), in);
  EXPECT_EQ(within.alpha, 0.0);
  EXPECT_FALSE(within.violated);
  EXPECT_FALSE(cg::ssm_permits(params(), in, 1e-6));
  in.distance_m = 0.29;
  EXPECT_TRUE(cg::ssm_scale(params(), in).violated);
  in.distance_m = 0.41;
  EXPECT_GT(cg::ssm_scale(params(), in).alpha, 0.0);
}

TEST(Scale, StopWhenEvenStandstillIsTooClose) {
  const cg::SsmVerdict v = cg::ssm_scale(params(), inputs(0.25, 1.0));  // S_p(0) = 0.30
  EXPECT_TRUE(v.violated);
  EXPECT_EQ(v.alpha, 0.0);
}

TEST(Scale, NonFiniteInputsStop) {
  for (const double bad : {NAN, INFINITY}) {
    cg::SsmInputs in = inputs(bad, 0.5);
    EXPECT_TRUE(cg::ssm_scale(params(), in).violated);
    in = inputs(1.0, bad);
    EXPECT_TRUE(cg::ssm_scale(params(), in).violated);
    EXPECT_EQ(cg::ssm_scale(params(), in).alpha, 0.0);
  }
}

// The tool speed whose stop lasts a given braking time (the joints' stop, issue 13 item 2):
// constant deceleration T_s - delay = v / a, so v = a t; a table, its rows inverted (0.275 s
// lies halfway between 0.2 s at 0.5 m/s and 0.35 s at 1 m/s); beyond the table, a speed the
// table cannot answer.
TEST(Stopping, ToolSpeedForABrakingTime) {
  cg::StoppingModel c;
  c.kind = cg::StoppingModel::Kind::kConstantDeceleration;
  c.deceleration_m_per_s2 = 2.5;
  c.delay_s = 0.02;
  EXPECT_DOUBLE_EQ(cg::tool_speed_for_braking_time(c, 0.314), 2.5 * 0.314);
  EXPECT_NEAR(cg::stopping_at(c, cg::tool_speed_for_braking_time(c, 0.314)).time_s, 0.334, 1e-12);
  EXPECT_EQ(cg::tool_speed_for_braking_time(c, 0.0), 0.0);
  cg::StoppingModel m;
  m.kind = cg::StoppingModel::Kind::kTable;
  m.speed_m_per_s = {0.25, 0.5, 1.0};
  m.stopping_time_s = {0.1, 0.2, 0.35};
  m.stopping_distance_m = {0.02, 0.06, 0.2};
  EXPECT_NEAR(cg::tool_speed_for_braking_time(m, 0.275), 0.75, 1e-12);
  EXPECT_EQ(cg::tool_speed_for_braking_time(m, 0.05), 0.0);  // the first row lasts longer
  EXPECT_FALSE(cg::stopping_at(m, cg::tool_speed_for_braking_time(m, 0.4)).known);
}

TEST(Stopping, TableInterpolatesAndRefusesSpeedsBeyondIt) {
  cg::StoppingModel m;
  m.kind = cg::StoppingModel::Kind::kTable;
  m.speed_m_per_s = {0.25, 0.5, 1.0};
  m.stopping_time_s = {0.1, 0.2, 0.35};
  m.stopping_distance_m = {0.02, 0.06, 0.2};
  auto s = cg::stopping_at(m, 0.75);
  EXPECT_TRUE(s.known);
  EXPECT_NEAR(s.time_s, 0.275, 1e-12);
  EXPECT_NEAR(s.distance_m, 0.13, 1e-12);
  s = cg::stopping_at(m, 0.1);  // below the table: bounded by its first row
  EXPECT_NEAR(s.distance_m, 0.02, 1e-12);
  EXPECT_FALSE(cg::stopping_at(m, 1.01).known);
  // At a row's speed exactly, that row; at the last one too (it read past the table before).
  for (std::size_t i = 0; i < m.speed_m_per_s.size(); ++i) {
    const cg::Stopping at = cg::stopping_at(m, m.speed_m_per_s[i]);
    EXPECT_TRUE(at.known) << i;
    EXPECT_DOUBLE_EQ(at.time_s, m.stopping_time_s[i]) << i;
    EXPECT_DOUBLE_EQ(at.distance_m, m.stopping_distance_m[i]) << i;
  }
  // The scale stays within the measured data: at most 1.0 / 2.0 of a 2 m/s nominal speed.
  cg::SsmParams p = params();
  p.stopping = m;
  const cg::SsmVerdict v = cg::ssm_scale(p, inputs(5.0, 2.0));
  EXPECT_LE(v.alpha * 2.0, 1.0 + 1e-9);
  EXPECT_GT(v.alpha, 0.49);
}

// Ruckig-style properties on seeded random inputs.
TEST(Scale, Properties) {
  std::mt19937 rng(cg::test::test_seed());
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int trial = 0; trial < 5000; ++trial) {
    cg::SsmParams p = params();
    p.reaction_time_s = 0.3 * U(rng);
    p.stopping.deceleration_m_per_s2 = 0.5 + 5 * U(rng);
    p.stopping.delay_s = 0.1 * U(rng);
    p.human_uncertainty_m = 0.1 * U(rng);
    cg::SsmInputs in = inputs(3.0 * U(rng), 2.0 * U(rng));
    if (U(rng) < 0.5)
      in.v_H_m_per_s = 2.5 * U(rng);
    in.monitor_latency_s = 0.01 * U(rng);
    if (U(rng) < 0.5)  // the tool sweeping faster than the closest point approaches
      in.v_tool_nominal_m_per_s = in.v_R_nominal_m_per_s + 2.0 * U(rng);
    const cg::SsmVerdict v = cg::ssm_scale(p, in);
    ASSERT_GE(v.alpha, 0.0);
    ASSERT_LE(v.alpha, 1.0);
    if (!v.violated) {
      // At the returned alpha the inequality holds.
      ASSERT_GE(in.distance_m, v.at_alpha.S_p() - 1e-12) << "trial " << trial;
    } else {
      ASSERT_EQ(v.alpha, 0.0);
      ASSERT_LT(in.distance_m, cg::protective_separation(p, 0.0, in).S_p() + 1e-12);
    }
    // A faster human never raises alpha.
    cg::SsmInputs faster = in;
    faster.v_H_m_per_s = std::max(in.v_H_m_per_s, p.human_speed_floor_m_per_s) + 0.5 * U(rng);
    if (in.v_H_m_per_s >= 0) {
      ASSERT_LE(cg::ssm_scale(p, faster).alpha, v.alpha + 1e-9);
    }
    // A slower stop (weaker brakes, longer delay) never raises alpha.
    cg::SsmParams weaker = p;
    weaker.stopping.deceleration_m_per_s2 *= 0.5 + 0.5 * U(rng);
    weaker.stopping.delay_s += 0.05 * U(rng);
    ASSERT_LE(cg::ssm_scale(weaker, in).alpha, v.alpha + 1e-9) << "trial " << trial;
    // A faster tool (a longer stop of the whole robot) never raises alpha.
    cg::SsmInputs sweeping = in;
    sweeping.v_tool_nominal_m_per_s =
        std::max(in.v_tool_nominal_m_per_s, in.v_R_nominal_m_per_s) + U(rng);
    ASSERT_LE(cg::ssm_scale(p, sweeping).alpha, v.alpha + 1e-9) << "trial " << trial;
    // Less distance never raises alpha.
    cg::SsmInputs closer = in;
    closer.distance_m *= U(rng);
    ASSERT_LE(cg::ssm_scale(p, closer).alpha, v.alpha + 1e-9);
  }
}

// Closed loop with the monitor's own rules (monitor/monitor.hpp: nominal_speed, limited_scale):
// a robot point drives straight at a standing person at 1.0 m/s nominal, path-scaled by the
// published scale each 2 ms cycle, its speed changing no faster than 2.5 m/s^2. The monitor
// estimates the nominal speed as measured speed / last published scale (when that scale is at
// least 0.1, else it assumes the full 1.0 m/s) and publishes alpha rising at most 2 per
// second. alpha must not oscillate:
// once it starts falling it never rises again while the person stands, and D >= S_p holds at
// the scale the robot actually runs, within the measured gap below.
TEST(Scale, ClosedLoopApproachDoesNotOscillate) {
  const cg::SsmParams p = params();
  const double v_nominal = 1.0, accel = 2.5, dt = 0.002;
  double D = 2.0, v = 0.0, last_scale = 0.0, prev_alpha = 1.0;
  bool falling = false;
  int rises_after_falling = 0;
  double worst = -1e9;
  for (int k = 0; k < 5000 && D > 0; ++k) {
    const double v_est = cg::nominal_speed(v, last_scale, true, v_nominal);
    cg::SsmInputs in = inputs(D, v_est);
    in.monitor_latency_s = dt;
    const cg::SsmVerdict verdict = cg::ssm_scale(p, in);
    const double alpha = verdict.violated ? 0.0 : verdict.alpha;
    worst = std::max(worst, cg::protective_separation(p, v, in).S_p() - D);
    if (alpha < prev_alpha - 1e-9)
      falling = true;
    if (falling && alpha > prev_alpha + 1e-6)
      ++rises_after_falling;
    // The published scale; the robot controller's speed follows it within its deceleration.
    last_scale = cg::limited_scale(alpha, last_scale, dt, true);
    const double target = last_scale * v_nominal;
    v = target < v ? std::max(target, v - accel * dt) : std::min(target, v + accel * dt);
    D -= v * dt;
    prev_alpha = alpha;
  }
  EXPECT_EQ(rises_after_falling, 0);
  // Known gap, measured: evaluated at the speed the robot really has (it sheds speed no faster
  // than its deceleration, so it runs above the commanded alpha v for a while), S_p exceeds D
  // by up to about 1 cm near the boundary. The law assumes the scale takes effect at once;
  // the fix (account for the plant's deceleration lag in alpha) is open, see the issue note.
  EXPECT_LT(worst, 0.011);
  // It creeps to rest just outside S_p at standstill (2.0 * 0.122 + 0.06 = 0.304 m).
  EXPECT_GE(D, 0.304 - 1e-9);
  EXPECT_LT(D, 0.32);
  EXPECT_LT(v, 1e-3);
}

// SSM combined with PFL (Lucci et al.): braking only down to v_a = 0.5 m/s. At v = 1.0:
// T_s' = 0.02 + 0.5/2.5 = 0.22 s, S_s' = 1.0*0.02 + (1 - 0.25)/5 = 0.17 m.
TEST(Combined, WorkedExampleAndReductionToSsm) {
  cg::SsmInputs in = inputs(1.0, 1.0);
  in.v_allowed_m_per_s = 0.5;
  const cg::SeparationTerms t = cg::protective_separation(params(), 1.0, in);
  EXPECT_NEAR(t.T_s, 0.22, 1e-12);
  EXPECT_NEAR(t.S_s, 0.17, 1e-12);
  // v_a = 0 is plain SSM.
  cg::SsmInputs plain = inputs(1.0, 1.0);
  cg::SsmInputs zero = plain;
  zero.v_allowed_m_per_s = 0.0;
  EXPECT_EQ(cg::ssm_scale(params(), plain).alpha, cg::ssm_scale(params(), zero).alpha);
  // Too close for SSM even at standstill, but moving at <= v_a is harmless: alpha = v_a / v.
  cg::SsmInputs close = inputs(0.1, 1.0);
  close.v_allowed_m_per_s = 0.4;
  const cg::SsmVerdict v = cg::ssm_scale(params(), close);
  EXPECT_FALSE(v.violated);
  EXPECT_NEAR(v.alpha, 0.4, 1e-12);
  // The head (v_a = 0): a stop.
  close.v_allowed_m_per_s = 0.0;
  EXPECT_TRUE(cg::ssm_scale(params(), close).violated);
}

TEST(Combined, NeverSlowerThanSsmAndNeverAboveTheContactSpeedWhenTooClose) {
  std::mt19937 rng(cg::test::test_seed());
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int trial = 0; trial < 5000; ++trial) {
    cg::SsmInputs in = inputs(2.0 * U(rng), 2.0 * U(rng));
    const double ssm = cg::ssm_scale(params(), in).alpha;
    in.v_allowed_m_per_s = 1.5 * U(rng);
    const cg::SsmVerdict v = cg::ssm_scale(params(), in);
    ASSERT_GE(v.alpha, ssm - 1e-9) << trial;
    ASSERT_LE(v.alpha, 1.0);
    // Either the relaxed inequality holds, or the speed is within the contact limit.
    const bool separated = in.distance_m >= v.at_alpha.S_p() - 1e-9;
    const bool harmless = v.alpha * in.v_R_nominal_m_per_s <= in.v_allowed_m_per_s + 1e-9;
    ASSERT_TRUE(separated || harmless) << trial;
  }
}

// ssm_permits (one S_p, used to dismiss pairs that cannot lower the smallest alpha) agrees with
// the full verdict: it says yes exactly when ssm_scale gives at least that alpha without a
// violation (up to the bisection's resolution), over random inputs with and without PFL,
// measured and ISO human speeds, and a tool faster than the closest point.
TEST(Combined, PermitsAgreesWithTheFullVerdict) {
  std::mt19937 rng(cg::test::test_seed());
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int yes = 0, no = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    cg::SsmInputs in = inputs(1.5 * U(rng), 2.5 * U(rng));
    in.v_tool_nominal_m_per_s = in.v_R_nominal_m_per_s * (1.0 + U(rng));
    in.v_allowed_m_per_s = U(rng) < 0.5 ? 0.0 : 1.5 * U(rng);
    in.v_H_m_per_s = U(rng) < 0.5 ? -1.0 : 2.0 * U(rng);
    in.monitor_latency_s = 0.02 * U(rng);
    const double alpha = U(rng);
    const cg::SsmVerdict v = cg::ssm_scale(params(), in);
    const bool permits = cg::ssm_permits(params(), in, alpha);
    const double full = v.violated ? 0.0 : v.alpha;
    if (std::abs(full - alpha) < 1e-9)
      continue;  // at the bisection's resolution
    ASSERT_EQ(permits, full >= alpha)
        << "trial " << trial << " alpha " << alpha << " full " << full;
    (permits ? yes : no) += 1;
  }
  EXPECT_GT(yes, 2000);
  EXPECT_GT(no, 2000);
  // Never for alpha 0 (a possible violation needs the full verdict) or non-finite inputs.
  cg::SsmInputs far = inputs(5.0, 0.1);
  EXPECT_FALSE(cg::ssm_permits(params(), far, 0.0));
  far.distance_m = NAN;
  EXPECT_FALSE(cg::ssm_permits(params(), far, 0.5));
}
