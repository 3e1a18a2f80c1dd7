#pragma once
/// The simulated depth sensor: ray casting of capsules (people, robot), boxes and the floor
/// into an organized PointCloud2 in the sensor's optical frame (z forward, x right, y down),
/// with range noise, dropout and body-region labels. Pure given its random generator.

#include <Eigen/Geometry>
#include <random>
#include <span>
#include <vector>

#include "core/types.hpp"
#include "sim/body.hpp"

namespace cobot_guard::sim {

/// Distance along the unit ray o + t d to the first hit with a capsule, or +inf.
[[nodiscard]] double ray_capsule(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                 const LabeledCapsule& c) noexcept;
/// The same for an axis-aligned box [lo, hi] (slab method), or +inf.
[[nodiscard]] double ray_box(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                             const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) noexcept;

struct SensorModel {
  std::string name;  ///< becomes the cloud's frame_id
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  int width_px = 0, height_px = 0;
  double fov_horizontal_deg = 0.0, fov_vertical_deg = 0.0;
  double range_min_m = 0.0, range_max_m = 0.0;
  double range_noise_m = 0.0;  ///< standard deviation along the ray
  double dropout = 0.0;        ///< probability of no return per pixel
  bool labels = false;         ///< add the uint8 `label` field
};

/// What the sensor sees. Capsules with region 0 are the robot (no label).
struct SceneGeometry {
  double floor_z_m = 0.0;
  std::vector<Eigen::AlignedBox3d> boxes;
  std::vector<LabeledCapsule> capsules;
};

/// The sensor's pixel rays: a pinhole of its field of view, through each pixel's centre.
struct PixelRays {
  explicit PixelRays(const SensorModel& sensor) noexcept;
  /// The unit ray of pixel (u, v) in the optical frame.
  [[nodiscard]] Eigen::Vector3d ray_S(int u, int v) const noexcept {
    return Eigen::Vector3d(tx * (2.0 * (u + 0.5) / w - 1.0), ty * (2.0 * (v + 0.5) / h - 1.0), 1.0)
        .normalized();
  }
  double tx = 0.0, ty = 0.0;  ///< tan of the half fields of view
  int w = 0, h = 0;
};

/// Renders one organized cloud (x, y, z float32 and, with labels, a uint8 label; NaN where a
/// ray has no return) into `out`, reusing its buffers. With `hit_capsule`, also which capsule of
/// `scene.capsules` each pixel's return lies on (row-major, v * width + u; -1 for a floor or box
/// return and for no return): the ground truth of what the camera saw.
void render_depth(const SensorModel& sensor, const SceneGeometry& scene, std::mt19937& rng,
                  std::int64_t stamp_ns, PointCloudSample& out,
                  std::vector<int>* hit_capsule = nullptr);

}  // namespace cobot_guard::sim
