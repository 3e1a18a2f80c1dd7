// The reference background of a depth sensor (perception/background.hpp, issue 14): every
// frame of a sensor must show its static cell (floor, boxes) or something nearer. The frames
// here come from the simulator's own ray caster (sim/raycast.hpp: its pixel model, noise and
// dropout; written apart from the monitor's background), so both would have to share a
// mistake for a test to pass wrongly.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>

#include "config/config.hpp"
#include "perception/background.hpp"
#include "perception/cloud_layout.hpp"
#include "scenario/cell_sim.hpp"
#include "sim/body.hpp"
#include "sim/raycast.hpp"
#include "support/test_support.hpp"

namespace cg = cobot_guard;

namespace {

struct Fixture {
  cg::CellConfig cell = cg::load_cell(cg::test::source_path("config/cells/default.yaml"));
  std::mt19937 rng{cg::test::test_seed()};

  /// Sensor i's frame of the static cell plus `extra` (people, a cart), its pose turned by
  /// `knock` (about the sensor's own axes) when given.
  cg::PointCloudSample frame(std::size_t i, const cg::sim::SceneGeometry& extra = {},
                             const Eigen::Matrix3d& knock = Eigen::Matrix3d::Identity()) {
    cg::sim::SensorModel s = cg::simulated_sensor(cell.sensors.at(i), false);
    s.X_WS.linear() = s.X_WS.linear() * knock;
    cg::sim::SceneGeometry scene = cg::simulated_scene(cell);
    scene.boxes.insert(scene.boxes.end(), extra.boxes.begin(), extra.boxes.end());
    scene.capsules = extra.capsules;
    cg::PointCloudSample c;
    cg::sim::render_depth(s, scene, rng, 0, c);
    return c;
  }
  /// The check of `c` against sensor i's background.
  cg::BackgroundCheck check(std::size_t i, const cg::PointCloudSample& c) {
    const cg::CloudLayoutCheck layout = cg::check_cloud_layout(c);
    EXPECT_TRUE(layout.ok) << layout.error;
    const cg::BackgroundModel bg = background(i);
    std::vector<std::uint16_t> tiles(bg.tile_expected.size());
    return cg::check_background(bg, c, layout.layout, tiles);
  }
  cg::BackgroundModel background(std::size_t i) { return cg::sensor_background(cell, i); }
  /// The fraction of sensor i's checked pixels that count against it.
  double mismatch(std::size_t i, const cg::PointCloudSample& c) {
    return static_cast<double>(check(i, c).mismatched) /
           static_cast<double>(background(i).expected);
  }
};

/// Every pixel of `c` (a frame of sensor `s`) at `range_m` along its ray (NaN: no return).
void set_every_range(cg::PointCloudSample& c, const cg::SensorConfig& s, double range_m) {
  const cg::sim::PixelRays rays(cg::simulated_sensor(s, false));
  for (std::uint32_t v = 0; v < c.height; ++v) {
    for (std::uint32_t u = 0; u < c.width; ++u) {
      const Eigen::Vector3f p =
          (rays.ray_S(static_cast<int>(u), static_cast<int>(v)) * range_m).cast<float>();
      std::memcpy(c.data.data() + v * c.row_step + u * c.point_step, p.data(), 12);
    }
  }
}

}  // namespace

// The cell as it stands, through the sensor's own noise (5 mm) and dropout (1 %): its
// background, within the tolerance, but for the pixels that drop out.
TEST(Background, TheStaticCellMatchesItsBackground) {
  Fixture f;
  for (std::size_t i = 0; i < f.cell.sensors.size(); ++i) {
    const cg::BackgroundModel bg = f.background(i);
    EXPECT_GT(bg.expected, bg.range_m.size() / 2) << "most pixels see the floor or the table";
    const cg::PointCloudSample c = f.frame(i);
    EXPECT_TRUE(f.check(i, c).ok) << f.check(i, c).error;
    EXPECT_LT(f.mismatch(i, c), 2.0 * f.cell.sensors[i].dropout) << f.cell.sensors[i].name;
  }
}

// Something nearer than the background is allowed: a person at the table, a cart parked in
// view (a box that is not in the cell's scene).
TEST(Background, PeopleAndAParkedCartAreNearerNotBlind) {
  Fixture f;
  cg::sim::SceneGeometry extra;
  extra.boxes.emplace_back(Eigen::Vector3d(-1.6, 0.6, 0.0), Eigen::Vector3d(-1.0, 1.2, 1.0));
  extra.capsules.push_back(
      {Eigen::Vector3d(0.9, 0.0, 0.2), Eigen::Vector3d(0.9, 0.0, 1.5), 0.2, 5});
  for (std::size_t i = 0; i < f.cell.sensors.size(); ++i) {
    const cg::PointCloudSample c = f.frame(i, extra);
    EXPECT_TRUE(f.check(i, c).ok) << f.cell.sensors[i].name << ": " << f.check(i, c).error;
  }
}

// What read as an empty cell before (scale 1.0 in `serve`): an empty cloud, no return at all,
// a covered lens (every point 5 cm away, below range_min), a blind sensor (every point 40 m
// away, beyond range_max), each a stop.
TEST(Background, EmptyCoveredBlindAndDarkCamerasAreCaught) {
  Fixture f;
  const cg::SensorConfig& s = f.cell.sensors.at(0);
  cg::PointCloudSample empty = f.frame(0);
  empty.width = empty.height = 0;
  empty.row_step = 0;
  empty.data.clear();
  EXPECT_FALSE(f.check(0, empty).ok);
  EXPECT_NE(std::string(f.check(0, empty).error).find("not organized"), std::string::npos);
  cg::PointCloudSample covered = f.frame(0), blind = f.frame(0), dark = f.frame(0);
  set_every_range(covered, s, 0.05);
  set_every_range(blind, s, 40.0);
  set_every_range(dark, s, std::nan(""));
  for (const auto* c : {&covered, &blind, &dark}) {
    EXPECT_FALSE(f.check(0, *c).ok);
    EXPECT_EQ(f.mismatch(0, *c), 1.0);
  }
}

// A camera knocked by a few degrees sees its background shifted: the pixels whose view moved
// farther count against it. Measured on both cameras of the default cell (threshold 0.05, the
// fraction of mismatched pixels in brackets for the first camera): about the image x axis
// either way 0.5 degrees passes (0.03), 1 degree is caught (0.10); about the y axis, turned so
// that the view moves farther, 0.25 degrees is caught (0.13); turned so that it moves nearer
// (steeper, towards the floor below), only the table's edges show it: 2 degrees passes (0.04),
// 3 degrees is caught (0.10). So 3 degrees is caught in every direction (docs/architecture.md).
TEST(Background, AKnockedCameraIsCaught) {
  Fixture f;
  for (std::size_t i = 0; i < f.cell.sensors.size(); ++i) {
    const double limit = f.cell.sensors[i].background_max_mismatch_fraction;
    for (const Eigen::Vector3d axis : {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()}) {
      for (const double sign : {1.0, -1.0}) {
        const auto mismatch = [&](double deg) {
          const Eigen::Matrix3d R = Eigen::AngleAxisd(sign * deg * M_PI / 180.0, axis).matrix();
          return f.mismatch(i, f.frame(i, {}, R));
        };
        const std::string where =
            f.cell.sensors[i].name + (axis.x() > 0 ? " x " : " y ") + (sign > 0 ? "+" : "-");
        EXPECT_GT(mismatch(3.0), limit) << where;  // caught in every direction
        EXPECT_LT(mismatch(0.1), limit) << where;  // no false alarm for a settling mount
        if (axis.x() > 0) {
          EXPECT_GT(mismatch(1.0), limit) << where;
        }
      }
    }
  }
}

// Review of the background check: a cover (a cloth, a bag) nearer than the background but in
// range, in front of the monitored volume, passed (its points were then cropped: the map read
// an empty cell). With range_min 0.04 m (a near-range camera), every pixel 8 cm from the lens.
TEST(Background, ACoverInRangeInFrontOfTheVolumeIsCaught) {
  Fixture f;
  f.cell.sensors.at(0).range_min_m = 0.04;
  cg::PointCloudSample covered = f.frame(0);
  set_every_range(covered, f.cell.sensors.at(0), 0.08);
  EXPECT_FALSE(f.check(0, covered).ok);
  EXPECT_EQ(f.mismatch(0, covered), 1.0);
}

// Review of issue 14: a cover 0.35 to 0.8 m in front of the lens is within range and inside
// the monitored volume, so every pixel was nearer than its background, which is allowed: the
// camera read as healthy while blind below it (on the single-camera cell the arm hit the
// walker at 0.77 m/s). More than 60 % of the view nearer is a blocked view; a person cannot
// make it: a 2.2 m person with an arm raised to the camera, at the worst place of a 0.1 m grid
// in front of it (x = 0.8), makes 0.25. A cover over half the view passes (docs/safety-case.md).
TEST(Background, ACoverInRangeIsCaughtAPersonIsNot) {
  Fixture f;
  for (const double range : {0.4, 0.8, 1.5}) {
    cg::PointCloudSample covered = f.frame(0);
    set_every_range(covered, f.cell.sensors.at(0), range);
    const cg::BackgroundCheck c = f.check(0, covered);
    EXPECT_FALSE(c.ok) << range;
    EXPECT_NE(std::string(c.error).find("nearer than its reference background"), std::string::npos)
        << c.error;
  }
  cg::sim::BodyPose pose;
  pose.height_m = 2.2;
  pose.xy_m = Eigen::Vector2d(0.8, 0.0);
  pose.reach_target_W = Eigen::Vector3d(0.9, 0.0, 2.6);
  const cg::sim::Body body = cg::sim::body_capsules(pose);
  cg::sim::SceneGeometry person;
  person.capsules.assign(body.begin(), body.end());
  const cg::PointCloudSample tall = f.frame(0, person);
  EXPECT_TRUE(f.check(0, tall).ok) << f.check(0, tall).error;
  // Half the view covered at 0.4 m (the rows below the middle): passes, the known gap.
  cg::PointCloudSample half = f.frame(0);
  const cg::sim::PixelRays rays(cg::simulated_sensor(f.cell.sensors.at(0), false));
  for (std::uint32_t v = half.height / 2; v < half.height; ++v) {
    for (std::uint32_t u = 0; u < half.width; ++u) {
      const Eigen::Vector3f p =
          (rays.ray_S(static_cast<int>(u), static_cast<int>(v)) * 0.4).cast<float>();
      std::memcpy(half.data.data() + v * half.row_step + u * half.point_step, p.data(), 12);
    }
  }
  EXPECT_TRUE(f.check(0, half).ok) << "half a cover is now caught: update docs/safety-case.md";
}

// Review: one budget for the whole frame hid a person-sized region with no returns (a person in
// IR-absorbing clothes beside the table: 516 pixels, 3.2 % of the frame). A 24 x 24 block of
// pixels without a return, 3.5 % of the frame, is caught by its tiles.
TEST(Background, ABlindRegionThePersonsSizeIsCaught) {
  Fixture f;
  cg::PointCloudSample c = f.frame(0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float none[3] = {nan, nan, nan};
  for (std::uint32_t v = 60; v < 84; ++v) {
    for (std::uint32_t u = 60; u < 84; ++u)
      std::memcpy(c.data.data() + v * c.row_step + u * c.point_step, none, 12);
  }
  EXPECT_LT(f.mismatch(0, c), f.cell.sensors[0].background_max_mismatch_fraction);
  const cg::BackgroundCheck check = f.check(0, c);
  EXPECT_FALSE(check.ok);
  EXPECT_NE(std::string(check.error).find("a region of its view"), std::string::npos)
      << check.error;
}

// Second review: the tiles lie on a fixed grid, and a 10 x 10 pixel region without returns
// centred on one of its corners (0.28 m at 3 m) put 25 pixels in each of four tiles: under half
// of each, it passed. A second grid shifted by half a tile has that corner at a tile's centre.
TEST(Background, ABlindRegionAcrossTileCornersIsCaught) {
  Fixture f;
  cg::PointCloudSample c = f.frame(0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float none[3] = {nan, nan, nan};
  for (std::uint32_t v = 59; v < 69; ++v) {  // the corner of tiles at (64, 64), 5 pixels round
    for (std::uint32_t u = 59; u < 69; ++u)
      std::memcpy(c.data.data() + v * c.row_step + u * c.point_step, none, 12);
  }
  const cg::BackgroundCheck check = f.check(0, c);
  EXPECT_FALSE(check.ok) << check.mismatched;
  EXPECT_NE(std::string(check.error).find("a region of its view"), std::string::npos)
      << check.error;
}

// Review: ranges alone pass any image whose points leave their rays: a mirrored image (rows
// reversed: the floor and table are symmetric, a person at y = +1 would be placed at y = -1)
// and a camera whose real field of view is 90 % of the configured one.
TEST(Background, PointsOffTheirRaysAreCaught) {
  Fixture f;
  const cg::PointCloudSample c = f.frame(0);
  cg::PointCloudSample mirrored = c;
  for (std::uint32_t v = 0; v < c.height; ++v) {
    std::memcpy(mirrored.data.data() + v * c.row_step,
                c.data.data() + (c.height - 1 - v) * c.row_step, c.row_step);
  }
  EXPECT_FALSE(f.check(0, mirrored).ok);
  cg::sim::SensorModel narrow = cg::simulated_sensor(f.cell.sensors.at(0), false);
  narrow.fov_horizontal_deg *= 0.9;
  narrow.fov_vertical_deg *= 0.9;
  cg::PointCloudSample n;
  cg::sim::render_depth(narrow, cg::simulated_scene(f.cell), f.rng, 0, n);
  EXPECT_FALSE(f.check(0, n).ok);
}

namespace {

/// `n` frames of sensor i of the fixture's cell plus `extra`, the sensor's noise and dropout.
std::vector<cg::PointCloudSample> frames_of(Fixture& f, std::size_t i, int n,
                                            const cg::sim::SceneGeometry& extra = {}) {
  std::vector<cg::PointCloudSample> out;
  for (int k = 0; k < n; ++k)
    out.push_back(f.frame(i, extra));
  return out;
}

/// An L of walls 2.5 m high behind the cell (x = -2.3 and y = -2.3), which the cell's geometry
/// does not hold: fixtures a taught background learns.
cg::sim::SceneGeometry walls() {
  cg::sim::SceneGeometry g;
  g.boxes.emplace_back(Eigen::Vector3d(-2.4, -2.5, 0.0), Eigen::Vector3d(-2.3, 2.5, 2.5));
  g.boxes.emplace_back(Eigen::Vector3d(-2.5, -2.4, 0.0), Eigen::Vector3d(2.5, -2.3, 2.5));
  return g;
}

}  // namespace

// Taught from the simulator's frames of the cell as the geometry has it, the background is the
// computed one: within 3 sigma of the median of 15 noisy ranges (sigma / sqrt(15 x 2 / pi)
// for a median) at every pixel both have; a pixel the frames never show is none.
TEST(Background, ATaughtBackgroundOfTheCellAsModelledIsTheComputedOne) {
  Fixture f;
  const cg::BackgroundModel computed = f.background(0);
  const cg::TaughtBackground t = cg::teach_background(computed, frames_of(f, 0, 15));
  ASSERT_TRUE(t.ok) << t.error;
  const double sigma = f.cell.sensors[0].range_noise_m / std::sqrt(15.0 * 2.0 / M_PI);
  std::size_t both = 0, near = 0;
  for (std::size_t i = 0; i < computed.range_m.size(); ++i) {
    if (std::isnan(computed.range_m[i]) || std::isnan(t.range_m[i]))
      continue;
    ++both;
    near += std::abs(t.range_m[i] - computed.range_m[i]) <= 3.0 * sigma;
  }
  EXPECT_GE(both, computed.expected * 99 / 100);
  EXPECT_GE(near, both * 99 / 100) << "3 sigma: 99.7 % expected";
  EXPECT_EQ(t.farther_than_cell, computed.expected - both);
  const cg::BackgroundModel from =
      cg::background_from_ranges(computed.sensor, computed.range_m, computed.params);
  EXPECT_EQ(from.expected, computed.expected);
  EXPECT_EQ(from.tile_expected, computed.tile_expected);
}

// What teaching buys: walls the cell does not model. Turned about the vertical (a yaw), the
// camera sees the flat floor unchanged and only the table's edges move: the computed
// background misses 1 degree; the walls it was taught with move in its view and 1 degree is
// caught. A camera taught while turned from where the cell puts it sees the floor farther:
// refused. (The shifts the computed background catches are measured here too, as documented.)
TEST(Background, ATaughtWallCatchesAYawTheFloorCannot) {
  Fixture f;
  const cg::sim::SceneGeometry extra = walls();
  const cg::BackgroundModel computed = f.background(0);
  const cg::TaughtBackground t = cg::teach_background(computed, frames_of(f, 0, 15, extra));
  ASSERT_TRUE(t.ok) << t.error;
  EXPECT_GT(t.nearer_than_cell, computed.expected / 20) << "the walls hide floor";
  f.cell.sensors[0].background_taught_file = "taught.pcd";
  f.cell.sensors[0].background_taught_range_m = t.range_m;
  const cg::BackgroundModel taught = f.background(0);
  const Eigen::Matrix3d R = f.cell.sensors[0].X_WS.linear();
  // Turned about the vertical through the camera: the computed background catches 2 degrees
  // (the table's edges fill a tile), not 1; the taught walls catch 1.
  for (const double yaw_deg : {1.0, 2.0}) {
    const Eigen::Matrix3d yaw =
        R.transpose() *
        Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R;
    const cg::PointCloudSample c = f.frame(0, extra, yaw);
    const cg::CloudLayout layout = cg::check_cloud_layout(c).layout;
    std::vector<std::uint16_t> tiles(computed.tile_expected.size());
    const cg::BackgroundCheck plain = cg::check_background(computed, c, layout, tiles);
    EXPECT_EQ(plain.ok, yaw_deg < 1.5) << yaw_deg << " deg: " << plain.mismatched << " of "
                                       << computed.expected << " " << plain.error;
    const cg::BackgroundCheck caught = cg::check_background(taught, c, layout, tiles);
    EXPECT_FALSE(caught.ok) << yaw_deg << " deg: " << caught.mismatched << " of "
                            << taught.expected;
  }
  // Shifted (docs/architecture.md): the computed background catches 0.2 m towards the robot
  // (not 0.1), 0.1 m sideways (not 0.05), 0.05 m up.
  struct Shift {
    Eigen::Vector3d by;
    bool caught;
  };
  for (const Shift& s :
       {Shift{{-0.1, 0, 0}, false}, Shift{{-0.2, 0, 0}, true}, Shift{{0, 0.05, 0}, false},
        Shift{{0, 0.1, 0}, true}, Shift{{0, 0, 0.05}, true}}) {
    cg::sim::SensorModel sm = cg::simulated_sensor(f.cell.sensors.at(0), false);
    sm.X_WS.translation() += s.by;
    cg::sim::SceneGeometry scene = cg::simulated_scene(f.cell);
    cg::PointCloudSample c;
    cg::sim::render_depth(sm, scene, f.rng, 0, c);
    std::vector<std::uint16_t> tiles(computed.tile_expected.size());
    const cg::BackgroundCheck r =
        cg::check_background(computed, c, cg::check_cloud_layout(c).layout, tiles);
    EXPECT_EQ(!r.ok, s.caught) << s.by.transpose() << ": " << r.mismatched;
  }
  // The still view, through fresh noise, is its taught background.
  const cg::PointCloudSample still = f.frame(0, extra);
  std::vector<std::uint16_t> tiles(taught.tile_expected.size());
  EXPECT_TRUE(cg::check_background(taught, still, cg::check_cloud_layout(still).layout, tiles).ok);
  // Taught while tilted 10 degrees: the floor farther than the cell puts it.
  std::vector<cg::PointCloudSample> tilted;
  for (int k = 0; k < 15; ++k)
    tilted.push_back(f.frame(
        0, extra, Eigen::AngleAxisd(10.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()).matrix()));
  const cg::TaughtBackground refused = cg::teach_background(computed, tilted);
  EXPECT_FALSE(refused.ok);
  EXPECT_NE(refused.error.find("not where the cell's pose puts it"), std::string::npos)
      << refused.error;
  // Taught while covered 0.5 m in front of the lens (third review: accepted, the cover then
  // was the background and every covered frame passed): more than 60 % nearer, refused.
  std::vector<cg::PointCloudSample> covered;
  for (int k = 0; k < 15; ++k) {
    cg::PointCloudSample c = f.frame(0);
    set_every_range(c, f.cell.sensors.at(0), 0.5);
    covered.push_back(c);
  }
  const cg::TaughtBackground cover = cg::teach_background(computed, covered);
  EXPECT_FALSE(cover.ok);
  EXPECT_EQ(cover.nearer_than_cell, computed.expected);
  std::vector<float> near(computed.range_m.size(),
                          static_cast<float>(f.cell.sensors[0].range_min_m + 0.01));
  EXPECT_FALSE(cg::taught_agrees_with_cell(computed, near)) << "a file of a covered view";
}

// The file: a PCD (v0.7, binary, x y z) read back to the ranges written; each bad header line,
// a short body and a point at infinity named with the file and what is wrong.
TEST(Background, TheTaughtFileReadsBackAndBadFilesAreNamed) {
  Fixture f;
  const cg::BackgroundModel computed = f.background(0);
  const int w = computed.sensor.width_px, h = computed.sensor.height_px;
  const std::string file = cg::test::write_temp("taught.pcd", "").string();
  cg::write_background_pcd(file, w, h, computed.range_m, computed.ray_S);
  const std::vector<float> back = cg::read_background_pcd(file, w, h);
  ASSERT_EQ(back.size(), computed.range_m.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    if (std::isnan(computed.range_m[i]))
      EXPECT_TRUE(std::isnan(back[i])) << i;
    else
      EXPECT_NEAR(back[i], computed.range_m[i], 1e-5 * computed.range_m[i]) << i;
  }
  const auto error_of = [&](const std::string& text) {
    const std::string bad = cg::test::write_temp("bad.pcd", text).string();
    try {
      (void)cg::read_background_pcd(bad, w, h);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::ifstream in(file, std::ios::binary);
  const std::string good((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  EXPECT_NE(error_of(with("WIDTH 160", "WIDTH 320")).find(":7: WIDTH is '320', expected '160'"),
            std::string::npos)
      << error_of(with("WIDTH 160", "WIDTH 320"));
  EXPECT_NE(error_of(with("DATA binary", "DATA ascii")).find("DATA is 'ascii'"), std::string::npos);
  EXPECT_NE(error_of(with("FIELDS x y z", "FIELDS x y z rgb")).find("FIELDS is 'x y z rgb'"),
            std::string::npos);
  EXPECT_NE(error_of(good.substr(0, good.size() - 12)).find("shorter than 19200 points"),
            std::string::npos);
  EXPECT_NE(error_of("VERSION 0.7\n").find("ends in its header (FIELDS missing)"),
            std::string::npos);
  std::string inf = good;
  const float big = std::numeric_limits<float>::infinity();
  std::memcpy(inf.data() + inf.size() - 12, &big, 4);
  EXPECT_NE(error_of(inf).find("point 19199 is infinite"), std::string::npos);
}
