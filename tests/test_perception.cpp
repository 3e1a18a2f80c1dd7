// Perception: PointCloud2 decoding for any layout, the scene and self filters, the voxel map
// and the two distance channels against analytic cases under random base poses.

#include <gtest/gtest.h>

#include <cstdio>

#include <cmath>
#include <cstring>
#include <random>
#include <set>

#include "perception/cloud_decode.hpp"
#include "perception/geometry.hpp"
#include "perception/human_map.hpp"
#include "support/test_support.hpp"

namespace cg = cobot_guard;
using Eigen::Vector3d;

namespace {

/// Builds a cloud with fields at the given offsets; `big` writes big-endian floats.
cg::PointCloudSample make_cloud(const std::vector<Eigen::Vector3f>& pts,
                                const std::vector<std::uint8_t>& labels, std::uint32_t width,
                                std::uint32_t point_step, std::uint32_t xo, std::uint32_t yo,
                                std::uint32_t zo, int lo, std::uint32_t row_pad, bool big) {
  cg::PointCloudSample c;
  c.width = width;
  c.height = static_cast<std::uint32_t>(pts.size()) / width;
  c.point_step = point_step;
  c.row_step = width * point_step + row_pad;
  c.is_bigendian = big;
  c.fields = {{"x", xo, 7, 1}, {"y", yo, 7, 1}, {"z", zo, 7, 1}};
  if (lo >= 0)
    c.fields.push_back({"label", static_cast<std::uint32_t>(lo), 2, 1});
  c.data.assign(std::size_t{c.row_step} * c.height, 0xEE);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    std::uint8_t* p = c.data.data() + (i / width) * c.row_step + (i % width) * point_step;
    const auto put = [&](std::uint32_t off, float f) {
      std::uint32_t u;
      std::memcpy(&u, &f, 4);
      if (big)
        u = __builtin_bswap32(u);
      std::memcpy(p + off, &u, 4);
    };
    put(xo, pts[i].x());
    put(yo, pts[i].y());
    put(zo, pts[i].z());
    if (lo >= 0)
      p[lo] = labels[i];
  }
  return c;
}

cg::DecodedCloud buffers(std::size_t n) {
  cg::DecodedCloud d;
  d.p_S.reserve(n);
  d.label.reserve(n);
  return d;
}

cg::PerceptionParams params(double voxel) {
  cg::PerceptionParams p;
  p.voxel_size_m = voxel;
  p.self_filter_margin_m = 0.02;
  p.scene_margin_m = 0.02;
  p.monitored_min_W = Vector3d(-5, -5, -5);
  p.monitored_max_W = Vector3d(5, 5, 5);
  p.max_non_finite_fraction = 0.5;
  p.max_points = 200000;
  p.channel_tolerance_m = voxel;
  return p;
}

Eigen::Isometry3d random_pose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Vector3d(u(rng), u(rng), u(rng));
  X.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
  return X;
}

}  // namespace

TEST(Decode, AnyLayoutAndEndianness) {
  const std::vector<Eigen::Vector3f> pts = {{1, 2, 3}, {-0.5f, 0.25f, 4}, {7, 8, 9}, {0, 0, 1}};
  const std::vector<std::uint8_t> labels = {10, 5, 1, 0};
  for (const bool big : {false, true}) {
    // z first, then label, then y, then x, with padding in the point and in the rows.
    const auto c = make_cloud(pts, labels, 2, 20, 12, 6, 0, 4, 3, big);
    const auto layout = cg::check_cloud_layout(c);
    ASSERT_TRUE(layout.ok) << layout.error;
    cg::DecodedCloud d = buffers(16);
    ASSERT_TRUE(cg::decode_cloud(c, layout.layout, 0.0, d).ok);
    ASSERT_EQ(d.p_S.size(), 4u);
    for (std::size_t i = 0; i < 4; ++i) {
      EXPECT_EQ(d.p_S[i], pts[i]) << (big ? "big" : "little") << " point " << i;
      EXPECT_EQ(d.label[i], labels[i]);
    }
    EXPECT_TRUE(d.has_label);
  }
}

TEST(Decode, NonFinitePointsAreDroppedUpToTheConfiguredFraction) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<Eigen::Vector3f> pts = {{1, 2, 3}, {nan, 0, 0}, {0, nan, 1}, {1, 1, 1}};
  const auto c = make_cloud(pts, {}, 4, 12, 0, 4, 8, -1, 0, false);
  const auto layout = cg::check_cloud_layout(c).layout;
  cg::DecodedCloud d = buffers(16);
  const auto ok = cg::decode_cloud(c, layout, 0.5, d);
  EXPECT_TRUE(ok.ok);
  EXPECT_EQ(d.p_S.size(), 2u);
  EXPECT_EQ(d.non_finite, 2u);
  const auto too_many = cg::decode_cloud(c, layout, 0.49, d);
  EXPECT_FALSE(too_many.ok);
  EXPECT_STREQ(too_many.error,
               "too many non-finite points (more than perception.max_non_finite_fraction)");
  cg::DecodedCloud small = buffers(2);
  EXPECT_FALSE(cg::decode_cloud(c, layout, 1.0, small).ok);  // more points than capacity
}

TEST(Geometry, SegmentBoxDistanceClosedForms) {
  const Vector3d lo(1, -0.5, -0.5), hi(2, 0.5, 0.5);
  // Segment on the z axis from -1 to 1: closest to the face x = 1, distance 1.
  auto d = cg::segment_box_distance(Vector3d(0, 0, -1), Vector3d(0, 0, 1), lo, hi);
  EXPECT_NEAR(d.distance, 1.0, 1e-9);
  // Segment above the box edge (x = 1.5..., z = 2): to the top face z = 0.5.
  d = cg::segment_box_distance(Vector3d(1.2, 0, 2), Vector3d(1.8, 0, 2), lo, hi);
  EXPECT_NEAR(d.distance, 1.5, 1e-9);
  // Diagonal to a corner: from (0, 1.5, 1.5) the corner (1, 0.5, 0.5) is sqrt(3) away.
  d = cg::segment_box_distance(Vector3d(0, 1.5, 1.5), Vector3d(-1, 2.5, 2.5), lo, hi);
  EXPECT_NEAR(d.distance, std::sqrt(3.0), 1e-9);
  EXPECT_NEAR((d.on_box - Vector3d(1, 0.5, 0.5)).norm(), 0.0, 1e-6);
  // Crossing the box: zero.
  d = cg::segment_box_distance(Vector3d(0, 0, 0), Vector3d(3, 0, 0), lo, hi);
  EXPECT_NEAR(d.distance, 0.0, 1e-12);
}

// Analytic cases: a capsule on the base z axis (0..0.5 m, r = 0.05) and human points at voxel
// centres. Each case gives the exact distance from the capsule to the voxel boxes.
class Distance : public ::testing::Test {
 protected:
  static constexpr double kRes = 0.02;
  cg::CapsuleB capsule_B() const {
    cg::CapsuleB c;
    c.a = Vector3d(0, 0, 0);
    c.b = Vector3d(0, 0, 0.5);
    c.radius_m = 0.05;
    c.link = 3;
    return c;
  }
  /// Decodes points given in B into a map built with the base at X_WB (sensor at the origin
  /// of W), the way the service would.
  void build(cg::HumanMap& map, const std::vector<Vector3d>& pts_B, const Eigen::Isometry3d& X_WB,
             const std::vector<std::uint8_t>& labels = {}) {
    std::vector<Eigen::Vector3f> pts_W;
    for (const Vector3d& p : pts_B)
      pts_W.push_back((X_WB * p).cast<float>());
    cg::DecodedCloud d = buffers(pts_W.size());
    for (std::size_t i = 0; i < pts_W.size(); ++i) {
      d.p_S.push_back(pts_W[i]);
      d.label.push_back(labels.empty() ? 9 : labels[i]);
    }
    cg::SceneW scene;
    scene.floor_z_m = -100;  // no floor here
    map.build(d, Eigen::Isometry3d::Identity(), X_WB, scene, {});
  }
  /// `count` random capsules of radius `radius_m`, their first ends within `reach` of B's
  /// origin, links 1, 2, ...
  template <std::size_t N>
  static std::array<cg::CapsuleB, N> random_capsules(std::mt19937& rng, double reach,
                                                     double radius_m) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::array<cg::CapsuleB, N> robot{};
    for (std::size_t c = 0; c < N; ++c) {
      robot[c].a = reach * Vector3d(u(rng), u(rng), u(rng));
      robot[c].b = robot[c].a + 0.5 * Vector3d(u(rng), u(rng), u(rng));
      robot[c].radius_m = radius_m;
      robot[c].link = static_cast<std::uint16_t>(c + 1);
    }
    return robot;
  }
  /// The brute force: capsule c's distance to the nearest voxel box of each slot (+inf none).
  template <std::size_t Slots>
  static std::array<double, Slots> brute_per_slot(const cg::HumanMap& map, const cg::CapsuleB& c,
                                                  const std::array<std::uint8_t, 256>& slot) {
    std::array<double, Slots> brute;
    brute.fill(std::numeric_limits<double>::infinity());
    const Vector3d h = Vector3d::Constant(kRes / 2);
    for (const cg::Voxel& v : map.voxels()) {
      const double dist =
          cg::segment_box_distance(c.a, c.b, v.c_B - h, v.c_B + h).distance - c.radius_m;
      double& b = brute[slot[v.region]];
      b = std::min(b, std::max(0.0, dist));
    }
    return brute;
  }
  /// Voxel centre nearest to p (grid of the map in B).
  static Vector3d centre(const Vector3d& p) {
    return ((p / kRes).array().floor() + 0.5).matrix() * kRes;
  }
};

TEST_F(Distance, PointBoxAndCylinderUnderRandomBasePoses) {
  std::mt19937 rng(cg::test::test_seed());
  const cg::CapsuleB cap = capsule_B();
  struct Case {
    const char* name;
    std::vector<Vector3d> points;  // voxel centres in B
    double expected;               // exact capsule-to-voxel-box distance
  };
  std::vector<Case> cases;
  // A point straight out from the side: voxel [0.50, 0.52] x [0, 0.02] x [0.24, 0.26].
  cases.push_back({"point", {centre(Vector3d(0.51, 0.01, 0.25))}, 0.50 - 0.05});
  // Beyond the top end: voxel [0, 0.02]^2 x [0.80, 0.82]: 0.30 above the end cap.
  cases.push_back({"above the end", {centre(Vector3d(0.01, 0.01, 0.81))}, 0.30 - 0.05});
  // A box of points 0.4..0.6 m in x: its nearest face is x = 0.40 (voxels start there).
  {
    std::vector<Vector3d> box;
    for (double x = 0.41; x < 0.6; x += kRes) {
      for (double y = -0.09; y < 0.1; y += kRes) {
        for (double z = 0.11; z < 0.4; z += kRes)
          box.push_back(centre(Vector3d(x, y, z)));
      }
    }
    cases.push_back({"box", box, 0.40 - 0.05});
  }
  // A cylinder of points of radius ~0.7 around the capsule axis: the nearest voxel face.
  {
    std::vector<Vector3d> cyl;
    double expected = 1e9;
    for (int k = 0; k < 72; ++k) {
      const double a = 2 * M_PI * k / 72.0;
      for (double z = 0.05; z < 0.5; z += 0.05) {
        const Vector3d c = centre(Vector3d(0.7 * std::cos(a), 0.7 * std::sin(a), z));
        cyl.push_back(c);
        // Distance from the z axis to the box of that voxel, minus the radius.
        const Vector3d lo = c - Vector3d::Constant(kRes / 2), hi = c + Vector3d::Constant(kRes / 2);
        const double dx = std::max({lo.x(), 0.0, -hi.x()}), dy = std::max({lo.y(), 0.0, -hi.y()});
        expected = std::min(expected, std::hypot(dx, dy) - 0.05);
      }
    }
    cases.push_back({"cylinder", cyl, expected});
  }
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Isometry3d X_WB = trial == 0 ? Eigen::Isometry3d::Identity() : random_pose(rng);
    for (const Case& c : cases) {
      cg::HumanMap map(params(kRes));
      build(map, c.points, X_WB);
      const std::array<cg::CapsuleB, 1> robot{cap};
      const cg::MapDistance direct = map.distance_direct(robot);
      const cg::MapDistance fcl = map.distance_fcl(robot);
      ASSERT_TRUE(direct.valid && fcl.valid) << c.name;
      // Round-trip through float and the grid: within 1e-6 of the exact value.
      EXPECT_NEAR(direct.distance_m, c.expected, 2e-6) << c.name << " trial " << trial;
      // FCL capsule-box via GJK is accurate to about 10 um (pitfalls note).
      EXPECT_NEAR(fcl.distance_m, c.expected, 5e-5) << c.name << " trial " << trial;
      EXPECT_EQ(direct.link, 3);
      EXPECT_EQ(direct.region, 9);
      // The witness points: on the capsule surface and in a voxel, d apart.
      EXPECT_NEAR((direct.p_human_B - direct.p_robot_B).norm(), direct.distance_m, 1e-6);
    }
  }
}

TEST_F(Distance, NearVoxelAmongManyFarOnesIsFound) {
  // Pitfall: FCL trusts inner-node occupancy; a map built without updateInnerOccupancy reports
  // the person metres away. One near voxel hidden among far ones must be found by both.
  std::vector<Vector3d> pts;
  for (double x = 2.01; x < 3.0; x += kRes) {
    for (double y = -0.49; y < 0.5; y += kRes)
      pts.push_back(centre(Vector3d(x, y, 0.25)));
  }
  pts.push_back(centre(Vector3d(0.31, 0.01, 0.25)));
  cg::HumanMap map(params(kRes));
  build(map, pts, Eigen::Isometry3d::Identity());
  const std::array<cg::CapsuleB, 1> robot{capsule_B()};
  EXPECT_NEAR(map.distance_direct(robot).distance_m, 0.25, 2e-6);
  EXPECT_NEAR(map.distance_fcl(robot).distance_m, 0.25, 5e-5);
}

TEST_F(Distance, ContactIsZeroAndEmptyIsInfinite) {
  cg::HumanMap map(params(kRes));
  const std::array<cg::CapsuleB, 1> robot{capsule_B()};
  build(map, {}, Eigen::Isometry3d::Identity());
  EXPECT_TRUE(map.distance_direct(robot).empty);
  EXPECT_TRUE(std::isinf(map.distance_fcl(robot).distance_m));
  build(map, {centre(Vector3d(0.03, 0.01, 0.25))}, Eigen::Isometry3d::Identity());
  EXPECT_EQ(map.distance_direct(robot).distance_m, 0.0);
  EXPECT_EQ(map.distance_fcl(robot).distance_m, 0.0);
}

// FCL runs with its own GJK (GST_INDEP, which allocates nothing; libccd allocates two GJK objects
// per leaf). Unsigned distance only (the pitfall: signed distance with GST_INDEP can abort on a
// penetration). Random capsules against random single voxels, a third of them penetrating: FCL
// agrees with the exact capsule-to-box distance, and every penetration is 0, never an abort.
TEST_F(Distance, FclIndependentGjkAgreesWithTheExactDistanceIncludingPenetration) {
  std::mt19937 rng(cg::test::test_seed());
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::uniform_real_distribution<double> r(0.03, 0.1);
  int penetrating = 0;
  double worst = 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    cg::CapsuleB c;
    c.a = Vector3d(u(rng), u(rng), u(rng));
    c.b = c.a + Vector3d(u(rng), u(rng), u(rng));
    c.radius_m = r(rng);
    c.link = 1;
    // A voxel near the capsule: on the axis segment, pushed out by up to 0.25 m.
    const double f = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    const Vector3d p = c.a + f * (c.b - c.a) + 0.4 * Vector3d(u(rng), u(rng), u(rng));
    cg::HumanMap map(params(kRes));
    build(map, {centre(p)}, Eigen::Isometry3d::Identity());
    const std::array<cg::CapsuleB, 1> robot{c};
    const cg::MapDistance direct = map.distance_direct(robot);
    const cg::MapDistance fcl = map.distance_fcl(robot);
    ASSERT_TRUE(direct.valid && fcl.valid) << "trial " << trial;
    if (direct.distance_m == 0.0) {
      ++penetrating;
      EXPECT_EQ(fcl.distance_m, 0.0) << "trial " << trial;
    }
    worst = std::max(worst, std::abs(fcl.distance_m - direct.distance_m));
  }
  std::printf("[ info     ] %d of 300 penetrating, largest FCL - exact difference %.2g m\n",
              penetrating, worst);
  EXPECT_LT(worst, 1e-4);
  EXPECT_GT(penetrating, 30) << "too few penetrations to test the unsigned-distance rule";
}

// FCL's search below a bound per capsule (channel B's distance plus a margin): with a true
// bound the result is the unbounded one; with a bound below the truth (channel B too near) it
// reports the bound; with channel B too far, the nearer voxel is still found.
TEST_F(Distance, FclSearchBelowABoundKeepsTheCrossCheck) {
  cg::HumanMap map(params(kRes));
  build(map, {centre(Vector3d(0.51, 0.01, 0.25)), centre(Vector3d(1.51, 0.01, 0.25))},
        Eigen::Isometry3d::Identity());
  const std::array<cg::CapsuleB, 1> robot{capsule_B()};
  const double unbounded = map.distance_fcl(robot).distance_m;
  EXPECT_NEAR(unbounded, 0.45, 5e-5);
  const std::array<double, 1> true_bound{0.45 + 0.02};
  EXPECT_EQ(map.distance_fcl(robot, true_bound).distance_m, unbounded);
  const std::array<double, 1> too_near{0.30};
  EXPECT_EQ(map.distance_fcl(robot, too_near).distance_m, 0.30);
  const std::array<double, 1> too_far{1.45 + 0.02};  // as if channel B had missed the near voxel
  EXPECT_EQ(map.distance_fcl(robot, too_far).distance_m, unbounded);
  const std::array<double, 1> none{std::numeric_limits<double>::infinity()};
  EXPECT_EQ(map.distance_fcl(robot, none).distance_m, unbounded);
}

// FCL's result per capsule, for the link-by-link comparison: each capsule's own distance, or its
// bound where nothing lies below it.
TEST_F(Distance, FclGivesEachCapsulesDistance) {
  cg::HumanMap map(params(kRes));
  build(map, {centre(Vector3d(0.51, 0.01, 0.25))}, Eigen::Isometry3d::Identity());
  cg::CapsuleB near = capsule_B();  // 0.45 from the voxel
  cg::CapsuleB far = near;          // 0.75
  far.a.x() = far.b.x() = -0.3;
  const std::array<cg::CapsuleB, 2> robot{near, far};
  std::array<double, 2> each{};
  const cg::MapDistance all = map.distance_fcl(robot, {}, each);
  EXPECT_NEAR(each[0], 0.45, 5e-5);
  EXPECT_NEAR(each[1], 0.75, 5e-5);
  EXPECT_EQ(all.distance_m, each[0]);
  const std::array<double, 2> bounds{0.47, 0.60};  // the far capsule's bound is below its truth
  (void)map.distance_fcl(robot, bounds, each);
  EXPECT_NEAR(each[0], 0.45, 5e-5);
  EXPECT_EQ(each[1], 0.60);
  build(map, {}, Eigen::Isometry3d::Identity());
  (void)map.distance_fcl(robot, {}, each);
  EXPECT_TRUE(std::isinf(each[0]) && std::isinf(each[1]));
}

// Each capsule's own closest pair (the law runs at every link): two capsules at known distances
// from one voxel, each reported with its own distance, link and points; the smallest of them
// is distance_direct's.
TEST_F(Distance, EachCapsuleGetsItsOwnClosestPair) {
  cg::HumanMap map(params(kRes));
  // Voxel [0.50, 0.52] x [0, 0.02] x [0.24, 0.26].
  build(map, {centre(Vector3d(0.51, 0.01, 0.25))}, Eigen::Isometry3d::Identity());
  cg::CapsuleB near = capsule_B();  // the z axis, r 0.05: 0.50 - 0.05 = 0.45
  cg::CapsuleB far = near;          // x = -0.3: 0.80 - 0.05 = 0.75
  far.a.x() = far.b.x() = -0.3;
  far.link = 5;
  const std::array<cg::CapsuleB, 2> robot{far, near};
  std::array<cg::MapDistance, 2> each{};
  const std::array<std::uint8_t, 256> one_slot{};  // every region in slot 0
  map.distance_direct_by_region(robot, one_slot, 1, each);
  EXPECT_NEAR(each[0].distance_m, 0.75, 2e-6);
  EXPECT_EQ(each[0].link, 5);
  EXPECT_NEAR(each[1].distance_m, 0.45, 2e-6);
  EXPECT_EQ(each[1].link, 3);
  EXPECT_NEAR(each[0].p_robot_B.x(), -0.25, 1e-6);  // on the far capsule's surface
  const cg::MapDistance all = map.distance_direct(robot);
  EXPECT_EQ(all.distance_m, std::min(each[0].distance_m, each[1].distance_m));
  EXPECT_EQ(all.link, 3);
}

// A hand (10) 0.45 m from the capsule, a chest (5) 0.61 m, a head (1) 0.75 m: each
// region slot has its own pair, so the law can hold the chest to its stricter limit and the head
// to SSM while PFL allows contact with the hand. A region no voxel has gives no pair (not
// valid, infinitely far: not a fault); a region mapped past the slots is left out.
TEST_F(Distance, EachBodyRegionGetsItsOwnPair) {
  cg::HumanMap map(params(kRes));
  build(map,
        {centre(Vector3d(0.51, 0.01, 0.25)), centre(Vector3d(0.66, 0.01, 0.25)),
         centre(Vector3d(0.81, 0.01, 0.25))},
        Eigen::Isometry3d::Identity(), {10, 5, 1});
  const std::array<cg::CapsuleB, 1> robot{capsule_B()};
  std::array<std::uint8_t, 256> slot{};
  slot.fill(200);  // left out
  slot[0] = 0;
  slot[1] = 1;
  slot[5] = 2;
  slot[10] = 3;
  std::array<cg::MapDistance, 4> per{};
  map.distance_direct_by_region(robot, slot, 4, per);
  EXPECT_FALSE(per[0].valid);  // nobody unlabelled
  EXPECT_TRUE(std::isinf(per[0].distance_m));
  EXPECT_FALSE(per[0].empty);
  EXPECT_NEAR(per[1].distance_m, 0.75, 2e-6);
  EXPECT_EQ(per[1].region, 1);
  EXPECT_NEAR(per[2].distance_m, 0.61, 2e-6);
  EXPECT_EQ(per[2].region, 5);
  EXPECT_NEAR(per[3].distance_m, 0.45, 2e-6);
  EXPECT_EQ(per[3].region, 10);
  slot[10] = 200;  // the hand left out: its slot finds nobody
  map.distance_direct_by_region(robot, slot, 4, per);
  EXPECT_FALSE(per[3].valid);
  EXPECT_NEAR(per[2].distance_m, 0.61, 2e-6);
  // An empty map: every slot empty, valid, infinitely far.
  build(map, {}, Eigen::Isometry3d::Identity());
  map.distance_direct_by_region(robot, slot, 4, per);
  for (const cg::MapDistance& d : per)
    EXPECT_TRUE(d.empty && d.valid && std::isinf(d.distance_m));
}

// Issue 13 item 9: a voxel holding points of several regions takes the most restrictive, not
// the smallest id (thigh 11 over lower leg 12 gave 440 N where 260 N is the limit), and an
// unknown point (0) is the most restrictive of all (a labelled point used to override it).
// Two rankings (a light and a heavy robot): a region first in both wins; where they disagree
// (the stricter one depends on the robot's mass) the voxel keeps both; a third such: unknown.
TEST_F(Distance, AVoxelOfSeveralRegionsTakesTheMostRestrictive) {
  cg::HumanMap map(params(kRes));
  const Vector3d p = centre(Vector3d(0.51, 0.01, 0.25));
  const Vector3d q = centre(Vector3d(0.71, 0.01, 0.25));
  const Vector3d o = centre(Vector3d(0.91, 0.01, 0.25));
  const std::vector<Vector3d> pts{p, p, q, q, o, o};
  const std::vector<std::uint8_t> labels{10, 0, 11, 12, 5, 7};
  build(map, pts, Eigen::Isometry3d::Identity(), labels);
  ASSERT_EQ(map.voxels().size(), 3u);
  const auto region_at = [&](const Vector3d& c) {
    for (const cg::Voxel& v : map.voxels()) {
      if ((v.c_B - c).norm() < 1e-9)
        return int{v.region};
    }
    return -1;
  };
  EXPECT_EQ(region_at(p), 0);   // unknown over the hand
  EXPECT_EQ(region_at(q), 11);  // without a ranking, the smaller id
  std::array<std::uint8_t, 256> light{}, heavy{};
  for (std::size_t r = 0; r < light.size(); ++r)
    light[r] = heavy[r] = static_cast<std::uint8_t>(r);
  light[12] = heavy[12] = 1;  // the lower leg before the thigh at every mass
  light[5] = 1;               // chest before pelvis when light, after it when heavy
  heavy[7] = 1;
  map.set_region_ranks(light, heavy);
  build(map, pts, Eigen::Isometry3d::Identity(), labels);
  EXPECT_EQ(region_at(q), 12);
  EXPECT_EQ(region_at(p), 0);
  // The order turns with the mass: the voxel keeps both, for the law to judge at the pair's.
  for (const cg::Voxel& v : map.voxels()) {
    if ((v.c_B - o).norm() < 1e-9) {
      EXPECT_TRUE(v.two_regions);
      EXPECT_EQ(std::min(v.region, v.region_also), 5);
      EXPECT_EQ(std::max(v.region, v.region_also), 7);
    }
  }
  // A third region that no ranking orders against both: unknown.
  light[6] = 0;
  heavy[6] = 9;
  light[7] = 9;
  heavy[7] = 0;
  light[5] = 5;
  heavy[5] = 5;
  map.set_region_ranks(light, heavy);
  build(map, {o, o, o}, Eigen::Isometry3d::Identity(), {5, 6, 7});
  ASSERT_EQ(map.voxels().size(), 1u);
  EXPECT_EQ(map.voxels()[0].region, 0);
  EXPECT_FALSE(map.voxels()[0].two_regions);
}

// The per-region search prunes by each slot's centre bound; against brute force (every voxel's
// exact box distance, per slot) on random people of random labels and random capsules.
TEST_F(Distance, PerRegionPairsMatchBruteForce) {
  std::mt19937 rng(cg::test::test_seed());
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  std::uniform_int_distribution<int> label(0, 12);
  std::array<std::uint8_t, 256> slot{};
  for (int r = 0; r <= 12; ++r)
    slot[static_cast<std::size_t>(r)] = static_cast<std::uint8_t>(r % 5);  // 5 slots, shared
  constexpr std::size_t kSlots = 5;
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<Vector3d> pts;
    std::vector<std::uint8_t> labels;
    for (int k = 0; k < 60; ++k) {
      pts.push_back(centre(Vector3d(u(rng), u(rng), u(rng))));
      labels.push_back(static_cast<std::uint8_t>(label(rng)));
    }
    cg::HumanMap map(params(kRes));
    build(map, pts, Eigen::Isometry3d::Identity(), labels);
    const std::array<cg::CapsuleB, 3> robot = random_capsules<3>(rng, 0.3, 0.04);
    std::array<cg::MapDistance, 3 * kSlots> per{};
    map.distance_direct_by_region(robot, slot, kSlots, per);
    for (std::size_t c = 0; c < robot.size(); ++c) {
      const std::array<double, kSlots> brute = brute_per_slot<kSlots>(map, robot[c], slot);
      for (std::size_t k = 0; k < kSlots; ++k) {
        const cg::MapDistance& d = per[c * kSlots + k];
        EXPECT_EQ(d.valid, std::isfinite(brute[k])) << "trial " << trial;
        if (d.valid) {
          EXPECT_NEAR(d.distance_m, brute[k], 1e-12) << "trial " << trial << " slot " << k;
          EXPECT_EQ(slot[d.region], k);
          EXPECT_EQ(d.link, c + 1);
        }
      }
    }
  }
}

// The block index the distance searches skip by (HumanMap::voxel_blocks): every voxel in
// exactly one block, of the same kVoxelBlockEdge^3 cube of grid cells, within its ball; and on
// a map of thousands of voxels in clusters on both sides of B's origin (negative grid indices)
// with possibly occupied ones added, the per-slot search finds the brute force's distance in
// every slot, its witness in a voxel at that distance.
TEST_F(Distance, TheBlocksSkipNoNearerVoxel) {
  std::mt19937 rng(cg::test::test_seed());
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> label(0, 12);
  std::array<std::uint8_t, 256> slot{};
  for (int r = 0; r <= 12; ++r)
    slot[static_cast<std::size_t>(r)] = static_cast<std::uint8_t>(r % 3);
  constexpr std::size_t kSlots = 3;
  for (int trial = 0; trial < 12; ++trial) {
    std::vector<Vector3d> pts;
    std::vector<std::uint8_t> labels;
    for (int cluster = 0; cluster < 6; ++cluster) {
      const Vector3d c(1.5 * u(rng), 1.5 * u(rng), 1.5 * u(rng));
      for (int k = 0; k < 500; ++k) {
        pts.push_back(centre(c + 0.25 * Vector3d(u(rng), u(rng), u(rng))));
        labels.push_back(static_cast<std::uint8_t>(label(rng)));
      }
    }
    cg::PerceptionParams pp = params(kRes);
    pp.unseen_possibly_occupied = true;
    cg::HumanMap map(pp);
    build(map, pts, Eigen::Isometry3d::Identity(), labels);
    std::vector<std::int64_t> keys;  // a slab of possibly occupied voxels
    for (int i = -40; i < 40; ++i)
      for (int j = -40; j < 40; ++j)
        keys.push_back(cg::voxel_key(i, j, -30 + trial));
    std::sort(keys.begin(), keys.end());
    bool full = false;
    ASSERT_GT(map.add_unseen(keys, nullptr, full), 0u);
    ASSERT_FALSE(full);
    // The index: a partition of the voxels into blocks of one cube, each within its ball.
    const auto voxels = map.voxels();
    std::vector<int> seen(voxels.size(), 0);
    for (const cg::VoxelBlock& b : map.voxel_blocks()) {
      ASSERT_LT(b.begin, b.end);
      const Vector3d first = voxels[map.block_members()[b.begin]].c_B;
      const Eigen::Array3d cube = (first / kRes / cg::kVoxelBlockEdge).array().floor();
      for (std::uint32_t k = b.begin; k < b.end; ++k) {
        const cg::Voxel& v = voxels[map.block_members()[k]];
        ++seen[map.block_members()[k]];
        EXPECT_TRUE(((v.c_B / kRes / cg::kVoxelBlockEdge).array().floor() == cube).all());
        EXPECT_LE((v.c_B - b.c_B).norm(), b.radius_m);
      }
    }
    EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), static_cast<long>(voxels.size()));
    const std::array<cg::CapsuleB, 4> robot = random_capsules<4>(rng, 1.5, 0.05);
    std::array<cg::MapDistance, 4 * kSlots> per{};
    map.distance_direct_by_region(robot, slot, kSlots, per);
    for (std::size_t c = 0; c < robot.size(); ++c) {
      const std::array<double, kSlots> brute = brute_per_slot<kSlots>(map, robot[c], slot);
      for (std::size_t k = 0; k < kSlots; ++k) {
        const cg::MapDistance& d = per[c * kSlots + k];
        ASSERT_TRUE(d.valid) << "trial " << trial << " slot " << k;
        EXPECT_EQ(d.distance_m, brute[k]) << "trial " << trial << " slot " << k;
        // The witness on the voxel's side is at that distance from the capsule.
        const Vector3d& w = d.p_human_B;
        const double dw =
            (w - cg::closest_on_segment(robot[c].a, robot[c].b, w)).norm() - robot[c].radius_m;
        EXPECT_NEAR(std::max(0.0, dw), brute[k], 1e-9) << "trial " << trial << " slot " << k;
      }
    }
  }
}

// Channel A's OctoMap is patched from frame to frame (the leaves that went set free, those that
// came added) and rebuilt when most of it changed. Over frames that move a few voxels, replace
// them all, leave one far voxel or none, and add possibly occupied voxels after the seen ones,
// FCL's distance is each capsule's exact distance to the voxels of that frame's input alone
// (computed here from the input, not from the map): a leaf left behind would make it nearer,
// one missing farther. Between build and add_unseen in a map of possibly occupied voxels the
// tree is not current, and channel A says so.
TEST_F(Distance, TheOctoMapHoldsExactlyEachFramesVoxels) {
  for (const bool unseen : {false, true}) {
    std::mt19937 rng(cg::test::test_seed() + (unseen ? 1u : 0u));
    std::uniform_int_distribution<int> cell(-20, 20), step(-1, 1);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    cg::PerceptionParams pp = params(kRes);
    pp.unseen_possibly_occupied = unseen;
    cg::HumanMap map(pp);
    using Cell = std::array<int, 3>;
    std::set<Cell> seen, possible;
    const auto random_set = [&](std::set<Cell>& s, int n) {
      s.clear();
      for (int i = 0; i < n; ++i)
        s.insert({cell(rng), cell(rng), cell(rng)});
    };
    const auto mutate = [&](std::set<Cell>& s) {
      std::set<Cell> next;
      for (const Cell& c : s) {
        if (u01(rng) < 0.04)
          continue;  // went
        next.insert(c);
        if (u01(rng) < 0.04)
          next.insert({c[0] + step(rng), c[1] + step(rng), c[2] + step(rng)});  // came
      }
      s = next;
    };
    const auto centre_of = [](const Cell& c) {
      return Vector3d((c[0] + 0.5) * kRes, (c[1] + 0.5) * kRes, (c[2] + 0.5) * kRes);
    };
    int patched_frames = 0;
    for (int frame = 0; frame < 90; ++frame) {
      const int kind = frame % 15;
      if (kind == 0) {
        random_set(seen, 400);
        random_set(possible, unseen ? 1500 : 0);
      } else if (kind == 7) {
        seen = {{60, 60, 60}};  // one voxel 1.2 m out
        possible.clear();
      } else if (kind == 11) {
        seen.clear();
        possible.clear();
      } else {
        mutate(seen);
        mutate(possible);
        ++patched_frames;
      }
      // Eight sibling leaves of the tree (cells 24 and 25 on each axis, keys 2k and 2k + 1),
      // away from the rest: come, go together (their parent's occupancy free), one comes back.
      if (kind == 3)
        for (int i = 0; i < 8; ++i)
          seen.insert({24 + (i & 1), 24 + ((i >> 1) & 1), 24 + (i >> 2)});
      if (kind == 4)
        for (int i = 0; i < 8; ++i)
          seen.erase({24 + (i & 1), 24 + ((i >> 1) & 1), 24 + (i >> 2)});
      if (kind == 5)
        seen.insert({24, 24, 24});
      std::vector<Vector3d> pts;
      for (const Cell& c : seen)
        pts.push_back(centre_of(c));
      build(map, pts, Eigen::Isometry3d::Identity());
      if (unseen) {
        const std::array<cg::CapsuleB, 1> probe{capsule_B()};
        EXPECT_FALSE(map.distance_fcl(probe).valid) << "frame " << frame;
        std::vector<std::int64_t> keys;
        for (const Cell& c : possible)
          keys.push_back(cg::voxel_key(c[0], c[1], c[2]));
        // In no particular order, some twice (the set's surface and the cells of a link's
        // axis may repeat a voxel: a key the tree lists twice would be set free when it goes,
        // and again when only one of the two goes).
        for (std::size_t i = 0; i < keys.size(); i += 7)
          keys.push_back(keys[i]);
        std::shuffle(keys.begin(), keys.end(), rng);
        bool full = false;
        (void)map.add_unseen(keys, nullptr, full);
        ASSERT_FALSE(full);
      }
      const std::array<cg::CapsuleB, 4> random = random_capsules<4>(rng, 0.4, 0.03);
      // The fifth just under the siblings, nearer to them than to any other voxel.
      std::array<cg::CapsuleB, 5> robot{random[0], random[1], random[2], random[3], {}};
      robot[4].a = Vector3d(0.49, 0.49, 0.3);
      robot[4].b = Vector3d(0.49, 0.49, 0.4);
      robot[4].radius_m = 0.03;
      robot[4].link = 5;
      std::array<double, 5> each{};
      const cg::MapDistance fcl = map.distance_fcl(robot, {}, each);
      ASSERT_TRUE(fcl.valid) << "frame " << frame;
      const Vector3d h = Vector3d::Constant(kRes / 2);
      for (std::size_t i = 0; i < robot.size(); ++i) {
        double exact = std::numeric_limits<double>::infinity();
        for (const std::set<Cell>* s : {&seen, &possible})
          for (const Cell& c : *s) {
            const Vector3d m = centre_of(c);
            exact = std::min(
                exact,
                std::max(0.0,
                         cg::segment_box_distance(robot[i].a, robot[i].b, m - h, m + h).distance -
                             robot[i].radius_m));
          }
        if (std::isinf(exact))
          EXPECT_TRUE(std::isinf(each[i])) << "frame " << frame << " capsule " << i;
        else
          EXPECT_NEAR(each[i], exact, 1e-4) << "frame " << frame << " capsule " << i;
      }
    }
    EXPECT_GT(patched_frames, 60);
  }
}

// A voxel beyond OctoMap's keys (32768 voxels from B's origin) is left out of its tree: with
// nothing else in the map the tree has no root, and channel A says it failed instead of FCL
// reading a tree without one (review: it crashed). Cells cannot ask for such a volume
// (CellConfig.EachBadFieldIsNamed, "volume beyond the octree").
TEST_F(Distance, AVoxelBeyondTheOctreeFailsChannelA) {
  cg::PerceptionParams pp = params(0.005);
  pp.monitored_min_W = Vector3d(-200, -200, -200);
  pp.monitored_max_W = Vector3d(200, 200, 200);
  cg::HumanMap map(pp);
  build(map, {Vector3d(170.0025, 0.0025, 0.0025)}, Eigen::Isometry3d::Identity());
  ASSERT_EQ(map.voxels().size(), 1u);
  const std::array<cg::CapsuleB, 1> robot{capsule_B()};
  EXPECT_TRUE(map.distance_direct(robot).valid);
  EXPECT_FALSE(map.distance_fcl(robot).valid);
}

// The cell's rule for unlabelled points reaches the map: unlabelled voxels take the region the
// rule gives for their centre; labelled ones keep theirs.
TEST_F(Distance, UnlabelledVoxelsTakeTheRulesRegion) {
  cg::HumanMap map(params(kRes));
  build(
      map,
      {centre(Vector3d(0.5, 0, 0.3)), centre(Vector3d(0.5, 0, 1.3)), centre(Vector3d(0.9, 0, 0.3))},
      Eigen::Isometry3d::Identity(), {0, 0, 10});
  double seen_half = 0.0;
  map.label_unlabelled([&](const Vector3d& c_B, double half_m) {
    seen_half = half_m;
    return static_cast<std::uint8_t>(c_B.z() < 1.0 ? 12 : 0);
  });
  EXPECT_EQ(seen_half, kRes / 2);
  ASSERT_EQ(map.voxels().size(), 3u);
  for (const cg::Voxel& v : map.voxels()) {
    const int expected = v.c_B.x() > 0.7 ? 10 : v.c_B.z() < 1.0 ? 12 : 0;
    EXPECT_EQ(v.region, expected) << v.c_B.transpose();
  }
}

TEST(Filter, RemovesRobotFloorBoxesAndOutsidePoints) {
  cg::PerceptionParams p = params(0.05);
  p.monitored_min_W = Vector3d(-2, -2, -1);
  p.monitored_max_W = Vector3d(2, 2, 3);
  cg::HumanMap map(p);
  cg::DecodedCloud d = buffers(16);
  const std::vector<Vector3d> pts_W = {
      {0.0, 0.0, 1.2},   // on the robot capsule (base at z = 0.8, capsule up to 0.5 above)
      {1.0, 1.0, 0.01},  // floor
      {1.5, -1.5, 0.5},  // inside the table box
      {3.0, 0.0, 1.0},   // outside the monitored volume
      {1.0, 0.0, 1.5},   // a person
  };
  for (const Vector3d& q : pts_W) {
    d.p_S.push_back(q.cast<float>());
    d.label.push_back(0);
  }
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.translation() = Vector3d(0, 0, 0.8);
  cg::SceneW scene;
  scene.floor_z_m = 0.0;
  scene.boxes.emplace_back(Vector3d(1.2, -1.8, 0.0), Vector3d(1.8, -1.2, 0.8));
  cg::CapsuleB cap;
  cap.a = Vector3d(0, 0, 0);
  cap.b = Vector3d(0, 0, 0.5);
  cap.radius_m = 0.1;
  const std::array<cg::CapsuleB, 1> robot{cap};
  const cg::MapStats s = map.build(d, Eigen::Isometry3d::Identity(), X_WB, scene, robot);
  EXPECT_EQ(s.robot, 1u);
  EXPECT_EQ(s.scene, 2u);
  EXPECT_EQ(s.cropped, 1u);
  EXPECT_EQ(s.kept, 1u);
  ASSERT_EQ(map.voxels().size(), 1u);
  // The person's voxel, in the base frame: (1.0, 0.0, 0.7) -> centre of its 5 cm voxel.
  EXPECT_NEAR((map.voxels()[0].c_B - Vector3d(1.025, 0.025, 0.725)).norm(), 0.0, 1e-9);
}

// Issue 13 item 10: the margins are distance. Fingers flat on the table lie within the scene
// margin (here 2 cm) of its top, and a hand on the arm within the self-filter margin (2 cm) of
// its capsule: removed, the map sees no hand at all where there is one, and the robot may come
// down on it. Points labelled with a body region are a person's whatever their position: kept
// inside both margins (the simulated camera and any segmenting pipeline label them). Unlabelled
// points there stay removed (a camera without labels cannot tell a hand on the table from the
// table: docs/safety-case.md).
TEST(Filter, LabelledHumanPointsInsideTheMarginsAreKept) {
  cg::PerceptionParams p = params(0.02);
  p.monitored_min_W = Vector3d(-2, -2, -1);
  p.monitored_max_W = Vector3d(2, 2, 3);
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.translation() = Vector3d(0, 0, 0.8);
  cg::SceneW scene;
  scene.floor_z_m = 0.0;
  scene.boxes.emplace_back(Vector3d(-0.6, -0.4, 0.0), Vector3d(0.6, 0.4, 0.8));  // the table
  cg::CapsuleB cap;  // an upright link above the base (B = W shifted up 0.8 m)
  cap.a = Vector3d(0, 0, 0);
  cap.b = Vector3d(0, 0, 0.5);
  cap.radius_m = 0.05;
  const std::array<cg::CapsuleB, 1> robot{cap};
  // Fingers 1 cm above the table top (0.5 m from the link), a palm 1 cm off the link's surface.
  const std::vector<Vector3d> fingers_W = {{0.5, 0.0, 0.81}, {0.52, 0.0, 0.81}};
  const Vector3d palm_W(0.06, 0.0, 1.1);
  for (const std::uint8_t label : {std::uint8_t{10}, std::uint8_t{0}}) {
    cg::HumanMap map(p);
    cg::DecodedCloud d = buffers(3);
    for (const Vector3d& q : fingers_W) {
      d.p_S.push_back(q.cast<float>());
      d.label.push_back(label);
    }
    d.p_S.push_back(palm_W.cast<float>());
    d.label.push_back(label);
    const cg::MapStats s = map.build(d, Eigen::Isometry3d::Identity(), X_WB, scene, robot);
    if (label != 0) {
      EXPECT_EQ(s.scene, 0u);
      EXPECT_EQ(s.robot, 0u);
      EXPECT_EQ(s.kept, 3u);
      // The palm's 2 cm voxel reaches to within 1 cm of the capsule's surface, or closer.
      const cg::MapDistance dist = map.distance_direct(robot);
      EXPECT_LE(dist.distance_m, 0.01 + 1e-9);
    } else {
      EXPECT_EQ(s.scene, 2u);
      EXPECT_EQ(s.robot, 1u);
      EXPECT_EQ(s.kept, 0u);
    }
  }
}

// Conservative mode: a wall of human points 1 m in front of the sensor hides what is behind
// it. A capsule 0.3 m behind the wall is 0.3 m (minus voxel rounding) from the wall's points
// when hidden space is free, and touches the shadow when hidden space counts as occupied up to
// 0.4 m.
TEST(Occlusion, SpaceBehindAPersonCountsAsOccupied) {
  std::vector<Vector3d> wall;
  for (double x = -0.2; x <= 0.2; x += 0.01) {
    for (double y = -0.2; y <= 0.2; y += 0.01)
      wall.emplace_back(x, y, 1.0);
  }
  cg::CapsuleB cap;  // across the sensor axis, 0.3 m behind the wall
  cap.a = Vector3d(-0.1, 0, 1.35);
  cap.b = Vector3d(0.1, 0, 1.35);
  cap.radius_m = 0.05;
  const std::array<cg::CapsuleB, 1> robot{cap};
  for (const bool conservative : {false, true}) {
    cg::PerceptionParams p = params(0.02);
    p.occluded_behind_people_occupied = conservative;
    p.occlusion_depth_m = 0.4;
    cg::HumanMap map(p);
    cg::DecodedCloud d = buffers(wall.size());
    for (const Vector3d& q : wall) {
      d.p_S.push_back(q.cast<float>());
      d.label.push_back(0);
    }
    cg::SceneW scene;
    scene.floor_z_m = -100;
    // Sensor at the origin of W looking along +z; robot base = W.
    const cg::MapStats s =
        map.build(d, Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity(), scene, {});
    const double dist = map.distance_direct(robot).distance_m;
    if (conservative) {
      EXPECT_GT(s.shadow, 0u);
      EXPECT_EQ(dist, 0.0);
      EXPECT_EQ(map.distance_fcl(robot).distance_m, 0.0);
    } else {
      EXPECT_EQ(s.shadow, 0u);
      // Wall voxels reach z = 1.00..1.02; the capsule surface is at z = 1.30.
      EXPECT_NEAR(dist, 0.28, 1e-6);
    }
  }
}

// The blocks' review (helper-20): distance_direct_by_region against a plain scan in index order
// (the pre-change code's result: the first voxel of the smallest distance per slot), every
// field, on maps with exact ties (a point capsule between voxels placed symmetrically through
// B's origin, block order != index order), capsules inside clusters (many ties at 0), regions
// left out (slot >= slots), a short `out`, slots 0, no capsules, an empty map.
TEST_F(Distance, TheBlocksGiveAPlainScansPairFieldByField) {
  std::mt19937 rng(cg::test::test_seed() + 17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> label(0, 12);
  std::array<std::uint8_t, 256> slot{};
  for (int r = 0; r <= 12; ++r)
    slot[static_cast<std::size_t>(r)] = static_cast<std::uint8_t>(r % 5);  // 4: left out below
  constexpr std::size_t kSlots = 4;
  const auto plain = [&](const cg::HumanMap& map, const cg::CapsuleB& c, std::size_t s) {
    cg::MapDistance best;
    best.valid = false;
    best.empty = map.voxels().empty();
    best.distance_m = std::numeric_limits<double>::infinity();
    for (const cg::Voxel& v : map.voxels()) {
      if (slot[v.region] != s)
        continue;
      const cg::MapDistance d = cg::capsule_voxel_pair(c, v, kRes);
      if (d.distance_m < best.distance_m) {
        best = d;
        best.empty = false;
      }
    }
    return best;
  };
  for (int trial = 0; trial < 30; ++trial) {
    std::vector<Vector3d> pts;
    std::vector<std::uint8_t> labels;
    for (int k = 0; k < 400; ++k) {
      const Vector3d p = centre(0.8 * Vector3d(u(rng), u(rng), u(rng)));
      const auto l = static_cast<std::uint8_t>(label(rng));
      pts.push_back(p);
      labels.push_back(l);
      pts.push_back(-p);  // its mirror through the origin: an exact tie for a point capsule there
      labels.push_back(l);
    }
    cg::HumanMap map(params(kRes));
    build(map, pts, Eigen::Isometry3d::Identity(), labels);
    std::array<cg::CapsuleB, 4> robot = random_capsules<4>(rng, 0.8, 0.05);
    robot[0].a = robot[0].b = Vector3d::Zero();  // a point: ties between mirrored voxels
    robot[1].radius_m = 0.3;                     // inside the clusters: ties at 0
    std::array<cg::MapDistance, 4 * kSlots> per{};
    map.distance_direct_by_region(robot, slot, kSlots, per);
    for (std::size_t c = 0; c < robot.size(); ++c) {
      for (std::size_t s = 0; s < kSlots; ++s) {
        const cg::MapDistance want = plain(map, robot[c], s);
        const cg::MapDistance& got = per[c * kSlots + s];
        ASSERT_EQ(got.valid, want.valid) << trial << " " << c << " " << s;
        if (!want.valid)
          continue;
        EXPECT_EQ(got.distance_m, want.distance_m) << trial << " " << c << " " << s;
        EXPECT_EQ(got.p_human_B, want.p_human_B) << trial << " " << c << " " << s;
        EXPECT_EQ(got.p_robot_B, want.p_robot_B) << trial << " " << c << " " << s;
        EXPECT_EQ(got.region, want.region);
        EXPECT_EQ(got.link, want.link);
      }
    }
    // A short out: only whole rows are written, the rest untouched.
    std::array<cg::MapDistance, 4 * kSlots - 1> short_out{};
    for (auto& d : short_out)
      d.distance_m = -7.0;
    map.distance_direct_by_region(robot, slot, kSlots, short_out);
    for (std::size_t k = 3 * kSlots; k < short_out.size(); ++k)
      EXPECT_EQ(short_out[k].distance_m, -7.0);
    for (std::size_t k = 0; k < 3 * kSlots; ++k)
      EXPECT_EQ(short_out[k].distance_m, per[k].distance_m);
    map.distance_direct_by_region(robot, slot, 0, std::span<cg::MapDistance>{});
    map.distance_direct_by_region(std::span<const cg::CapsuleB>{}, slot, kSlots, per);
  }
  cg::HumanMap empty(params(kRes));
  std::array<cg::CapsuleB, 1> one = {capsule_B()};
  std::array<cg::MapDistance, kSlots> row{};
  empty.distance_direct_by_region(one, slot, kSlots, row);
  for (const cg::MapDistance& d : row) {
    EXPECT_TRUE(d.valid && d.empty && std::isinf(d.distance_m));
  }
}
