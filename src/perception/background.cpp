#include "perception/background.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

namespace cobot_guard {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Distance along the unit ray o + t d (t > 0) to the box [lo, hi], or +inf: the slab method,
/// written here apart from the simulator's own (the monitor and the simulated camera must not
/// share a mistake).
double ray_to_box(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo,
                  const Eigen::Vector3d& hi) noexcept {
  double t_near = 0.0, t_far = kInf;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < lo[a] || o[a] > hi[a])
        return kInf;
      continue;
    }
    double t1 = (lo[a] - o[a]) / d[a], t2 = (hi[a] - o[a]) / d[a];
    if (t1 > t2)
      std::swap(t1, t2);
    t_near = std::max(t_near, t1);
    t_far = std::min(t_far, t2);
    if (t_near > t_far)
      return kInf;
  }
  return t_near > 0.0 ? t_near : kInf;  // from inside a box: no background there
}

}  // namespace

/// Entry distance of the ray o + t d (t >= 0) into the box [lo, hi], or +inf.
double ray_into_box(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo,
                    const Eigen::Vector3d& hi) noexcept {
  const bool inside = (o.array() >= lo.array()).all() && (o.array() <= hi.array()).all();
  return inside ? 0.0 : ray_to_box(o, d, lo, hi);
}

std::size_t tile_of(const BackgroundSensor& s, int u, int v) noexcept {
  const int tiles_u = (s.width_px + kTilePx - 1) / kTilePx;
  return static_cast<std::size_t>((v / kTilePx) * tiles_u + u / kTilePx);
}

BackgroundModel make_background(const BackgroundSensor& sensor, const BackgroundScene& scene,
                                const BackgroundParams& params) {
  BackgroundModel m;
  m.sensor = sensor;
  m.params = params;
  const int w = std::max(0, sensor.width_px), h = std::max(0, sensor.height_px);
  const auto pixels = static_cast<std::size_t>(w * h);
  m.range_m.assign(pixels, std::numeric_limits<float>::quiet_NaN());
  m.ray_S.assign(pixels, Eigen::Vector3f::UnitZ());
  m.volume_in_m.assign(pixels, std::numeric_limits<float>::infinity());
  m.tile_expected.assign(
      static_cast<std::size_t>(((w + kTilePx - 1) / kTilePx) * ((h + kTilePx - 1) / kTilePx)), 0);
  const double tx = std::tan(0.5 * sensor.fov_horizontal_deg * M_PI / 180.0);
  const double ty = std::tan(0.5 * sensor.fov_vertical_deg * M_PI / 180.0);
  const double pixel_rad = std::max(sensor.fov_horizontal_deg / std::max(w, 1),
                                    sensor.fov_vertical_deg / std::max(h, 1)) *
                           M_PI / 180.0;
  m.ray_cos_min = std::cos(kRayTolerancePx * pixel_rad);
  const Eigen::Vector3d o = sensor.X_WS.translation();
  const Eigen::Matrix3d R = sensor.X_WS.linear();
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v * w + u);
      const Eigen::Vector3d d_S =
          Eigen::Vector3d(tx * (2.0 * (u + 0.5) / w - 1.0), ty * (2.0 * (v + 0.5) / h - 1.0), 1.0)
              .normalized();
      m.ray_S[i] = d_S.cast<float>();
      const Eigen::Vector3d d = R * d_S;
      m.volume_in_m[i] =
          static_cast<float>(ray_into_box(o, d, sensor.volume_min_W, sensor.volume_max_W));
      double t = d.z() < 0.0 ? (scene.floor_z_m - o.z()) / d.z() : kInf;
      for (const Eigen::AlignedBox3d& b : scene.boxes)
        t = std::min(t, ray_to_box(o, d, b.min(), b.max()));
      if (t >= sensor.range_min_m && t <= sensor.range_max_m) {
        m.range_m[i] = static_cast<float>(t);
        ++m.expected;
        ++m.tile_expected[tile_of(sensor, u, v)];
      }
    }
  }
  return m;
}

BackgroundCheck check_background(const BackgroundModel& model, const PointCloudSample& cloud,
                                 const CloudLayout& layout,
                                 std::vector<std::uint16_t>& tile_mismatched) noexcept {
  BackgroundCheck c;
  const BackgroundSensor& s = model.sensor;
  if (cloud.width != static_cast<std::uint32_t>(s.width_px) ||
      cloud.height != static_cast<std::uint32_t>(s.height_px) ||
      tile_mismatched.size() != model.tile_expected.size()) {
    c.error =
        "not organized at the sensor's resolution_px (an empty cloud among them): its "
        "background cannot be checked";
    return c;
  }
  std::fill(tile_mismatched.begin(), tile_mismatched.end(), std::uint16_t{0});
  const bool swap = cloud.is_bigendian != (std::endian::native == std::endian::big);
  const double tol = model.params.tolerance_m;
  for (std::uint32_t row = 0; row < cloud.height; ++row) {
    const std::uint8_t* p = cloud.data.data() + std::size_t{row} * cloud.row_step;
    for (std::uint32_t col = 0; col < cloud.width; ++col, p += cloud.point_step) {
      const std::size_t i = std::size_t{row} * cloud.width + col;
      const float bg = model.range_m[i];
      const double x = read_float32(p + layout.x_offset, swap);
      const double y = read_float32(p + layout.y_offset, swap);
      const double z = read_float32(p + layout.z_offset, swap);
      const double r = std::sqrt(x * x + y * y + z * z);
      const bool valid = r >= s.range_min_m && r <= s.range_max_m;  // NaN: false
      // A return off its pixel's ray: the image is not what the sensor's model says.
      const Eigen::Vector3f& ray = model.ray_S[i];
      const bool on_ray =
          !valid || (x * ray.x() + y * ray.y() + z * ray.z()) >= model.ray_cos_min * r;
      bool against = !on_ray;
      if (!std::isnan(bg)) {
        // Nearer than its background but short of the monitored volume, which lies between:
        // a cover the map would crop (it judges only the volume) hides space it judges.
        const bool hides_volume = valid && r < model.volume_in_m[i] && model.volume_in_m[i] < bg;
        against = against || !valid || r > bg + tol || hides_volume;
      }
      if (against) {
        ++c.mismatched;
        ++tile_mismatched[tile_of(s, static_cast<int>(col), static_cast<int>(row))];
      }
    }
  }
  if (static_cast<double>(c.mismatched) >
      model.params.max_mismatch_fraction * static_cast<double>(model.expected)) {
    c.error =
        "its view does not show its reference background (farther, no return, covered "
        "in front of the monitored volume or off its rays, beyond "
        "background.max_mismatch_fraction of its pixels): blind, covered or moved";
    return c;
  }
  for (std::size_t t = 0; t < tile_mismatched.size(); ++t) {
    const std::uint16_t e = model.tile_expected[t];
    if (e >= kTilePx * kTilePx / 2 &&
        static_cast<double>(tile_mismatched[t]) > kTileMaxFraction * static_cast<double>(e)) {
      c.error =
          "a region of its view does not show its reference background (more than half "
          "of an 8 x 8 pixel tile): part of it blind or covered";
      return c;
    }
  }
  c.ok = true;
  return c;
}

}  // namespace cobot_guard
