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

#include "perception/human_speed.hpp"
#include "support/allocation_counter.hpp"
#include "support/test_support.hpp"

namespace cg = cobot_guard;

namespace {

constexpr double kVoxel = 0.04;
constexpr std::int64_t kFrameNs = 33'333'333;  // 30 Hz

/// Voxel centres of a 0.3 x 0.3 x 1.0 m body whose front face is at x = front_x (it faces -x),
/// from 600 random surface-and-volume samples, snapped to the 4 cm grid like the map does.
std::vector<cg::Voxel> body(double front_x, std::mt19937& rng, const Eigen::Isometry3d& X) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<cg::Voxel> v;
  for (int i = 0; i < 600; ++i) {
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
  return {6, 2.0, 0.2};
}

/// Runs `frames` frames of a body approaching at `speed` from 1.5 m; returns the last estimate.
cg::HumanSpeedEstimate approach(double speed, int frames, std::mt19937& rng,
                                const Eigen::Isometry3d& X = Eigen::Isometry3d::Identity()) {
  cg::HumanSpeedTracker tracker(params(), 5000);
  const cg::CapsuleB robot[] = {link(0.0, X)};
  cg::HumanSpeedEstimate e;
  for (int k = 0; k < frames; ++k) {
    const double t = static_cast<double>(k) * 1.0 / 30.0;
    tracker.add_frame(k * kFrameNs, body(1.5 - speed * t, rng, X));
    e = tracker.estimate(robot);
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
    tracker.add_frame(k * kFrameNs, body(1.2, rng, Eigen::Isometry3d::Identity()));
    const cg::CapsuleB robot[] = {
        link(static_cast<double>(k) / 30.0, Eigen::Isometry3d::Identity())};
    e = tracker.estimate(robot);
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
  tracker.add_frame(0, body(1.5, rng, I));
  tracker.add_frame(kFrameNs, body(1.5, rng, I));
  EXPECT_FALSE(tracker.estimate(robot).known) << "two frames are too few";
  tracker.add_frame(2 * kFrameNs, body(1.5, rng, I));
  EXPECT_TRUE(tracker.estimate(robot).known);
  tracker.add_frame(3 * kFrameNs, {});  // nobody: somebody left or the view emptied
  EXPECT_FALSE(tracker.estimate(robot).known);
  for (int k = 4; k < 10; ++k)
    tracker.add_frame(k * kFrameNs, body(1.5, rng, I));
  EXPECT_TRUE(tracker.estimate(robot).known) << "the empty frame has left the window";
  tracker.add_frame(10 * kFrameNs + 300'000'000, body(1.5, rng, I));  // a 0.3 s gap
  EXPECT_FALSE(tracker.estimate(robot).known);
  tracker.clear();
  EXPECT_FALSE(tracker.estimate(robot).known);
  // More voxels than the tracker keeps: unknown, not a partial (optimistic) map.
  cg::HumanSpeedTracker small(params(), 10);
  for (int k = 0; k < 6; ++k)
    small.add_frame(k * kFrameNs, body(1.5, rng, I));
  EXPECT_FALSE(small.estimate(robot).known);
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
