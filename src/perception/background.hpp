#pragma once
/// Reference background per depth sensor (issue 14; "reference contour monitoring" of safety
/// laser scanners): what the sensor must see of the static cell (floor, boxes) pixel by pixel,
/// computed once from the cell geometry, and the check of every frame against it.
///
/// A sensor's cloud is organized at its resolution (width x height pixels, row-major), pixel
/// (u, v) on the ray ((2 (u + 0.5) / w - 1) tan(fov_h / 2), (2 (v + 0.5) / h - 1) tan(fov_v / 2),
/// 1) of the optical frame (z forward, x right, y down). A pixel whose ray meets the static scene
/// within the sensor's range at r_bg must see something at r <= r_bg + tolerance (its
/// background, or something nearer: a person, the robot, a parked cart); a return farther than
/// that, none at all, or one outside [range_min, range_max] (a covered lens, a hole, a camera
/// turned away) counts against the sensor. Beyond `max_mismatch_fraction` of the pixels that
/// must see their background, the sensor is unhealthy. A cloud not organized at the sensor's
/// resolution (an empty one among them) cannot be checked: unhealthy. Pure; buffers built once.

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "core/types.hpp"
#include "perception/cloud_layout.hpp"

namespace cobot_guard {

/// The sensor and the static scene the background is computed from (cell frame W).
struct BackgroundSensor {
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  int width_px = 0, height_px = 0;
  double fov_horizontal_deg = 0.0, fov_vertical_deg = 0.0;
  double range_min_m = 0.0, range_max_m = 0.0;
  /// The monitored volume (cell frame): a return nearer than the background but outside it,
  /// with the volume between it and the background, hides space the map judges.
  Eigen::Vector3d volume_min_W = Eigen::Vector3d::Zero(), volume_max_W = Eigen::Vector3d::Zero();
};

/// Side of the square tiles of pixels judged on their own [px]: more than kTileMaxFraction of a
/// tile's pixels that must see their background not seeing it (a person who returns nothing,
/// tape on part of the lens) is a blind region however small the frame's share.
inline constexpr int kTilePx = 8;
inline constexpr double kTileMaxFraction = 0.5;
/// A return's direction may differ from its pixel's ray by this many pixels' angle (a point
/// off its ray: a mirrored, rotated or transposed image, another field of view).
inline constexpr double kRayTolerancePx = 1.5;

struct BackgroundScene {
  double floor_z_m = 0.0;
  std::vector<Eigen::AlignedBox3d> boxes;
};

struct BackgroundParams {
  double tolerance_m = 0.0;            ///< a return up to this beyond its background is it
  double max_mismatch_fraction = 0.0;  ///< of the pixels that must see their background
};

/// The expected range per pixel (row-major), NaN where the static scene lies beyond the range
/// (nothing must be seen there).
struct BackgroundModel {
  BackgroundSensor sensor;
  BackgroundParams params;
  std::vector<float> range_m;
  std::vector<Eigen::Vector3f> ray_S;  ///< each pixel's unit ray
  /// Where each pixel's ray enters the monitored volume (+inf: never) [m].
  std::vector<float> volume_in_m;
  std::vector<std::uint16_t> tile_expected;  ///< pixels that must see their background, per tile
  double ray_cos_min = 1.0;                  ///< cos of kRayTolerancePx pixels' angle
  std::size_t expected = 0;                  ///< pixels that must see their background
};

/// Casts every pixel's ray against the floor and the boxes.
[[nodiscard]] BackgroundModel make_background(const BackgroundSensor& sensor,
                                              const BackgroundScene& scene,
                                              const BackgroundParams& params);

struct BackgroundCheck {
  bool ok = false;
  /// Pixels that count against the sensor: farther than their background, without a return
  /// in range, nearer but outside the monitored volume in front of it, or off their ray.
  std::size_t mismatched = 0;
  const char* error = "";
};

/// Checks one cloud (already accepted by check_cloud_layout) against the background.
/// `tile_mismatched`: scratch of model.tile_expected's size (the check allocates nothing).
[[nodiscard]] BackgroundCheck check_background(
    const BackgroundModel& model, const PointCloudSample& cloud, const CloudLayout& layout,
    std::vector<std::uint16_t>& tile_mismatched) noexcept;

}  // namespace cobot_guard
