// Unseen space as possibly occupied (perception/unseen_space.hpp, issue 15). The frames come
// from the simulator's ray caster (sim/raycast.hpp, written apart from the monitor), and every
// expected set is derived here from the geometry: the camera's view cone, the shadow line of an
// occluder, a person's reach v_H t.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>

#include "perception/background.hpp"
#include "perception/cloud_layout.hpp"
#include "perception/unseen_space.hpp"
#include "sim/raycast.hpp"

namespace cg = cobot_guard;

namespace {

constexpr double kVoxel = 0.05;
constexpr double kVH = 2.0;  // the ISO 13855 largest

/// A 2 x 2 x 2 m cell with one camera 3 m above the floor centre looking down, 100 x 100 degrees:
/// the whole volume is in view (at 2 m, 1 m below the camera, the view is 2.4 m wide).
struct Cell {
  cg::sim::SensorModel sensor;
  cg::BackgroundSensor bg;
  cg::BackgroundScene scene;
  cg::UnseenParams params;
  std::mt19937 rng{7};

  explicit Cell(double fov_deg = 100.0) {
    sensor.name = "top";
    sensor.X_WS = Eigen::Isometry3d::Identity();
    sensor.X_WS.translation() = Eigen::Vector3d(0.0, 0.0, 3.0);
    sensor.X_WS.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    sensor.width_px = sensor.height_px = 192;
    sensor.fov_horizontal_deg = sensor.fov_vertical_deg = fov_deg;
    sensor.range_min_m = 0.3;
    sensor.range_max_m = 6.0;
    bg.X_WS = sensor.X_WS;
    bg.width_px = sensor.width_px;
    bg.height_px = sensor.height_px;
    bg.fov_horizontal_deg = bg.fov_vertical_deg = fov_deg;
    bg.range_min_m = sensor.range_min_m;
    bg.range_max_m = sensor.range_max_m;
    bg.volume_min_W = Eigen::Vector3d(-1.0, -1.0, 0.0);
    bg.volume_max_W = Eigen::Vector3d(1.0, 1.0, 2.0);
    params.voxel_size_m = kVoxel;
    params.volume_min_W = bg.volume_min_W;
    params.volume_max_W = bg.volume_max_W;
    params.growth_speed_m_per_s = kVH;
    params.depth_margin_m = 0.03;
    params.scene_tolerance_m = 0.03;
    params.robot_margin_m = 0.03;
    params.min_person_volume_m3 = 0.03;
  }
  cg::UnseenSpace make() const {
    cg::UnseenParams q = params;
    q.floor_z_m = scene.floor_z_m;
    q.solid_W = scene.boxes;
    return cg::UnseenSpace(q, {cg::unseen_camera(bg, scene)}, Eigen::Isometry3d::Identity());
  }
  /// The camera's depth image of the cell's floor and boxes plus `extra` boxes and capsules.
  std::vector<float> depth(const std::vector<Eigen::AlignedBox3d>& extra = {},
                           const std::vector<cg::sim::LabeledCapsule>& capsules = {}) {
    cg::sim::SceneGeometry g;
    g.floor_z_m = scene.floor_z_m;
    g.boxes = scene.boxes;
    g.boxes.insert(g.boxes.end(), extra.begin(), extra.end());
    g.capsules = capsules;
    cg::PointCloudSample cloud;
    cg::sim::render_depth(sensor, g, rng, 0, cloud);
    const cg::CloudLayoutCheck layout = cg::check_cloud_layout(cloud);
    EXPECT_TRUE(layout.ok);
    const cg::BackgroundModel model = cg::make_background(bg, scene, {0.03, 0.05});
    std::vector<float> z(static_cast<std::size_t>(bg.width_px * bg.height_px));
    EXPECT_TRUE(cg::depth_image(model, cloud, layout.layout, z));
    return z;
  }
};

std::int64_t ns(double s) {
  return static_cast<std::int64_t>(std::llround(s * 1e9));
}

/// The centre of the voxel holding p.
Eigen::Vector3d voxel_centre(const Eigen::Vector3d& p) {
  return ((p / kVoxel).array().floor() + 0.5).matrix() * kVoxel;
}

}  // namespace

TEST(UnseenSpace, AtStartUpEverythingIsPossiblyOccupied) {
  Cell cell;
  const cg::UnseenSpace u = cell.make();
  // 2 x 2 x 2 m in 0.05 m voxels: 40^3, all of it space (no boxes; the floor is its bottom).
  EXPECT_EQ(u.possible_count(), 40u * 40u * 40u);
  EXPECT_TRUE(u.possibly_occupied({0.3, -0.2, 1.0}));
}

TEST(UnseenSpace, AnEmptyCellInViewIsSeenFreeDownToTheFloor) {
  Cell cell;
  cg::UnseenSpace u = cell.make();
  const cg::UnseenStats s = u.update(0, cell.depth(), ns(0.0), ns(0.0), {}, {});
  EXPECT_TRUE(s.cut);
  // Every voxel of the volume lies in the 100 degree cone and in front of the floor, the layer
  // on the floor included (the floor is the solid behind it): nothing stays possibly occupied,
  // except the voxels nearer than range_min (none: the top is 1 m below the camera).
  EXPECT_EQ(u.possible_count(), 0u);
  EXPECT_FALSE(u.possibly_occupied({0.0, 0.0, 0.02}));
  EXPECT_FALSE(u.possibly_occupied({0.97, 0.97, 1.97}));
}

TEST(UnseenSpace, SpaceOutOfViewStaysPossiblyOccupied) {
  Cell cell(60.0);  // 30 degrees half-angle: at 1.5 m below the camera, 0.866 m off axis
  cg::UnseenSpace u = cell.make();
  (void)u.update(0, cell.depth(), ns(0.0), ns(0.0), {}, {});
  const double tan30 = std::tan(M_PI / 6.0);
  // A voxel wholly inside the cone (its bounding sphere within) is seen; one wholly out is not.
  // The map's set reaches one voxel further (the budget beyond R).
  const double z = 1.5, depth = 3.0 - z, rho = 0.5 * std::sqrt(3.0) * kVoxel;
  const double edge = depth * tan30;
  EXPECT_FALSE(u.possibly_occupied(voxel_centre({edge - 3 * rho - kVoxel, 0.0, z})));
  EXPECT_TRUE(u.possibly_occupied(voxel_centre({edge + 3 * rho, 0.0, z})));
  EXPECT_TRUE(u.possibly_occupied(voxel_centre({0.95, 0.95, 1.9})));
  EXPECT_FALSE(u.visible_to(0, voxel_centre({0.95, 0.95, 1.9})));
}

TEST(UnseenSpace, TheShadowOfAnOccluderStaysPossiblyOccupiedWhatIsInFrontIsFree) {
  Cell cell;
  cg::UnseenSpace u = cell.make();
  // A person-sized box (not part of the static cell) 1.0 to 1.6 m high over the centre.
  const Eigen::AlignedBox3d person(Eigen::Vector3d(-0.2, -0.2, 1.0),
                                   Eigen::Vector3d(0.2, 0.2, 1.6));
  (void)u.update(0, cell.depth({person}), ns(0.0), ns(0.0), {}, {});
  EXPECT_FALSE(u.possibly_occupied(voxel_centre({0.0, 0.0, 1.8})));  // above it: seen
  EXPECT_TRUE(u.possibly_occupied(voxel_centre({0.0, 0.0, 0.5})));   // below it: its shadow
  // The shadow's edge: the line from the camera over the box's top edge at (0.2, 1.6) (its
  // silhouette from above) passes z = 0.3 at x = 0.2 * 2.7 / 1.4 = 0.386. A voxel past it is
  // seen once its sphere (0.043 m), the rounding of its image to pixels and the 3 x 3 minimum (a
  // pixel each, 0.034 m at 2.7 m for 192 pixels over 100 degrees), the map's budget voxel and
  // the centre's rounding (0.05 + 0.025 m) are clear of the line: beyond 0.386 + 0.186 = 0.57;
  // one inside it is not.
  EXPECT_TRUE(u.possibly_occupied(voxel_centre({0.3, 0.0, 0.3})));
  EXPECT_FALSE(u.possibly_occupied(voxel_centre({0.6, 0.0, 0.3})));
}

TEST(UnseenSpace, SpaceBehindATableStaysUnseenTheTableIsNoSpace) {
  Cell cell;
  // A table 0.8 m high; the camera looks down at it from above its centre.
  cell.scene.boxes.emplace_back(Eigen::Vector3d(-0.4, -0.4, 0.0), Eigen::Vector3d(0.4, 0.4, 0.8));
  cg::UnseenSpace u = cell.make();
  // 40^3 voxels less the table's 16 x 16 x 16 (its faces lie on voxel faces).
  EXPECT_EQ(u.possible_count(), 40u * 40u * 40u - 16u * 16u * 16u);
  (void)u.update(0, cell.depth(), ns(0.0), ns(0.0), {}, {});
  EXPECT_FALSE(u.possibly_occupied(voxel_centre({0.0, 0.0, 0.82})));  // on the table top
  EXPECT_FALSE(u.possibly_occupied(voxel_centre({0.0, 0.0, 0.4})));   // inside: no space
  // Beside the table low down: the camera's line over the table's top edge (0.4, 0.8) meets
  // z = 0.1 at x = 0.4 * 2.9 / 2.2 = 0.527: inside that, behind the table, unseen; seen beyond
  // it by the margins of the shadow above (pixels of 0.036 m at 2.9 m): 0.527 + 0.19 = 0.72.
  EXPECT_TRUE(u.possibly_occupied(voxel_centre({0.43, 0.0, 0.1})));
  EXPECT_FALSE(u.possibly_occupied(voxel_centre({0.75, 0.0, 0.1})));
}

TEST(UnseenSpace, PossiblyOccupiedSpaceGrowsAtLeastAtTheHumanSpeed) {
  Cell cell;
  // A "person" of one voxel, so small a person that no pocket is too small for one.
  cell.params.min_person_volume_m3 = 1e-6;
  cg::UnseenSpace u = cell.make();
  (void)u.update(0, cell.depth(), ns(0.0), ns(0.0), {}, {});
  ASSERT_EQ(u.possible_count(), 0u);
  // A person in view at one voxel; then 0.1 s without evidence: a person there could be
  // anywhere within v_H 0.1 = 0.2 m of that voxel's box.
  cg::Voxel v;
  v.c_B = voxel_centre({0.0, 0.0, 1.0});
  (void)u.update(0, cell.depth(), ns(0.0), ns(0.0), {}, std::span<const cg::Voxel>(&v, 1));
  (void)u.update(0, {}, ns(0.1), ns(0.1), {}, {});
  const double r = kVH * 0.1;
  const double half = 0.5 * kVoxel;
  const std::array<Eigen::Vector3d, 3> dirs{Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                            Eigen::Vector3d(1, 1, 1).normalized()};
  for (const Eigen::Vector3d& dir : dirs) {
    // Physics: a point r - 1 mm from the box (off its face or its corner) is reachable.
    const Eigen::Vector3d off = half * dir.cwiseSign() + dir * (r - 1e-3);
    EXPECT_TRUE(u.possibly_occupied(v.c_B + off)) << dir.transpose();
  }
  // The grid's superset: R a cube of floor(r / edge) = 4 voxels each way, the map's set one more
  // (the budget left, under an edge); 6 voxels off is out.
  EXPECT_FALSE(u.possibly_occupied(v.c_B + Eigen::Vector3d(6 * kVoxel, 0, 0)));
  EXPECT_TRUE(u.possibly_occupied(v.c_B + Eigen::Vector3d(5 * kVoxel, 5 * kVoxel, 5 * kVoxel)));
  // In steps of a thirtieth of a second (the budget carried from step to step), the same reach.
  cg::UnseenSpace w = cell.make();
  (void)w.update(0, cell.depth(), ns(0.0), ns(0.0), {}, std::span<const cg::Voxel>(&v, 1));
  for (int k = 1; k <= 3; ++k)
    (void)w.update(0, {}, ns(k / 30.0), ns(k / 30.0), {}, {});
  for (const Eigen::Vector3d& dir : dirs)
    EXPECT_TRUE(w.possibly_occupied(v.c_B + half * dir.cwiseSign() + dir * (r - 1e-3)));
  EXPECT_FALSE(w.possibly_occupied(v.c_B + Eigen::Vector3d(6 * kVoxel, 0, 0)));
  // Stamps that advance a tenth as fast as the frames arrive do not slow it: the monotonic
  // clock of their arrival counts.
  cg::UnseenSpace x = cell.make();
  (void)x.update(0, cell.depth(), ns(0.0), ns(0.0), {}, std::span<const cg::Voxel>(&v, 1));
  for (int k = 1; k <= 3; ++k)
    (void)x.update(0, {}, ns(k / 300.0), ns(k / 30.0), {}, {});
  for (const Eigen::Vector3d& dir : dirs)
    EXPECT_TRUE(x.possibly_occupied(v.c_B + half * dir.cwiseSign() + dir * (r - 1e-3)));
  // A frame at 0.1 s again cuts it back to what it shows (nobody).
  (void)u.update(0, cell.depth(), ns(0.1), ns(0.1), {}, {});
  EXPECT_EQ(u.possible_count(), 0u);
}

TEST(UnseenSpace, PeopleEnterThroughOpenFacesOnly) {
  Cell cell;
  cell.params.open_face[static_cast<int>(cg::VolumeFace::kXMax)] = true;
  cg::UnseenSpace u = cell.make();
  (void)u.update(0, cell.depth(), ns(0.0), ns(0.0), {}, {});
  ASSERT_EQ(u.possible_count(), 0u);
  (void)u.update(0, {}, ns(0.05), ns(0.05), {}, {});  // no evidence for 50 ms: 0.1 m in from x = 1
  EXPECT_TRUE(u.possibly_occupied({1.0 - 0.1 + 1e-3, 0.0, 1.0}));
  EXPECT_TRUE(u.possibly_occupied({0.99, -0.99, 0.02}));
  EXPECT_FALSE(u.possibly_occupied({1.0 - 0.15 - 1e-3, 0.0, 1.0}));
  EXPECT_FALSE(u.possibly_occupied({-0.99, 0.0, 1.0}));  // the wall at x = -1
  EXPECT_FALSE(u.possibly_occupied({0.0, 0.99, 1.0}));
}

// The restart interlock's all-clear (UnseenSpace::confirm_clear): refused until the camera has
// shown evidence; then R is empty, and it grows again from the open face as before, from the
// time the set stood for (the last frame, not the confirmation): 50 ms later, the 0.1 m band
// at x = 1 as in PeopleEnterThroughOpenFacesOnly, and what was out of view before stays clear
// (nobody could have got there without crossing seen space).
TEST(UnseenSpace, AnAllClearEmptiesTheSetWhichGrowsAgainFromTheOpenFaces) {
  Cell cell(60.0);  // 30 degrees half-angle: the volume's outer parts are out of view
  cell.params.open_face[static_cast<int>(cg::VolumeFace::kXMax)] = true;
  cg::UnseenSpace u = cell.make();
  EXPECT_FALSE(u.confirm_clear());  // no frame yet: no time to grow from
  (void)u.update(0, {}, ns(0.0), ns(0.0), {}, {});
  EXPECT_FALSE(u.confirm_clear());  // a frame without depth shows nothing
  EXPECT_EQ(u.possible_count(), 40u * 40u * 40u);
  (void)u.update(0, cell.depth(), ns(0.01), ns(0.01), {}, {});
  ASSERT_TRUE(u.possibly_occupied({0.95, 0.95, 1.9}));  // out of view
  ASSERT_TRUE(u.confirm_clear());
  EXPECT_EQ(u.possible_count(), 0u);
  (void)u.update(0, {}, ns(0.06), ns(0.06), {}, {});  // 50 ms after the last frame
  EXPECT_TRUE(u.reachable({1.0 - 0.1 + 1e-3, 0.0, 1.0}));
  EXPECT_FALSE(u.reachable({1.0 - 0.15 - 1e-3, 0.0, 1.0}));
  EXPECT_FALSE(u.reachable({-0.95, -0.95, 1.9}));  // out of view, but behind the wall x = -1
}

TEST(UnseenSpace, APocketTooSmallForAPersonIsClearedOneTouchingSomeoneIsNot) {
  Cell cell;
  // A shelf 0.08 x 0.08 x 0.05 m at 0.1 m above the floor hides a pocket below it from the
  // camera: by the lines from the camera over its edges about 0.085 m wide, a pixel (0.037 m at
  // the floor) more each way for the 3 x 3 minimum and the voxels' spheres: at most 4 x 4 x 3
  // voxels of 0.05 m; with the budget's voxel around it (the set the map takes) 6 x 6 x 4, 18
  // litres: below the 30 litres of the smallest person, and closed on every side by seen space.
  cell.scene.boxes.emplace_back(Eigen::Vector3d(-0.04, -0.04, 0.1),
                                Eigen::Vector3d(0.04, 0.04, 0.15));
  cg::UnseenSpace u = cell.make();
  EXPECT_GT(u.update(0, cell.depth(), ns(0.0), ns(0.0), {}, {}).pockets, 0u);
  EXPECT_FALSE(u.possibly_occupied(voxel_centre({0.0, 0.0, 0.05})));
  // The same pocket, with a person's voxel in view touching it: kept.
  cg::UnseenSpace w = cell.make();
  cg::Voxel v;
  v.c_B = voxel_centre({0.075, 0.0, 0.075});  // at the pocket's rim
  (void)w.update(0, cell.depth(), ns(0.0), ns(0.0), {}, std::span<const cg::Voxel>(&v, 1));
  EXPECT_TRUE(w.possibly_occupied(voxel_centre({0.0, 0.0, 0.05})));
  // And with a smallest person below 2 litres, kept too.
  cell.params.min_person_volume_m3 = 0.002;
  cg::UnseenSpace x = cell.make();
  (void)x.update(0, cell.depth(), ns(0.0), ns(0.0), {}, {});
  EXPECT_TRUE(x.possibly_occupied(voxel_centre({0.0, 0.0, 0.05})));
}

TEST(UnseenSpace, TheRobotsBodyHoldsNobodyAndItsShadowSeenFreeStaysFree) {
  Cell cell;
  cg::UnseenSpace u = cell.make();
  (void)u.update(0, cell.depth(), ns(0.0), ns(0.0), {}, {});
  ASSERT_EQ(u.possible_count(), 0u);
  // An arm link moves in over the centre at 1.0 m: its shadow below is unseen now, but was seen
  // free and touches nothing possibly occupied: it stays free, frame after frame.
  cg::CapsuleB link{{-0.3, 0.0, 1.0}, {0.3, 0.0, 1.0}, 0.06, 1};
  cg::sim::LabeledCapsule drawn{link.a, link.b, link.radius_m, 0};
  for (int k = 1; k <= 10; ++k)
    (void)u.update(0, cell.depth({}, {drawn}), ns(k / 30.0), ns(k / 30.0), std::span(&link, 1), {});
  EXPECT_EQ(u.possible_count(), 0u);
  // At start-up the same shadow is possibly occupied: it reaches the floor (0.12 x 0.6 x 1 m,
  // 72 litres, more than a person) and stays so.
  cg::UnseenSpace w = cell.make();
  for (int k = 0; k <= 10; ++k)
    (void)w.update(0, cell.depth({}, {drawn}), ns(k / 30.0), ns(k / 30.0), std::span(&link, 1), {});
  EXPECT_TRUE(w.possibly_occupied(voxel_centre({0.0, 0.0, 0.5})));
  EXPECT_FALSE(w.reachable(voxel_centre({0.0, 0.0, 1.0})));         // inside the link: nobody
  EXPECT_TRUE(w.possibly_occupied(voxel_centre({0.0, 0.0, 1.0})));  // but it touches the set
}

TEST(UnseenSpace, AHandThatSlipsBehindTheArmStaysPossiblyOccupied) {
  Cell cell;
  cg::UnseenSpace u = cell.make();
  cg::CapsuleB link{{-0.3, 0.0, 1.0}, {0.3, 0.0, 1.0}, 0.06, 1};
  cg::sim::LabeledCapsule drawn{link.a, link.b, link.radius_m, 0};
  (void)u.update(0, cell.depth({}, {drawn}), ns(0.0), ns(0.0), std::span(&link, 1), {});
  // A hand in view beside the shadow, at 0.9 m.
  cg::Voxel hand;
  hand.c_B = voxel_centre({0.0, 0.12, 0.9});
  const Eigen::AlignedBox3d hand_box(hand.c_B.array() - 0.025, hand.c_B.array() + 0.025);
  (void)u.update(0, cell.depth({hand_box}, {drawn}), ns(1 / 30.0), ns(1 / 30.0),
                 std::span(&link, 1), std::span<const cg::Voxel>(&hand, 1));
  // Next frame it is gone from view: under the arm, at most v_H / 30 = 0.067 m away.
  (void)u.update(0, cell.depth({}, {drawn}), ns(2 / 30.0), ns(2 / 30.0), std::span(&link, 1), {});
  EXPECT_TRUE(u.possibly_occupied(voxel_centre({0.0, 0.06, 0.9})));
  EXPECT_TRUE(u.possibly_occupied(voxel_centre({0.0, 0.0, 0.9})));
}

TEST(UnseenSpace, AFrameOlderThanTheSetCutsNothing) {
  Cell cell;
  cg::UnseenSpace u = cell.make();
  const cg::UnseenStats later = u.update(0, {}, ns(1.0), ns(1.0), {}, {});
  EXPECT_FALSE(later.cut);
  const cg::UnseenStats older = u.update(0, cell.depth(), ns(0.9), ns(0.9), {}, {});
  EXPECT_FALSE(older.cut);
  EXPECT_EQ(u.possible_count(), 40u * 40u * 40u);
}

TEST(UnseenSpace, APixelWithoutAReturnProvesNothing) {
  Cell cell;
  cg::UnseenSpace u = cell.make();
  std::vector<float> z = cell.depth();
  // The pixels around the optical axis lose their returns (NaN): the column below them stays.
  for (int v = 88; v < 104; ++v)
    for (int c = 88; c < 104; ++c)
      z[static_cast<std::size_t>(v * 192 + c)] = std::numeric_limits<float>::quiet_NaN();
  (void)u.update(0, z, ns(0.0), ns(0.0), {}, {});
  EXPECT_TRUE(u.possibly_occupied(voxel_centre({0.0, 0.0, 1.0})));
  EXPECT_FALSE(u.possibly_occupied(voxel_centre({0.6, 0.0, 1.0})));
}

TEST(UnseenSpace, AnIsolatedPixelWithoutAReturnHidesNobodyAPairOfThemMay) {
  // Real depth cameras (and the simulator's, `dropout`) lose single pixels at random. One pixel
  // in every 3 x 3 lost, each with its 8 neighbours on the floor: what its ray alone could hide
  // passes between theirs (under two pixel pitches, 2 x 2 tan(50 deg) / 192 x 2 m = 0.050 m
  // at 1 m above the floor), so the empty cell is still seen free everywhere, as without them.
  Cell cell;
  cell.params.min_person_volume_m3 = 1e-9;  // no pocket is cleared: the evidence alone counts
  cg::UnseenSpace u = cell.make();
  std::vector<float> z = cell.depth();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 1; v < 191; v += 3)
    for (int c = 1; c < 191; c += 3)
      z[static_cast<std::size_t>(v * 192 + c)] = nan;
  (void)u.update(0, z, ns(0.0), ns(0.0), {}, {});
  EXPECT_EQ(u.possible_count(), 0u);
  // Two neighbouring pixels without returns (a dark object wider than a pixel pitch) prove
  // nothing: the voxel their rays cross 1 m above the floor stays. Pixels (96, 96) and
  // (97, 96): rays x = (u + 0.5 - 96) 2 tan(50 deg) / 192 per metre of depth, 2 m deep at
  // z = 1 m: x in [0.012, 0.037], y = -0.012, inside the voxel [0, 0.05] x [-0.05, 0].
  cg::UnseenSpace pair = cell.make();
  z = cell.depth();
  z[96 * 192 + 96] = z[96 * 192 + 97] = nan;
  (void)pair.update(0, z, ns(0.0), ns(0.0), {}, {});
  EXPECT_TRUE(pair.reachable(voxel_centre({0.02, -0.02, 1.0})));
  EXPECT_FALSE(pair.reachable(voxel_centre({0.6, 0.0, 1.0})));
}

TEST(UnseenSpace, ALostPixelAmongReturnsOnAnObjectClearsNothing) {
  // Review: a dark hand with its fingers pointing at the camera loses the one pixel it covers,
  // while its neighbours return the forearm behind it. Here the forearm is a box not in the
  // scene, 0.6 x 0.6 m and 0.8 m tall under the camera, and pixel (96, 96), whose ray crosses
  // the voxel [0, 0.05] x [-0.05, 0] x [1.0, 1.05] (0.2 m above the box: x = 0.012, y = -0.012
  // 2 m deep), has no return. Its neighbours are not the static scene, so it clears nothing
  // (filled from them it would clear its ray down to the box, 2.2 m deep); the voxel stays,
  // while one 0.2 m above the box off that ray is seen free.
  Cell cell;
  cell.params.min_person_volume_m3 = 1e-9;
  cg::UnseenSpace u = cell.make();
  std::vector<float> z = cell.depth(
      {Eigen::AlignedBox3d(Eigen::Vector3d(-0.3, -0.3, 0.0), Eigen::Vector3d(0.3, 0.3, 0.8))});
  z[96 * 192 + 96] = std::numeric_limits<float>::quiet_NaN();
  (void)u.update(0, z, ns(0.0), ns(0.0), {}, {});
  EXPECT_TRUE(u.reachable(voxel_centre({0.02, -0.02, 1.0})));
  EXPECT_FALSE(u.reachable(voxel_centre({0.2, -0.2, 1.0})));
}

TEST(UnseenSpace, DepthImageDropsReturnsOffTheirRayOrOutOfRange) {
  Cell cell;
  cg::PointCloudSample cloud;
  cg::sim::render_depth(cell.sensor, {}, cell.rng, 0, cloud);
  const cg::CloudLayoutCheck layout = cg::check_cloud_layout(cloud);
  ASSERT_TRUE(layout.ok);
  // Pixel (10, 20)'s point moved onto pixel (60, 20)'s ray; pixel (30, 30)'s beyond range.
  const auto at = [&](int u, int v) {
    return reinterpret_cast<float*>(cloud.data.data() + v * cloud.row_step + u * cloud.point_step);
  };
  std::copy_n(at(60, 20), 3, at(10, 20));
  for (int k = 0; k < 3; ++k)
    at(30, 30)[k] *= 3.0f;  // 9 m
  const cg::BackgroundModel model = cg::make_background(cell.bg, cell.scene, {0.03, 0.05});
  std::vector<float> z(192 * 192);
  ASSERT_TRUE(cg::depth_image(model, cloud, layout.layout, z));
  EXPECT_TRUE(std::isnan(z[20 * 192 + 10]));
  EXPECT_TRUE(std::isnan(z[30 * 192 + 30]));
  EXPECT_NEAR(z[20 * 192 + 60], 3.0, 1e-3);  // the floor 3 m below
  // Not organized at the camera's resolution: no depth at all.
  cloud.height = 1;
  cloud.width = 192 * 192;
  cloud.row_step = cloud.width * cloud.point_step;
  EXPECT_FALSE(cg::depth_image(model, cloud, layout.layout, z));
}

TEST(UnseenSpace, CoverageCountsTheVoxelsSomeCameraCanShowFree) {
  // 100 degrees: the whole volume is in view (1 m below the camera the view is 2.4 m wide).
  const cg::UnseenSpace::Coverage all = Cell().make().coverage();
  EXPECT_EQ(all.space, 40u * 40u * 40u);
  EXPECT_EQ(all.seen, all.space);
  EXPECT_EQ(all.seen_twice, 0u);  // one camera
  // 60 degrees: a voxel can be shown free only if it lies wholly in the view's pyramid; count
  // those by their corners (the model's bounding sphere is stricter, but by less than a pixel's
  // worth of the view's edge).
  const cg::UnseenSpace::Coverage narrow = Cell(60.0).make().coverage();
  const double t = std::tan(M_PI / 6.0);
  std::size_t inside = 0;
  for (int k = 0; k < 40; ++k)
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i < 40; ++i) {
        bool in = true;
        for (int corner = 0; corner < 8; ++corner) {
          const double x = -1.0 + (i + (corner & 1)) * kVoxel;
          const double y = -1.0 + (j + ((corner >> 1) & 1)) * kVoxel;
          const double depth = 3.0 - (k + ((corner >> 2) & 1)) * kVoxel;
          in = in && std::abs(x) < t * depth && std::abs(y) < t * depth;
        }
        inside += in ? 1 : 0;
      }
  EXPECT_LE(narrow.seen, inside);
  EXPECT_GE(static_cast<double>(narrow.seen), 0.85 * static_cast<double>(inside));
}

TEST(UnseenSpace, ALinkInsideUnseenSpaceTouchesIt) {
  // Nothing seen yet (no evidence): all space is possibly occupied, a link in the middle of it.
  // Its surface is the volume's border, 0.9 m away; the link's own cells go to the map too.
  Cell cell;
  cg::UnseenSpace u = cell.make();
  const cg::CapsuleB link{{-0.3, 0.0, 1.0}, {0.3, 0.0, 1.0}, 0.03, 1};
  (void)u.update(0, {}, ns(0.0), ns(0.0), std::span(&link, 1), {});
  const std::span<const std::int64_t> keys = u.surface_keys();
  const auto has = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d g = (p / kVoxel).array().floor();
    const std::int64_t k =
        cg::voxel_key(static_cast<std::int64_t>(g.x()), static_cast<std::int64_t>(g.y()),
                      static_cast<std::int64_t>(g.z()));
    return std::find(keys.begin(), keys.end(), k) != keys.end();
  };
  EXPECT_TRUE(has({0.0, 0.0, 1.0}));
  EXPECT_TRUE(has({-0.29, 0.0, 1.0}));
  EXPECT_FALSE(has({0.0, 0.3, 1.0}));  // E's inside away from the link: not needed
  EXPECT_TRUE(has({0.0, 0.99, 1.0}));  // its surface
}

namespace {

/// Whether `keys` holds the voxel of p.
bool holds(std::span<const std::int64_t> keys, const Eigen::Vector3d& p) {
  const Eigen::Vector3d g = (p / kVoxel).array().floor();
  const std::int64_t k =
      cg::voxel_key(static_cast<std::int64_t>(g.x()), static_cast<std::int64_t>(g.y()),
                    static_cast<std::int64_t>(g.z()));
  return std::find(keys.begin(), keys.end(), k) != keys.end();
}

}  // namespace

// Review of issue 15: an older frame's robot left R where the robot had been (it had moved on,
// a hand could follow it).
TEST(UnseenSpace, AStaleFrameDoesNotTakeTheRobotOfItsTimeOutOfR) {
  Cell cell;
  cg::UnseenSpace u = cell.make();
  (void)u.update(0, {}, ns(1.0), ns(1.0), {}, {});
  const std::size_t before = u.possible_count();
  const cg::CapsuleB link{{-0.3, 0.0, 1.0}, {0.3, 0.0, 1.0}, 0.08, 1};
  const cg::UnseenStats older =
      u.update(0, cell.depth(), ns(0.9), ns(1.0), std::span(&link, 1), {});
  EXPECT_FALSE(older.cut);
  EXPECT_EQ(u.possible_count(), before);
  EXPECT_TRUE(u.reachable(voxel_centre({0.0, 0.0, 1.0})));
}

// Review of issue 15: a closed pocket exactly as large as the smallest person was cleared.
TEST(UnseenSpace, APocketAsLargeAsTheSmallestPersonIsKept) {
  Cell cell;
  // A closed cavity of 2 x 2 x 2 voxels (1 litre) in walls 0.05 m thick: nothing sees into it.
  const Eigen::Vector3d lo(0.0, 0.0, 1.0), hi(0.1, 0.1, 1.1);
  const double t = 0.05;
  for (int a = 0; a < 3; ++a) {
    Eigen::Vector3d wall_lo = lo.array() - t, wall_hi = hi.array() + t;
    wall_hi[a] = lo[a];
    cell.scene.boxes.emplace_back(wall_lo, wall_hi);
    wall_lo = lo.array() - t;
    wall_hi = hi.array() + t;
    wall_lo[a] = hi[a];
    cell.scene.boxes.emplace_back(wall_lo, wall_hi);
  }
  for (const double litres : {0.9, 1.0, 1.01}) {
    cell.params.min_person_volume_m3 = litres * 1e-3;
    cg::UnseenSpace u = cell.make();
    (void)u.update(0, cell.depth(), ns(0.0), ns(0.0), {}, {});
    // 8 voxels of 0.125 litres: kept for a person of up to 1 litre, cleared for a larger one.
    EXPECT_EQ(u.reachable({0.05, 0.05, 1.05}), litres <= 1.0) << litres;
  }
}

// Review of issue 15: voxels whose centre lay just outside a face were never possibly occupied.
TEST(UnseenSpace, EveryPointOfTheVolumeIsPossiblyOccupiedAtStartUp) {
  Cell cell;
  cell.params.volume_min_W.x() = -1.02;
  cell.bg.volume_min_W.x() = -1.02;
  const cg::UnseenSpace u = cell.make();
  EXPECT_TRUE(u.possibly_occupied({-1.01, 0.0, 1.0}));
  EXPECT_TRUE(u.possibly_occupied({0.99, 0.99, 1.99}));
}

// Review of issue 15: while guiding the map leaves out the operator zone; the set's surface must
// run round it, or its inside beyond the zone has no voxel in the map.
TEST(UnseenSpace, TheSetsSurfaceRunsRoundTheOperatorZone) {
  Cell cell;
  cg::UnseenSpace u = cell.make();
  const cg::ZoneB zone{{0.0, 0.0, 1.0}, 0.2};
  (void)u.update(0, {}, ns(0.0), ns(0.0), {}, {}, {}, &zone);
  EXPECT_TRUE(holds(u.surface_keys(), {0.225, 0.025, 1.025}));   // just outside the zone
  EXPECT_FALSE(holds(u.surface_keys(), {0.525, 0.025, 1.025}));  // E's inside, away from it
}

// Each camera's cut re-added the neighbours that camera could not show free, though another
// camera had just seen them: a layer or two of flicker wherever the views differ. Two cameras at
// one pose; the second's frame (t = 0) shows everything, the first's (16.7 ms later) has no
// returns in the pixel columns 128 to 131 (lines of sight x / depth in 0.40 to 0.44). An open
// face at x = 1 puts its layer of voxels back in R each frame; the first camera sees that layer
// (x / depth about 0.49 at 1 m height) and clears it, but not its inner neighbour at x 0.925
// (0.44 to 0.485, within a pixel of the columns, the 3 x 3 minimum). The second camera saw that
// neighbour free 16.7 ms before, grown by v_H times that (0.033 m): nobody can be there.
TEST(UnseenSpace, AnotherCamerasRecentFrameKeepsItsNeighboursFree) {
  Cell cell;
  cell.params.open_face[static_cast<int>(cg::VolumeFace::kXMax)] = true;
  cg::UnseenParams q = cell.params;
  q.floor_z_m = cell.scene.floor_z_m;
  const cg::UnseenCamera camera = cg::unseen_camera(cell.bg, cell.scene);
  cg::UnseenSpace u(q, {camera, camera}, Eigen::Isometry3d::Identity());
  const std::vector<float> full = cell.depth();
  std::vector<float> holed = full;
  for (int v = 0; v < 192; ++v)
    for (int c = 128; c <= 131; ++c)
      holed[static_cast<std::size_t>(v * 192 + c)] = std::numeric_limits<float>::quiet_NaN();
  (void)u.update(1, full, ns(0.0), ns(0.0), {}, {});
  ASSERT_FALSE(u.reachable({0.925, 0.0, 1.0}));
  (void)u.update(0, holed, ns(1 / 60.0), ns(1 / 60.0), {}, {});
  EXPECT_FALSE(u.reachable({0.975, 0.0, 1.0}));  // the face's layer, seen and cleared
  EXPECT_FALSE(u.reachable({0.925, 0.0, 1.0}));  // its neighbour, seen by the other camera
  // Alone, the first camera leaves that neighbour possibly occupied (a person at the face
  // could have stepped in where it cannot see).
  cg::UnseenSpace alone(q, {camera}, Eigen::Isometry3d::Identity());
  (void)alone.update(0, full, ns(0.0), ns(0.0), {}, {});
  (void)alone.update(0, holed, ns(1 / 60.0), ns(1 / 60.0), {}, {});
  EXPECT_TRUE(alone.reachable({0.925, 0.0, 1.0}));
}
