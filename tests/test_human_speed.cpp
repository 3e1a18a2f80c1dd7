// Measured human speed (perception/human_speed.hpp): a box of body points moving at a known
// speed towards a robot capsule, voxelised at 4 cm and resampled every frame (voxel flicker),
// seen at 30 Hz. The estimate's upper bound must not fall below the true speed, the robot's
// own motion must drop out, and doubtful windows must give no estimate.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>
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
  std::set<std::array<long, 3>> seen;  // each voxel once, in O(n log n) (ASan runs it slowly)
  for (int i = 0; i < 1500; ++i) {
    const Eigen::Vector3d p(front_x + 0.3 * u(rng), -0.15 + 0.3 * u(rng), 0.3 + 1.0 * u(rng));
    const Eigen::Vector3d k = (p / kVoxel).array().floor().matrix();
    if (!seen.insert({std::lround(k.x()), std::lround(k.y()), std::lround(k.z())}).second)
      continue;
    cg::Voxel vox;
    vox.c_B = (k + Eigen::Vector3d::Constant(0.5)) * kVoxel;
    v.push_back(vox);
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
  return tracker.person_at(at, 1);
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
  EXPECT_FALSE(tracker.person_at(frame.front().c_B, 1).known);
  EXPECT_EQ(tracker.people(), 0u);
  EXPECT_FALSE(add(4 * kFrameNs, body(1.5, rng, I)).known) << "a new track after nobody";
  EXPECT_FALSE(add(5 * kFrameNs, body(1.5, rng, I)).known);
  EXPECT_TRUE(add(6 * kFrameNs, body(1.5, rng, I)).known) << "three frames of the new track";
  EXPECT_FALSE(add(6 * kFrameNs + 300'000'000, body(1.5, rng, I)).known) << "a 0.3 s gap";
  tracker.clear();
  EXPECT_FALSE(tracker.estimate(robot).known);
  EXPECT_FALSE(tracker.person_at(frame.front().c_B, 1).known);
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
  const auto key = [](const cg::Voxel& v) {
    return std::array<long, 3>{std::lround(v.c_B.x() / kVoxel - 0.5),
                               std::lround(v.c_B.y() / kVoxel - 0.5),
                               std::lround(v.c_B.z() / kVoxel - 0.5)};
  };
  std::set<std::array<long, 3>> seen;
  for (const cg::Voxel& v : a)
    seen.insert(key(v));
  std::vector<cg::Voxel> out = a;
  for (const cg::Voxel& v : b) {
    if (seen.insert(key(v)).second)
      out.push_back(v);
  }
  return out;
}

/// The speed of the person at the voxel of `part` nearest to its box's centre (an inner voxel,
/// not a stray one at the surface).
cg::HumanSpeedEstimate person_of(const cg::HumanSpeedTracker& tracker,
                                 const std::vector<cg::Voxel>& part, std::uint16_t link = 1) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const cg::Voxel& v : part)
    mean += v.c_B / static_cast<double>(part.size());
  const auto inner = std::min_element(part.begin(), part.end(), [&](const auto& a, const auto& b) {
    return (a.c_B - mean).squaredNorm() < (b.c_B - mean).squaredNorm();
  });
  return tracker.person_at(inner->c_B, link);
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
      ASSERT_GE(walker_speed, 1.4);  // 1.6 m/s, as fitted over 6 frames
    }
    if (k >= 16) {  // merged (the walker touches the standing body) and standing for 0.2 s
      EXPECT_EQ(e.upper_m_per_s, e_s.upper_m_per_s) << "one person now";
      // Known again (its own fit over the frames since the merge), and at least the walker's
      // 1.6 m/s (less the fit's spread), the walker's bound before the merge as its floor.
      EXPECT_TRUE(e.known) << "frame " << k;
      EXPECT_GE(e.upper_m_per_s, walker_speed - 1e-9) << "frame " << k;
      EXPECT_GE(e.upper_m_per_s, 1.4) << "frame " << k;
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
    near_e = tracker.person_at(near_at, 1);
    far_e = tracker.person_at(far_at, 1);
  }
  ASSERT_TRUE(body_e.known);
  EXPECT_NEAR(body_e.approach_m_per_s, 1.0, 0.3);
  // Beside the body and no nearer to the link than it: the body's speed, 1.0 m/s.
  ASSERT_TRUE(near_e.known);
  EXPECT_NEAR(near_e.approach_m_per_s, 1.0, 0.3);
  EXPECT_EQ(near_e.upper_m_per_s, body_e.upper_m_per_s);
  EXPECT_FALSE(far_e.known);
  EXPECT_EQ(far_e.upper_m_per_s, 0.0) << "no floor from a person far away";
}

// A patch ahead of its person, nearer to the link than any voxel of theirs (a hand reaching
// out, split from the body by an occlusion), moves at a speed no fit shows (review of item 8):
// it has no known speed, with the person's as a floor, so the monitor takes at least the
// larger ISO 13855 constant there.
TEST(HumanSpeed, APatchAheadOfItsPersonHasNoKnownSpeed) {
  std::mt19937 rng(cg::test::test_seed() + 3);
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  const cg::CapsuleB robot[] = {link(0.0, I)};
  cg::HumanSpeedTracker tracker(params(), 5000);
  cg::HumanSpeedEstimate body_e, hand_e;
  for (int k = 0; k < 8; ++k) {
    const std::vector<cg::Voxel> b = body_at(1.2, 0.0, rng);  // standing
    // A hand of 3 voxels seen in the last three frames, reaching at 2 m/s from 0.1 m ahead of
    // the body (x 1.1 to 0.97: within attach_m of the body's box).
    std::vector<cg::Voxel> hand;
    if (k >= 5) {
      const double hand_x = (std::floor((1.1 - 2.0 * (k - 5) / 30.0) / kVoxel) + 0.5) * kVoxel;
      hand.resize(3);
      for (int i = 0; i < 3; ++i)
        hand[static_cast<std::size_t>(i)].c_B = Eigen::Vector3d(hand_x, 0.02, 0.9 + kVoxel * i);
    }
    tracker.add_frame(k * kFrameNs, map_of(b, hand));
    (void)tracker.estimate(robot);
    body_e = person_of(tracker, b);
    if (!hand.empty()) {
      hand_e = tracker.person_at(hand.front().c_B, 1);
      EXPECT_FALSE(hand_e.known) << "frame " << k;
    }
  }
  ASSERT_TRUE(body_e.known);
  EXPECT_LT(body_e.upper_m_per_s, 0.5);
}

// A person split in two (the hand and forearm cut from the body by the arm in front of them):
// each part starts a track of its own, with the person's speed as its floor; the body does not
// keep a history whose nearest part it no longer has (review: the heir read 0.2 m/s for three
// frames of a 1.6 m/s walk).
TEST(HumanSpeed, BothPartsOfASplitKeepThePersonsSpeed) {
  std::mt19937 rng(cg::test::test_seed() + 4);
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  const cg::CapsuleB robot[] = {link(0.0, I)};
  // The hand a person of its own after the split (3 x 3 x 3 voxels), or a patch (3 x 3 x 1).
  for (const int depth : {3, 1}) {
    cg::HumanSpeedTracker tracker(params(), 5000);
    for (int k = 0; k < 16; ++k) {
      const double x = 2.2 - 1.6 * static_cast<double>(k) / 30.0;  // the body's front
      const std::vector<cg::Voxel> b = body_at(x, 0.0, rng);
      // The forearm: a 0.32 m bar of 2 x 2 voxels ahead of the body at chest height, joined to
      // it until frame 8, then 0.16 m of it hidden (a gap of four voxels).
      std::vector<cg::Voxel> arm;
      const double x0 = (std::floor(x / kVoxel) + 0.5) * kVoxel;
      for (int i = 1; i <= 8; ++i) {
        if (k >= 8 && i >= 5)
          continue;  // hidden
        for (int j = 0; j < 2; ++j) {
          for (int h = 0; h < 2; ++h) {
            cg::Voxel v;
            v.c_B = Eigen::Vector3d(x0 - kVoxel * i, 0.02 + kVoxel * j, 1.02 + kVoxel * h);
            arm.push_back(v);
          }
        }
      }
      std::vector<cg::Voxel> hand;  // the hand: 3 x 3 x 3 voxels at the forearm's far end
      for (int i = 0; i < depth; ++i)
        for (int j = 0; j < 3; ++j)
          for (int h = 0; h < 3; ++h) {
            cg::Voxel v;
            v.c_B = Eigen::Vector3d(x0 - kVoxel * (9 + i), -0.02 + kVoxel * j, 1.02 + kVoxel * h);
            hand.push_back(v);
          }
      tracker.add_frame(k * kFrameNs, map_of(map_of(b, arm), hand));
      (void)tracker.estimate(robot);
      const cg::HumanSpeedEstimate e_body = person_of(tracker, b);
      const cg::HumanSpeedEstimate e_hand = tracker.person_at(hand.front().c_B, 1);
      if (k == 7) {
        ASSERT_TRUE(e_body.known && e_hand.known);
        ASSERT_EQ(e_body.upper_m_per_s, e_hand.upper_m_per_s) << "one person before the split";
        ASSERT_GE(e_body.upper_m_per_s, 1.4);
      }
      if (k >= 8) {  // split: each part known at 1.6 m/s or more, or unknown with that floor
        EXPECT_GE(e_body.upper_m_per_s, 1.4)
            << "depth " << depth << ", frame " << k << (e_body.known ? "" : " unknown");
        EXPECT_GE(e_hand.upper_m_per_s, 1.4)
            << "depth " << depth << ", frame " << k << (e_hand.known ? "" : " unknown");
      }
    }
  }
}

// The speed towards each link (review of item 8): a person walks at 1.6 m/s along a long link,
// 0.4 m beside its axis all the way, straight at a short link (the tool) ahead. Towards the long
// link nobody approaches; towards the tool the person comes at 1.6 m/s, and the tool's pairs
// take that. Everything at negative coordinates (the grid's keys below zero).
TEST(HumanSpeed, EachLinkHasItsOwnApproachSpeed) {
  std::mt19937 rng(cg::test::test_seed() + 5);
  cg::CapsuleB long_link, tool;
  long_link.a = Eigen::Vector3d(-3.0, -1.0, 0.9);
  long_link.b = Eigen::Vector3d(-0.5, -1.0, 0.9);
  long_link.radius_m = 0.06;
  long_link.link = 1;
  tool.a = Eigen::Vector3d(-0.45, -1.0, 0.9);
  tool.b = Eigen::Vector3d(-0.35, -1.0, 0.9);
  tool.radius_m = 0.05;
  tool.link = 2;
  const cg::CapsuleB robot[] = {long_link, tool};
  cg::HumanSpeedTracker tracker(params(), 5000);
  cg::HumanSpeedEstimate to_long, to_tool;
  for (int k = 0; k < 10; ++k) {
    // The body's 0.3 m front face at x = -2.6 + 1.6 t, beside the long link (y from -0.56).
    const double x = -2.6 + 1.6 * static_cast<double>(k) / 30.0 - 0.3;
    const std::vector<cg::Voxel> b = body_at(x, -0.44 - 0.12, rng);
    tracker.add_frame(k * kFrameNs, b);
    (void)tracker.estimate(robot);
    to_long = person_of(tracker, b, 1);
    to_tool = person_of(tracker, b, 2);
  }
  ASSERT_TRUE(to_long.known && to_tool.known);
  EXPECT_LT(to_long.upper_m_per_s, 0.5);
  EXPECT_NEAR(to_tool.approach_m_per_s, 1.6, 0.3);
  EXPECT_GE(to_tool.upper_m_per_s, 1.4);
}

// Somebody appearing next to where somebody else vanished in the same frame (review: the new
// one took the old one's history and was known at once, 0.01 m/s, while running at 2 m/s): a
// new track, with no known speed until three frames of its own.
TEST(HumanSpeed, SomebodyNewNextToSomebodyGoneIsANewTrack) {
  std::mt19937 rng(cg::test::test_seed() + 6);
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  const cg::CapsuleB robot[] = {link(0.0, I)};
  cg::HumanSpeedTracker tracker(params(), 5000);
  for (int k = 0; k < 6; ++k) {
    tracker.add_frame(k * kFrameNs, body_at(1.2, 0.0, rng));
    (void)tracker.estimate(robot);
  }
  for (int k = 6; k < 9; ++k) {
    // Gone; the runner's body beside where the standing one was (their boxes touch).
    const std::vector<cg::Voxel> r = body_at(1.2 - 2.0 * (k - 6) / 30.0, 0.32, rng);
    tracker.add_frame(k * kFrameNs, r);
    (void)tracker.estimate(robot);
    const cg::HumanSpeedEstimate e = person_of(tracker, r);
    if (k < 8) {
      EXPECT_FALSE(e.known) << "frame " << k << ": " << e.upper_m_per_s;
    }
  }
}

// A runner (2.6 m/s, known) joined by somebody who came into view a frame before (no fit, no
// floor): the merged person has no known speed while the track lasts, and keeps the runner's
// as its floor (second review: the unknown swallowed it, and the pair took the ISO 13855
// walking speed, 1.6 m/s). Solid bodies: their voxel-rounded distances lie on a line, so the
// bound rests on the grid's rounding term alone (second review).
TEST(HumanSpeed, ANewcomerWhoJoinsARunnerKeepsTheRunnersSpeed) {
  const auto box = [](std::vector<cg::Voxel>& v, double x0, double y0, double y1) {
    for (double x = x0; x < x0 + 0.2 - 1e-9; x += kVoxel)
      for (double y = y0; y < y1 - 1e-9; y += kVoxel)
        for (double z = 0.4; z < 1.2 - 1e-9; z += kVoxel) {
          cg::Voxel w;
          w.c_B = ((Eigen::Vector3d(x, y, z) / kVoxel).array().floor() + 0.5).matrix() * kVoxel;
          v.push_back(w);
        }
  };
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  const cg::CapsuleB robot[] = {link(0.0, I)};
  cg::HumanSpeedTracker tracker(params(), 5000);
  for (int k = 0; k < 16; ++k) {
    const double x = 3.0 - 2.6 * k / 30.0;
    std::vector<cg::Voxel> runner, other;
    box(runner, x, -0.2, 0.2);
    if (k == 7)
      box(other, x, 0.36, 0.6);  // four voxels of air: apart
    if (k >= 8)
      box(other, x, 0.24, 0.48);  // beside the runner: one cluster
    tracker.add_frame(k * kFrameNs, map_of(runner, other));
    (void)tracker.estimate(robot);
    const cg::HumanSpeedEstimate e = person_of(tracker, runner);
    if (k >= 6) {
      EXPECT_GE(e.upper_m_per_s, 2.6) << "frame " << k << (e.known ? "" : " unknown");
    }
  }
}
