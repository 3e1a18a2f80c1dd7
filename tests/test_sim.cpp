// The simulated cell's parts: body model, ray casting, ground-truth distances, robot plant.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "perception/cloud_decode.hpp"
#include "sim/body.hpp"
#include "sim/ground_truth.hpp"
#include "sim/plant.hpp"
#include "sim/raycast.hpp"
#include "support/test_support.hpp"

namespace cg = cobot_guard;
namespace sim = cobot_guard::sim;
using Eigen::Vector3d;

TEST(Body, ScalesWithHeightAndCarriesEveryRegion) {
  for (const double H : {1.5, 1.75, 1.95}) {
    sim::BodyPose pose;
    pose.height_m = H;
    pose.xy_m = Eigen::Vector2d(1.0, -2.0);
    pose.yaw_rad = 0.7;
    const sim::Body body = sim::body_capsules(pose);
    double top = -1, bottom = 1e9;
    std::set<int> regions;
    for (const auto& c : body) {
      top = std::max({top, c.a.z() + c.radius_m, c.b.z() + c.radius_m});
      bottom = std::min({bottom, c.a.z() - c.radius_m, c.b.z() - c.radius_m});
      regions.insert(c.region);
    }
    EXPECT_NEAR(top, H, 1e-9);            // head top at the height
    EXPECT_NEAR(bottom, 0.01 * H, 1e-9);  // feet just above the floor
    EXPECT_EQ(regions, (std::set<int>{1, 3, 5, 6, 7, 8, 9, 10, 11, 12}));
    // The head is above the floor position.
    EXPECT_EQ(body[8].region, 1);  // the head, above the floor position
    EXPECT_NEAR(body[8].a.x(), 1.0, 1e-9);
    EXPECT_NEAR(body[8].a.y(), -2.0, 1e-9);
  }
}

TEST(Body, ReachingHandTouchesTheTargetWhenInReach) {
  sim::BodyPose pose;
  pose.height_m = 1.8;
  pose.reach_target_W = Vector3d(0.5, -0.3, 1.2);
  pose.reach_hand = sim::Hand::kRight;
  const sim::Body body = sim::body_capsules(pose);
  const sim::LabeledCapsule& hand = body[11];  // the right arm is added first: 9, 10, 11
  ASSERT_EQ(hand.region, 10);
  EXPECT_NEAR((hand.b - *pose.reach_target_W).norm(), hand.radius_m, 1e-9);
  // Out of reach: the arm is straight, at full length, pointing at it.
  pose.reach_target_W = Vector3d(3.0, 0.0, 1.4);
  const sim::Body far = sim::body_capsules(pose);
  const Vector3d shoulder = far[9].a;
  EXPECT_NEAR((far[11].b - shoulder).norm() + far[11].radius_m, sim::arm_reach_m(1.8), 1e-9);
}

TEST(RayCast, CapsuleAndBoxClosedForms) {
  const sim::LabeledCapsule c{Vector3d(-1, 0, 1), Vector3d(1, 0, 1), 0.2, 5};
  EXPECT_NEAR(sim::ray_capsule(Vector3d(0, 0, 5), Vector3d(0, 0, -1), c), 3.8, 1e-12);
  // Along the axis: hits the end sphere.
  EXPECT_NEAR(sim::ray_capsule(Vector3d(-5, 0, 1), Vector3d(1, 0, 0), c), 3.8, 1e-12);
  // Grazing the end sphere at 45 degrees from its centre line: t = 5 - 0.2.
  EXPECT_NEAR(sim::ray_capsule(Vector3d(1, 0, 6), Vector3d(0, 0, -1), c), 4.8, 1e-12);
  EXPECT_TRUE(std::isinf(sim::ray_capsule(Vector3d(0, 1, 5), Vector3d(0, 0, -1), c)));
  EXPECT_TRUE(std::isinf(sim::ray_capsule(Vector3d(0, 0, 5), Vector3d(0, 0, 1), c)));
  EXPECT_NEAR(
      sim::ray_box(Vector3d(0, 0, 5), Vector3d(0, 0, -1), Vector3d(-1, -1, 0), Vector3d(1, 1, 2)),
      3.0, 1e-12);
  EXPECT_TRUE(std::isinf(
      sim::ray_box(Vector3d(3, 0, 5), Vector3d(0, 0, -1), Vector3d(-1, -1, 0), Vector3d(1, 1, 2))));
}

TEST(RayCast, FloorDepthPersonLabelsAndDropout) {
  sim::SensorModel s;
  s.name = "cam";
  s.X_WS.translation() = Vector3d(0, 0, 3.0);
  s.X_WS.linear() = Eigen::AngleAxisd(M_PI, Vector3d::UnitX()).toRotationMatrix();  // down
  s.width_px = 64;
  s.height_px = 48;
  s.fov_horizontal_deg = 80;
  s.fov_vertical_deg = 60;
  s.range_min_m = 0.1;
  s.range_max_m = 10;
  s.labels = true;
  sim::SceneGeometry scene;
  scene.floor_z_m = 0.0;
  std::mt19937 rng(cg::test::test_seed());
  cg::PointCloudSample cloud;
  sim::render_depth(s, scene, rng, 42, cloud);
  const auto layout = cg::check_cloud_layout(cloud);
  ASSERT_TRUE(layout.ok) << layout.error;
  cg::DecodedCloud d;
  d.p_S.reserve(64 * 48);
  d.label.reserve(64 * 48);
  ASSERT_TRUE(cg::decode_cloud(cloud, layout.layout, 0.0, d).ok);
  ASSERT_EQ(d.p_S.size(), 64u * 48u);
  for (const auto& p : d.p_S)
    EXPECT_NEAR(p.z(), 3.0, 1e-5);  // flat floor 3 m below
  // A person under the sensor: the pixels that see them carry their regions.
  sim::BodyPose pose;
  const sim::Body body = sim::body_capsules(pose);
  scene.capsules.assign(body.begin(), body.end());
  sim::render_depth(s, scene, rng, 43, cloud);
  ASSERT_TRUE(cg::decode_cloud(cloud, layout.layout, 0.0, d).ok);
  std::set<int> seen;
  for (std::size_t i = 0; i < d.p_S.size(); ++i) {
    if (d.label[i] != 0) {
      seen.insert(d.label[i]);
      EXPECT_LT(d.p_S[i].z(), 3.0 - 1.0);  // closer than the floor
    }
  }
  EXPECT_TRUE(seen.count(1));  // the top of the head is seen from above
  // Dropout: about the configured fraction of pixels have no return (3 sigma).
  s.dropout = 0.2;
  sim::render_depth(s, scene, rng, 44, cloud);
  ASSERT_TRUE(cg::decode_cloud(cloud, layout.layout, 1.0, d).ok);
  const double frac = static_cast<double>(d.non_finite) / (64.0 * 48.0);
  EXPECT_NEAR(frac, 0.2, 3 * std::sqrt(0.2 * 0.8 / (64.0 * 48.0)));
}

TEST(Raycast, EachPixelNamesTheCapsuleItsReturnLiesOn) {
  // The ground truth of what a camera saw (scenario expectations hidden_from and seen_by): a
  // pixel names the capsule its return lies on, and none when a box in front hides it or the
  // return is dropped. The camera looks straight down from 3 m; a horizontal capsule lies 1 m
  // below it, across the image's centre row.
  sim::SensorModel s;
  s.name = "cam";
  s.X_WS.translation() = Vector3d(0, 0, 3.0);
  s.X_WS.linear() = Eigen::AngleAxisd(M_PI, Vector3d::UnitX()).toRotationMatrix();
  s.width_px = 40;
  s.height_px = 30;
  s.fov_horizontal_deg = 60;
  s.fov_vertical_deg = 45;
  s.range_min_m = 0.1;
  s.range_max_m = 10;
  sim::SceneGeometry scene;
  scene.capsules.push_back({Vector3d(-0.5, 0, 2.0), Vector3d(0.5, 0, 2.0), 0.1, 5});
  std::mt19937 rng(cg::test::test_seed());
  cg::PointCloudSample cloud;
  std::vector<int> hit;
  sim::render_depth(s, scene, rng, 0, cloud, &hit);
  ASSERT_EQ(hit.size(), 40u * 30u);
  // The capsule spans x in [-0.6, 0.6] and y in [-0.1, 0.1] at 1 m: tan 30 deg = 0.577 of the
  // half width, so the pixel columns whose centres lie within |x| < 0.5 m, and the rows within
  // |y| < 0.08 m (inside the radius there), all see it.
  const sim::PixelRays rays(s);
  int on = 0, expected_on = 0;
  for (int v = 0; v < 30; ++v) {
    for (int u = 0; u < 40; ++u) {
      const Vector3d r = rays.ray_S(u, v) / rays.ray_S(u, v).z();  // at 1 m along z
      const bool inside = std::abs(r.x()) < 0.5 && std::abs(r.y()) < 0.08;
      const int h = hit[static_cast<std::size_t>(v * 40 + u)];
      on += h == 0;
      expected_on += inside;
      if (inside) {
        EXPECT_EQ(h, 0) << u << "," << v;
      }
      EXPECT_TRUE(h == 0 || h == -1);
    }
  }
  EXPECT_GE(on, expected_on);
  EXPECT_GT(expected_on, 0);
  // A box between the camera and the capsule hides it: no pixel names it.
  scene.boxes.emplace_back(Vector3d(-2, -2, 2.3), Vector3d(2, 2, 2.4));
  sim::render_depth(s, scene, rng, 0, cloud, &hit);
  EXPECT_EQ(std::count(hit.begin(), hit.end(), 0), 0);
}

TEST(GroundTruth, CapsuleBoxDistanceHasItsClosedForms) {
  const Eigen::AlignedBox3d box(Vector3d(0, 0, 0), Vector3d(1, 1, 1));
  // Parallel to the face x = 1, 0.5 m off, radius 0.1: 0.4.
  EXPECT_NEAR(
      sim::capsule_box_distance({Vector3d(1.5, 0.2, 0.5), Vector3d(1.5, 0.8, 0.5), 0.1, 0}, box),
      0.4, 1e-9);
  // Off the edge x = y = 1 at z = 0.5, the segment leaving it diagonally: its end (2, 2)
  // is nearest at sqrt(2) from the edge, less the radius.
  EXPECT_NEAR(sim::capsule_box_distance({Vector3d(3, 3, 0.5), Vector3d(2, 2, 0.5), 0.2, 0}, box),
              std::sqrt(2.0) - 0.2, 1e-9);
  // Passing over the corner (1, 1, 1) crosswise, 0.3 m above it: its nearest point is
  // interior to the segment.
  EXPECT_NEAR(sim::capsule_box_distance({Vector3d(2, 0, 1.3), Vector3d(0, 2, 1.3), 0.05, 0}, box),
              0.3 - 0.05, 1e-9);
  // Through the box, and touching: 0.
  EXPECT_EQ(sim::capsule_box_distance({Vector3d(-1, 0.5, 0.5), Vector3d(2, 0.5, 0.5), 0.1, 0}, box),
            0.0);
  EXPECT_NEAR(
      sim::capsule_box_distance({Vector3d(1.1, 0, 0.5), Vector3d(1.1, 1, 0.5), 0.1, 0}, box), 0.0,
      1e-12);
}

TEST(GroundTruth, SegmentDistanceAgainstDenseSampling) {
  std::mt19937 rng(cg::test::test_seed());
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const Vector3d p0(u(rng), u(rng), u(rng)), p1(u(rng), u(rng), u(rng));
    const Vector3d q0(u(rng), u(rng), u(rng)), q1(u(rng), u(rng), u(rng));
    const sim::SegmentPair s = sim::segment_distance(p0, p1, q0, q1);
    double sampled = 1e9;
    for (int i = 0; i <= 200; ++i) {
      for (int j = 0; j <= 200; ++j) {
        sampled =
            std::min(sampled, (p0 + (p1 - p0) * i / 200.0 - q0 - (q1 - q0) * j / 200.0).norm());
      }
    }
    EXPECT_LE(s.distance, sampled + 1e-12);
    EXPECT_NEAR(s.distance, sampled, 0.02);
    EXPECT_NEAR((s.on_p - s.on_q).norm(), s.distance, 1e-12);
  }
  // Parallel segments 1 apart.
  EXPECT_NEAR(sim::segment_distance(Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(0.5, 1, 0),
                                    Vector3d(2, 1, 0))
                  .distance,
              1.0, 1e-12);
}

TEST(GroundTruth, TrueSeparationOfCapsules) {
  const std::array<sim::LabeledCapsule, 1> person{
      sim::LabeledCapsule{Vector3d(1, 0, 0), Vector3d(1, 0, 1), 0.1, 10}};
  const std::array<sim::LabeledCapsule, 1> robot{
      sim::LabeledCapsule{Vector3d(0, 0, 0.5), Vector3d(0.5, 0, 0.5), 0.05, 0}};
  const sim::TrueSeparation t = sim::true_separation(person, robot);
  EXPECT_NEAR(t.distance_m, 0.5 - 0.15, 1e-12);
  EXPECT_EQ(t.region, 10);
}

namespace {
std::vector<sim::TrajectoryPoint> line(double T) {
  return {{0.0, {0.0, 0.0}}, {T, {1.0, -2.0}}};
}
}  // namespace

TEST(Plant, NominalTimeWithFullScaleAndTwiceAsLongAtHalf) {
  const double dt = 0.002, T = 2.0;
  sim::PlantParams p{4.0, 4.0, 0.05, false, {}, 0.0};  // ramps in 0.25 s
  for (const double scale : {1.0, 0.5}) {
    sim::RobotPlant plant(line(T), p);
    double t = 0;
    while (!plant.finished() && t < 10) {
      plant.on_scaling(t, scale);
      t += dt;
      plant.step(t, dt);
    }
    // Finishing time: T / scale plus half the ramp time (scale / 4 /s) lost at the start, and
    // as much at the end, where the robot arrives at rest (decelerating at 4 /s).
    EXPECT_NEAR(t, T / scale + 2.0 * 0.5 * scale / 4.0, 2 * dt) << "scale " << scale;
    EXPECT_NEAR(plant.q()[0], 1.0, 1e-12);
    EXPECT_NEAR(plant.q()[1], -2.0, 1e-12);
  }
}

// Issue 13 item 3: a robot reverses a joint only within its acceleration limit. The path
// 0 -> 1 -> 0 rad at 1 rad/s nominal reverses at the waypoint; with 10 rad/s^2 the joint must
// slow to rest there and pick up speed again (a point-to-point move, as a robot's program
// makes). Closed form: the rate falls at 10 / 1 per second and rises at 0.9 of that (the rest is
// the joint's own tracking margin), so a segment loses half of its 1 / 9 s ramp up and half of
// its 0.1 s ramp down: it takes 1 + 1 / 18 + 1 / 20 s, and the turn is at q = 1.
TEST(Plant, ReversesOnlyWithinItsJointLimits) {
  const double dt = 0.002, a = 10.0;
  sim::PlantParams p{0.0, 1000.0, 0.05, false, {a}, 0.0};
  sim::RobotPlant plant({{0.0, {0.0}}, {1.0, {1.0}}, {2.0, {0.0}}}, p);
  double t = 0, qd_prev = 0, accel_max = 0, q_max = 0, t_turn = -1;
  while (!plant.finished() && t < 5) {
    plant.on_scaling(t, 1.0);
    t += dt;
    plant.step(t, dt);
    accel_max = std::max(accel_max, std::abs(plant.qd()[0] - qd_prev) / dt);
    if (plant.q()[0] > q_max) {
      q_max = plant.q()[0];
      t_turn = t;
    }
    qd_prev = plant.qd()[0];
  }
  EXPECT_LE(accel_max, a * 1.05);  // an instant reversal is 2 rad/s in one 2 ms step: 1000
  EXPECT_NEAR(q_max, 1.0, 1e-3);   // the joint tracks the path within a few mrad at most
  const double segment_s = 1.0 + 1.0 / 18.0 + 1.0 / 20.0;
  EXPECT_NEAR(t_turn, segment_s, 3 * dt);
  EXPECT_NEAR(t, 2.0 * segment_s, 3 * dt);
}

// A slight bend is no stop (review of item 3): joint 0 goes on from 3.0 to 2.97 rad/s nominal
// at the waypoint, a change of 0.03 rad/s per unit rate, which 10 rad/s^2 makes within one 2 ms
// step at any rate up to 10 x 0.002 / 0.03 = 0.667: the robot slows to that rate there (not to
// rest) and its joint acceleration stays within the limit.
TEST(Plant, BendsWithoutStopping) {
  const double dt = 0.002, a = 10.0;
  sim::PlantParams p{0.0, 1000.0, 0.05, false, {a}, 0.0};
  sim::RobotPlant plant({{0.0, {0.0}}, {1.0, {3.0}}, {2.0, {5.97}}}, p);
  double t = 0, qd_prev = 0, accel_max = 0, rate_min_mid = 1.0;
  while (!plant.finished() && t < 5) {
    plant.on_scaling(t, 1.0);
    t += dt;
    plant.step(t, dt);
    if (t > 0.5 && plant.path_time_s() < 1.9)
      rate_min_mid = std::min(rate_min_mid, plant.rate());
    accel_max = std::max(accel_max, std::abs(plant.qd()[0] - qd_prev) / dt);
    qd_prev = plant.qd()[0];
  }
  EXPECT_LE(accel_max, a * 1.05);
  EXPECT_NEAR(rate_min_mid, a * dt / 0.03, 0.01);
}

namespace {
/// The path's position at nominal time s (linear between waypoints), computed here apart from
/// the plant.
double path_at(const std::vector<sim::TrajectoryPoint>& path, double s) {
  if (s <= path.front().t_s)
    return path.front().q[0];
  for (std::size_t k = 1; k < path.size(); ++k) {
    if (s <= path[k].t_s) {
      const double f = (s - path[k - 1].t_s) / (path[k].t_s - path[k - 1].t_s);
      return path[k - 1].q[0] + f * (path[k].q[0] - path[k - 1].q[0]);
    }
  }
  return path.back().q[0];
}

struct Followed {
  double deviation = 0.0, accel = 0.0, speed = 0.0;
};

/// Runs `path` at scale 1 for `seconds`; the largest deviation of the joint from the path, its
/// largest acceleration and speed.
Followed follow(const std::vector<sim::TrajectoryPoint>& path, double a, bool loop,
                double seconds) {
  const double dt = 0.002;
  sim::PlantParams p{0.0, 2.0, 0.05, loop, {a}, 0.0};
  sim::RobotPlant plant(path, p);
  Followed f;
  double t = 0, qd_prev = 0;
  while (t < seconds && !plant.finished()) {
    plant.on_scaling(t, 1.0);
    t += dt;
    plant.step(t, dt);
    f.deviation =
        std::max(f.deviation, std::abs(plant.q()[0] - path_at(path, plant.path_time_s())));
    f.accel = std::max(f.accel, std::abs(plant.qd()[0] - qd_prev) / dt);
    f.speed = std::max(f.speed, std::abs(plant.qd()[0]));
    qd_prev = plant.qd()[0];
  }
  return f;
}
}  // namespace

// The second review of item 3: a program that holds still at a waypoint (two waypoints at the
// same place) left the hold with a jump to full speed, and the joint clamp then swung the
// robot for ever (8 rad/s, far beyond the path). Leaving a hold the robot starts from rest
// within its limit; the joint stays on the path (within 5 mrad: while the rate rises at the
// joint's limit out of a corner, every step's velocity change is at the limit, so a lag from
// the crossing step is caught up only once the rate is 1), never more than 1 % faster than the
// path's nominal speed (the catching up).
TEST(Plant, LeavesAHoldFromRestAndStaysOnThePath) {
  const std::vector<sim::TrajectoryPoint> path{
      {0.0, {0.0}}, {1.0, {1.0}}, {2.0, {1.0}}, {3.0, {4.0}}, {4.0, {0.0}}};
  for (const double a : {1.0, 5.0, 50.0}) {  // third review: at 1 rad/s^2 it still swung
    const Followed f = follow(path, a, false, 40.0);
    EXPECT_LE(f.deviation, 5e-3) << "a " << a;
    EXPECT_LE(f.accel, a * 1.05) << "a " << a;
    EXPECT_LE(f.speed, 4.0 * 1.01) << "a " << a;  // the fastest segment: 4 rad in 1 s
  }
  // A program that ends on a hold finishes (it stayed short of its end for ever).
  const double dt = 0.002;
  sim::PlantParams p{0.0, 2.0, 0.05, false, {5.0}, 0.0};
  sim::RobotPlant plant({{0.0, {0.0}}, {1.0, {1.0}}, {2.0, {1.0}}}, p);
  double t = 0;
  while (t < 10.0 && !plant.finished()) {
    plant.on_scaling(t, 1.0);
    t += dt;
    plant.step(t, dt);
  }
  EXPECT_TRUE(plant.finished());
  EXPECT_NEAR(plant.q()[0], 1.0, 5e-3);
}

// The loop's turn back to its start is a stop too (it landed at a small rate, and the error
// grew into the same oscillation wherever v / a >= 0.5 s): a minute of a 3 rad/s sweep stays on
// the path, at 1, 5 and 50 rad/s^2.
TEST(Plant, LoopsForAMinuteOnThePath) {
  const std::vector<sim::TrajectoryPoint> path{{0.0, {-1.5}}, {1.0, {1.5}}, {2.0, {-1.5}}};
  for (const double a : {1.0, 5.0, 50.0}) {
    const Followed f = follow(path, a, true, 60.0);
    EXPECT_LE(f.deviation, 5e-3) << "a " << a;
    EXPECT_LE(f.accel, a * 1.05) << "a " << a;
    EXPECT_LE(f.speed, 3.0 * 1.01) << "a " << a;
  }
}

TEST(Plant, StopsByItselfWhenTheScalingGoesSilent) {
  const double dt = 0.002;
  sim::PlantParams p{2.0, 4.0, 0.05, true, {}, 0.0};
  sim::RobotPlant plant(line(100.0), p);
  double t = 0;
  for (; t < 1.0; t += dt) {
    plant.on_scaling(t, 1.0);
    plant.step(t + dt, dt);
  }
  ASSERT_NEAR(plant.rate(), 1.0, 1e-12);
  const double silent_from = t;
  while (plant.rate() > 0 && t < 5) {
    t += dt;
    plant.step(t, dt);
  }
  // Timeout 0.05 s, then the rate falls at 2 /s: stopped 0.55 s after the last sample.
  EXPECT_NEAR(t - silent_from, 0.05 + 0.5, 3 * dt);
  for (double v : plant.qd())
    EXPECT_EQ(v, 0.0);
}
