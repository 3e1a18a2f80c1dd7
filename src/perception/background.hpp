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
#include <span>
#include <vector>

#include <string>
#include <vector>

#include "core/types.hpp"
#include "perception/cloud_layout.hpp"

namespace cobot_guard {

/// Where the ray o + t d (t >= 0) runs through the box [lo, hi]: the slab method, written here
/// apart from the simulator's own (the monitor and the simulated camera must not share a
/// mistake). False when it misses.
[[nodiscard]] bool ray_box_span(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double& t_in,
                                double& t_out) noexcept;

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
/// tape on part of the lens) is a blind region however small the frame's share. Two grids of
/// tiles: one aligned with the image, one shifted by half a tile both ways (a region centred on
/// a corner of one lies in a tile of the other); BackgroundModel::tile_expected holds both.
inline constexpr int kTilePx = 8;
inline constexpr double kTileMaxFraction = 0.5;
/// More than this fraction of the pixels that must see their background seeing something
/// nearer is a blocked view (a cover in range in front of the lens: every pixel nearer, which a
/// person cannot make): a 2.2 m person reaching up right in front of a camera of the default
/// cell makes 0.25 (Background.ACoverInRangeIsCaughtAPersonIsNot).
inline constexpr double kMaxNearerFraction = 0.6;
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

/// The same model with the expected range of each pixel given (row-major, NaN: nothing must be
/// seen there), as taught from recorded frames (teach_background).
[[nodiscard]] BackgroundModel background_from_ranges(const BackgroundSensor& sensor,
                                                     std::vector<float> range_m,
                                                     const BackgroundParams& params);

/// A background taught from recorded frames of the static cell (`cobot-guard
/// teach-background`): per pixel the median range of its returns in range, over the frames
/// where at least half of them have one; otherwise nothing (NaN).
struct TaughtBackground {
  bool ok = false;
  std::string error;           ///< why it was refused
  std::vector<float> range_m;  ///< row-major
  std::size_t taught = 0;      ///< pixels with a background
  /// Pixels the cell's geometry expects that the frames show farther than it (beyond the
  /// tolerance) or without a return: nothing can be farther than the floor and the boxes, so
  /// beyond max_mismatch_fraction of them the camera is not where the cell says (refused).
  std::size_t farther_than_cell = 0;
  std::size_t nearer_than_cell = 0;  ///< fixtures, walls: what teaching adds
};
/// Teaches from `frames` (each accepted by check_cloud_layout, with its layout), checking the
/// result against `computed` (the cell's own background of that sensor).
[[nodiscard]] TaughtBackground teach_background(const BackgroundModel& computed,
                                                const std::vector<PointCloudSample>& frames);

/// Pixels where `computed` (the cell's floor and boxes) must be seen that `range_m` has
/// farther than it (beyond the tolerance) or without anything: nothing can be farther than the
/// floor and the boxes.
[[nodiscard]] std::size_t farther_than_cell(const BackgroundModel& computed,
                                            const std::vector<float>& range_m);
/// ... and those it has nearer than it (beyond the tolerance): walls, fixtures, or a cover.
[[nodiscard]] std::size_t nearer_than_cell(const BackgroundModel& computed,
                                           const std::vector<float>& range_m);
/// Whether the farther ones are within computed.params.max_mismatch_fraction of its expected
/// pixels and the nearer ones within kMaxNearerFraction: a taught background may add fixtures
/// and walls, never remove the cell's own geometry, nor hide most of it (a background taught
/// while covered would pass every covered frame; review of issue 14).
[[nodiscard]] bool taught_agrees_with_cell(const BackgroundModel& computed,
                                           const std::vector<float>& range_m);

/// A taught background as a PCD file (v0.7, binary, organized width x height, x y z float32 in
/// the sensor's optical frame, NaN where nothing must be seen): readable by PCL's tools.
/// `range_m` and `ray_S` as in BackgroundModel. Throws std::runtime_error naming the file.
void write_background_pcd(const std::string& file, int width_px, int height_px,
                          const std::vector<float>& range_m,
                          const std::vector<Eigen::Vector3f>& ray_S);
/// Reads one written by write_background_pcd (or any PCD of that exact layout) as ranges per
/// pixel; throws std::runtime_error naming the file, the line and what is wrong.
[[nodiscard]] std::vector<float> read_background_pcd(const std::string& file, int width_px,
                                                     int height_px);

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

/// The depth (optical z) of each pixel of an organized cloud at the camera's resolution: NaN
/// where the return is not finite, outside [range_min, range_max], or off its pixel's ray
/// (model.ray_cos_min). False (and all NaN) when the cloud is not organized at that
/// resolution. `out_z` has width x height entries.
bool depth_image(const BackgroundModel& model, const PointCloudSample& cloud,
                 const CloudLayout& layout, std::span<float> out_z) noexcept;

}  // namespace cobot_guard
