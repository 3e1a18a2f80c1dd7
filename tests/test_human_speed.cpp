// Measured human speed (perception/human_speed.hpp): a box of body points moving at a known
// speed towards a robot capsule, voxelised at 4 cm and resampled every frame (voxel flicker),
// seen at 30 Hz. The estimate's upper bound must not fall below the true speed, the robot's
// own motion must drop out, and doubtful windows must give no estimate.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "perception/geometry.hpp"
#include "perception/human_speed.hpp"
#include "support/allocation_counter.hpp"
#include "support/test_support.hpp"

namespace cg = cobot_guard;

namespace {

constexpr double kVoxel = 0.04;
constexpr std::int64_t kFrameNs = 33'333'333;  // 30 Hz

/// Voxel centres of a 0.3 x 0.3 x 1.0 m body whose front face is at x = front_x (it faces -x),
/// from 1500 random samples of its volume (about 60 % of its voxels, a different 60 % each
/// frame), snapped to the 4 cm grid like the map does.
std::vector<cg::Voxel> body(double front_x, std::mt19937& rng, const Eigen::Isometry3d& X) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<cg::Voxel> v;
  for (int i = 0; i < 1500; ++i) {
    const Eigen::Vector3d p(front_x + 0.3 * u(rng), -0.15 + 0.3 * u(rng), 0.3 + 1.0 * u(rng));
    cg::Voxel vox;
    vox.c_B = ((p / kVoxel).array().floor() + 0.5).matrix() * kVoxel;
    if (std::none_of(v.begin(), v.end(),
                     [&](const cg::Voxel& w) { return (w.c_B - vox.c_B).squaredNorm() < 1e-12; })) {
      v.push_back(vox);
    }
  }
  for (cg::Voxel& w : v)
    w.c_B = X * w.c_B;
  return v;
}

/// A vertical robot link at the origin, 0.08 m thick.
cg::CapsuleB link(double x, const Eigen::Isometry3d& X) {
  cg::CapsuleB c;
  c.a = X * Eigen::Vector3d(x, 0.0, 0.2);
  c.b = X * Eigen::Vector3d(x, 0.0, 1.4);
  c.radius_m = 0.08;
  c.link = 1;
  return c;
}

cg::HumanSpeedParams params() {
  return {6, 2.0, 0.2, kVoxel};
}

/// Fits the latest frame and returns the speed of the person at its voxel nearest to the robot
/// (the body; stray voxels of the resampling are people of their own, with no speed).
cg::HumanSpeedEstimate nearest_person(cg::HumanSpeedTracker& tracker,
                                      const std::vector<cg::Voxel>& frame,
                                      std::span<const cg::CapsuleB> robot) {
  (void)tracker.estimate(robot);
  double best = 1e9;
  Eigen::Vector3d at = Eigen::Vector3d::Zero();
  for (const cg::Voxel& v : frame) {
    for (const cg::CapsuleB& c : robot) {
      const double d = (v.c_B - cg::closest_on_segment(c.a, c.b, v.c_B)).norm();
      if (d < best) {
        best = d;
        at = v.c_B;
      }
    }
  }
  return tracker.person_at(at);
}

/// Runs `frames` frames of a body approaching at `speed` from 1.5 m; returns the last estimate.
cg::HumanSpeedEstimate approach(double speed, int frames, std::mt19937& rng,
                                const Eigen::Isometry3d& X = Eigen::Isometry3d::Identity()) {
  cg::HumanSpeedTracker tracker(params(), 5000);
  const cg::CapsuleB robot[] = {link(0.0, X)};
  cg::HumanSpeedEstimate e;
  for (int k = 0; k < frames; ++k) {
    const double t = static_cast<double>(k) * 1.0 / 30.0;
    const std::vector<cg::Voxel> frame = body(1.5 - speed * t, rng, X);
    tracker.add_frame(k * kFrameNs, frame);
    e = nearest_person(tracker, frame, robot);
  }
  return e;
}

TEST(HumanSpeed, UpperBoundCoversTheTrueApproachSpeed) {
  std::mt19937 rng(cg::test::test_seed());
  for (const double v : {0.0, 0.5, 1.0, 1.6, 2.0, 2.5}) {
    int covered = 0;
    std::vector<double> error, margin;
    const int trials = 60;
    for (int trial = 0; trial < trials; ++trial) {
      const cg::HumanSpeedEstimate e = approach(v, 12, rng);
      ASSERT_TRUE(e.known);
      ASSERT_EQ(e.frames, 6u);
      covered += e.upper_m_per_s >= v ? 1 : 0;
      error.push_back(std::abs(e.approach_m_per_s - v));
      margin.push_back(e.upper_m_per_s - v);
    }
    std::sort(error.begin(), error.end());
    std::sort(margin.begin(), margin.end());
    std::printf("v %.1f: covered %d/%d, median error %.3f, median margin %.3f m/s\n", v, covered,
                trials, error[error.size() / 2], margin[margin.size() / 2]);
    // k = 2 standard errors: the bound holds in at least 90 % of windows (about 97 % expected).
    EXPECT_GE(covered, trials * 9 / 10) << "v = " << v;
    // The fit itself is close: median error under 0.25 m/s at 4 cm voxels and 30 Hz, and the
    // bound is not absurdly conservative (median margin under 0.6 m/s).
    EXPECT_LT(error[error.size() / 2], 0.25) << "v = " << v;
    EXPECT_LT(margin[margin.size() / 2], 0.6) << "v = " << v;
  }
}

TEST(HumanSpeed, TheRobotsOwnMotionDropsOut) {
  // A person standing still while the link moves 1 m/s towards them: every stored frame is
  // measured against the link where it is now, so the approach is the person's: about 0.
  std::mt19937 rng(cg::test::test_seed());
  cg::HumanSpeedTracker tracker(params(), 5000);
  cg::HumanSpeedEstimate e;
  for (int k = 0; k < 10; ++k) {
    const std::vector<cg::Voxel> frame = body(1.2, rng, Eigen::Isometry3d::Identity());
    tracker.add_frame(k * kFrameNs, frame);
    const cg::CapsuleB robot[] = {
        link(static_cast<double>(k) / 30.0, Eigen::Isometry3d::Identity())};
    e = nearest_person(tracker, frame, robot);
  }
  ASSERT_TRUE(e.known);
  EXPECT_NEAR(e.approach_m_per_s, 0.0, 0.2);
}

TEST(HumanSpeed, SameInAnyBaseFrame) {
  std::mt19937 rng_a(7), rng_b(7);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.rotate(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  X.translation() = Eigen::Vector3d(0.4, -1.3, 0.9);
  const cg::HumanSpeedEstimate a = approach(1.3, 9, rng_a);
  const cg::HumanSpeedEstimate b = approach(1.3, 9, rng_b, X);
  ASSERT_TRUE(a.known && b.known);
  EXPECT_NEAR(a.approach_m_per_s, b.approach_m_per_s, 1e-9);
  EXPECT_NEAR(a.upper_m_per_s, b.upper_m_per_s, 1e-9);
}

TEST(HumanSpeed, DoubtfulWindowsGiveNoEstimate) {
  std::mt19937 rng(1);
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  const cg::CapsuleB robot[] = {link(0.0, I)};
  cg::HumanSpeedTracker tracker(params(), 5000);
  std::vector<cg::Voxel> frame;
  const auto add = [&](std::int64_t t_ns, std::vector<cg::Voxel> v) {
    frame = std::move(v);
    tracker.add_frame(t_ns, frame);
    return nearest_person(tracker, frame, robot);
  };
  (void)add(0, body(1.5, rng, I));
  EXPECT_FALSE(add(kFrameNs, body(1.5, rng, I)).known) << "two frames are too few";
  EXPECT_TRUE(add(2 * kFrameNs, body(1.5, rng, I)).known);
  tracker.add_frame(3 * kFrameNs, {});  // nobody: somebody left or the view emptied
  EXPECT_FALSE(tracker.estimate(robot).known);
  EXPECT_FALSE(tracker.person_at(frame.front().c_B).known);
  EXPECT_EQ(tracker.people(), 0u);
  EXPECT_FALSE(add(4 * kFrameNs, body(1.5, rng, I)).known) << "a new track after nobody";
  EXPECT_FALSE(add(5 * kFrameNs, body(1.5, rng, I)).known);
  EXPECT_TRUE(add(6 * kFrameNs, body(1.5, rng, I)).known) << "three frames of the new track";
  EXPECT_FALSE(add(6 * kFrameNs + 300'000'000, body(1.5, rng, I)).known) << "a 0.3 s gap";
  tracker.clear();
  EXPECT_FALSE(tracker.estimate(robot).known);
  EXPECT_FALSE(tracker.person_at(frame.front().c_B).known);
  // More voxels than the tracker keeps: unknown, not a partial (optimistic) map.
  cg::HumanSpeedTracker small(params(), 10);
  for (int k = 0; k < 6; ++k) {
    frame = body(1.5, rng, I);
    small.add_frame(k * kFrameNs, frame);
  }
  EXPECT_FALSE(nearest_person(small, frame, robot).known);
}

TEST(HumanSpeed, NothingAllocatesPerFrame) {
  std::mt19937 rng(3);
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  std::vector<std::vector<cg::Voxel>> frames;
  for (int k = 0; k < 8; ++k)
    frames.push_back(body(1.5 - 0.03 * k, rng, I));
  const cg::CapsuleB robot[] = {link(0.0, I)};
  cg::HumanSpeedTracker tracker(params(), 5000);
  const long before = cg::test::allocation_count();
  double sum = 0.0;
  for (int k = 0; k < 8; ++k) {
    tracker.add_frame(k * kFrameNs, frames[static_cast<std::size_t>(k)]);
    sum += tracker.estimate(robot).upper_m_per_s;
  }
  EXPECT_EQ(cg::test::allocation_count(), before);
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace

namespace {

/// `body` moved sideways by y_m (a whole number of voxels: the map's grid stays one).
std::vector<cg::Voxel> body_at(double front_x, double y_m, std::mt19937& rng) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation().y() = y_m;
  EXPECT_NEAR(std::remainder(y_m, kVoxel), 0.0, 1e-12);
  std::vector<cg::Voxel> v = body(front_x, rng, Eigen::Isometry3d::Identity());
  for (cg::Voxel& w : v)
    w.c_B = X * w.c_B;
  return v;
}

/// The least-squares slope of the map's nearest distance over the frames (the one global
/// speed the monitor used before issue 13 item 8), computed here independently.
double global_nearest_slope(const std::vector<std::vector<cg::Voxel>>& frames,
                            const cg::CapsuleB& robot) {
  std::vector<double> t, d;
  for (std::size_t j = 0; j < frames.size(); ++j) {
    double best = 1e9;
    for (const cg::Voxel& v : frames[j])
      best = std::min(best, (v.c_B - cg::closest_on_segment(robot.a, robot.b, v.c_B)).norm());
    t.push_back(static_cast<double>(j) / 30.0);
    d.push_back(best);
  }
  double tm = 0, dm = 0;
  for (std::size_t j = 0; j < t.size(); ++j) {
    tm += t[j] / static_cast<double>(t.size());
    dm += d[j] / static_cast<double>(t.size());
  }
  double stt = 0, std_ = 0;
  for (std::size_t j = 0; j < t.size(); ++j) {
    stt += (t[j] - tm) * (t[j] - tm);
    std_ += (t[j] - tm) * (d[j] - dm);
  }
  return std_ / stt;
}

/// One map of two bodies: their voxels, each once (as the map holds them).
std::vector<cg::Voxel> map_of(const std::vector<cg::Voxel>& a, const std::vector<cg::Voxel>& b) {
  std::vector<cg::Voxel> out = a;
  for (const cg::Voxel& v : b) {
    if (std::none_of(a.begin(), a.end(),
                     [&](const cg::Voxel& w) { return (w.c_B - v.c_B).squaredNorm() < 1e-12; }))
      out.push_back(v);
  }
  return out;
}

/// The speed of the person at the voxel of `part` nearest to its box's centre (an inner voxel,
/// not a stray one at the surface).
cg::HumanSpeedEstimate person_of(const cg::HumanSpeedTracker& tracker,
                                 const std::vector<cg::Voxel>& part) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const cg::Voxel& v : part)
    mean += v.c_B / static_cast<double>(part.size());
  const auto inner = std::min_element(part.begin(), part.end(), [&](const auto& a, const auto& b) {
    return (a.c_B - mean).squaredNorm() < (b.c_B - mean).squaredNorm();
  });
  return tracker.person_at(inner->c_B);
}

}  // namespace

// Issue 13 item 8: someone walking in at 1.6 m/s behind a person standing still. The map's
// nearest distance is the standing person's: its slope is about 0 (the one global speed gave
// the 0.8 m/s floor). Each person is tracked apart: the walker's own speed covers 1.6 m/s, the
// standing person's stays near 0.
TEST(HumanSpeed, EachPersonHasTheirOwnSpeed) {
  std::mt19937 rng(cg::test::test_seed());
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  const cg::CapsuleB robot[] = {link(0.0, I)};
  int covered = 0;
  const int trials = 20;
  for (int trial = 0; trial < trials; ++trial) {
    cg::HumanSpeedTracker tracker(params(), 5000);
    std::vector<std::vector<cg::Voxel>> window;
    cg::HumanSpeedEstimate walker, stander;
    for (int k = 0; k < 8; ++k) {
      // The standing person 0.9 m in front of the link at y = -0.44; the walker 0.88 m to the
      // side (0.58 m of air between them) and farther, 2.0 m to 1.63 m in 8 frames.
      const std::vector<cg::Voxel> s = body_at(0.9, -0.44, rng);
      const double walker_x = 2.0 - 1.6 * static_cast<double>(k) / 30.0;
      const std::vector<cg::Voxel> w = body_at(walker_x, 0.44, rng);
      const std::vector<cg::Voxel> frame = map_of(s, w);
      tracker.add_frame(k * kFrameNs, frame);
      (void)tracker.estimate(robot);
      walker = person_of(tracker, w);
      stander = person_of(tracker, s);
      window.push_back(frame);
      if (window.size() > 6)
        window.erase(window.begin());
    }
    ASSERT_TRUE(walker.known && stander.known);
    covered += walker.upper_m_per_s >= 1.6 ? 1 : 0;
    EXPECT_NEAR(walker.approach_m_per_s, 1.6, 0.3);
    EXPECT_LT(stander.upper_m_per_s, 0.5);
    // The one global slope reads the standing person: nowhere near the walker's speed.
    EXPECT_LT(-global_nearest_slope(window, robot[0]), 0.5);
  }
  EXPECT_GE(covered, trials * 9 / 10);
}

// Two people merging into one cluster: the walker reaches the standing person and stands
// beside them. The merged person's nearest part is the standing one's, still; its speed keeps
// the walker's as a floor (it fell to the standing person's before).
TEST(HumanSpeed, APersonWhoJoinsAnotherKeepsTheirSpeed) {
  std::mt19937 rng(cg::test::test_seed() + 1);
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  const cg::CapsuleB robot[] = {link(0.0, I)};
  cg::HumanSpeedTracker tracker(params(), 5000);
  double walker_speed = 0.0;
  for (int k = 0; k < 20; ++k) {
    // The walker comes from 1.6 m at y = 0.32 (their voxels side by side once the x ranges
    // overlap, 0.02 m of air) and stops at 1.0.
    const double walker_x = std::max(1.0, 1.6 - 1.6 * static_cast<double>(k) / 30.0);
    const std::vector<cg::Voxel> s = body_at(0.9, 0.0, rng);
    const std::vector<cg::Voxel> w = body_at(walker_x, 0.32, rng);
    const std::vector<cg::Voxel> frame = map_of(s, w);
    tracker.add_frame(k * kFrameNs, frame);
    (void)tracker.estimate(robot);
    const cg::HumanSpeedEstimate e = person_of(tracker, w);
    const cg::HumanSpeedEstimate e_s = person_of(tracker, s);
    if (k == 6) {  // apart: the standing person's speed is about 0
      ASSERT_TRUE(e.known && e_s.known);
      ASSERT_LT(e_s.upper_m_per_s, 0.5);
      walker_speed = e.upper_m_per_s;
      ASSERT_GE(walker_speed, 1.2);
    }
    if (k >= 16) {  // merged (the walker touches the standing body) and standing for 0.2 s
      EXPECT_EQ(e.upper_m_per_s, e_s.upper_m_per_s) << "one person now";
      EXPECT_FALSE(e.known && e.upper_m_per_s < walker_speed - 1e-9)
          << "frame " << k << ": " << e.upper_m_per_s;
    }
  }
}

// A patch of a few voxels (a leg seen below the table, a hand behind the arm) is no person of
// its own: within attach_m (0.3 m) of a person's box it takes that person's speed; anywhere
// else it has no known speed (the ISO 13855 constants), never the speed of a person far away.
TEST(HumanSpeed, APatchTakesTheSpeedOfThePersonItIsNear) {
  std::mt19937 rng(cg::test::test_seed() + 2);
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  const cg::CapsuleB robot[] = {link(0.0, I)};
  cg::HumanSpeedTracker tracker(params(), 5000);
  const auto patch = [](const Eigen::Vector3d& at) {
    std::vector<cg::Voxel> v(3);
    for (int i = 0; i < 3; ++i)
      v[static_cast<std::size_t>(i)].c_B = at + Eigen::Vector3d(0.0, 0.0, kVoxel * i);
    return v;
  };
  cg::HumanSpeedEstimate body_e, near_e, far_e;
  for (int k = 0; k < 8; ++k) {
    const double x = 1.6 - 1.0 * static_cast<double>(k) / 30.0;
    const std::vector<cg::Voxel> b = body_at(x, 0.0, rng);
    // Voxel centres 0.2 m beside the body's outermost ones (more than the two-voxel gap that
    // joins a person, within attach_m), and 1.36 m to the side of them.
    const Eigen::Vector3d near_at(1.50, -0.34, 0.50);
    const Eigen::Vector3d far_at(1.50, 1.50, 0.50);
    std::vector<cg::Voxel> frame = map_of(b, patch(near_at));
    frame = map_of(frame, patch(far_at));
    tracker.add_frame(k * kFrameNs, frame);
    (void)tracker.estimate(robot);
    body_e = person_of(tracker, b);
    near_e = tracker.person_at(near_at);
    far_e = tracker.person_at(far_at);
  }
  ASSERT_TRUE(body_e.known);
  EXPECT_NEAR(body_e.approach_m_per_s, 1.0, 0.3);
  ASSERT_TRUE(near_e.known);
  EXPECT_EQ(near_e.upper_m_per_s, body_e.upper_m_per_s);
  EXPECT_FALSE(far_e.known);
}
