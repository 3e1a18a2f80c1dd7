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

float read_float(const std::uint8_t* p, bool swap) noexcept {
  std::uint32_t u;
  std::memcpy(&u, p, 4);
  if (swap)
    u = __builtin_bswap32(u);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

}  // namespace

BackgroundModel make_background(const BackgroundSensor& sensor, const BackgroundScene& scene,
                                const BackgroundParams& params) {
  BackgroundModel m;
  m.sensor = sensor;
  m.params = params;
  const int w = sensor.width_px, h = sensor.height_px;
  m.range_m.assign(static_cast<std::size_t>(std::max(0, w) * std::max(0, h)),
                   std::numeric_limits<float>::quiet_NaN());
  const double tx = std::tan(0.5 * sensor.fov_horizontal_deg * M_PI / 180.0);
  const double ty = std::tan(0.5 * sensor.fov_vertical_deg * M_PI / 180.0);
  const Eigen::Vector3d o = sensor.X_WS.translation();
  const Eigen::Matrix3d R = sensor.X_WS.linear();
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3d d_S(tx * (2.0 * (u + 0.5) / w - 1.0), ty * (2.0 * (v + 0.5) / h - 1.0),
                                1.0);
      const Eigen::Vector3d d = R * d_S.normalized();
      double t = d.z() < 0.0 ? (scene.floor_z_m - o.z()) / d.z() : kInf;
      for (const Eigen::AlignedBox3d& b : scene.boxes)
        t = std::min(t, ray_to_box(o, d, b.min(), b.max()));
      if (t >= sensor.range_min_m && t <= sensor.range_max_m) {
        m.range_m[static_cast<std::size_t>(v * w + u)] = static_cast<float>(t);
        ++m.expected;
      }
    }
  }
  return m;
}

BackgroundCheck check_background(const BackgroundModel& model, const PointCloudSample& cloud,
                                 const CloudLayout& layout) noexcept {
  BackgroundCheck c;
  const BackgroundSensor& s = model.sensor;
  if (cloud.width != static_cast<std::uint32_t>(s.width_px) ||
      cloud.height != static_cast<std::uint32_t>(s.height_px)) {
    c.error =
        "not organized at the sensor's resolution_px (an empty cloud among them): its "
        "background cannot be checked";
    return c;
  }
  const bool swap = cloud.is_bigendian != (std::endian::native == std::endian::big);
  const double tol = model.params.tolerance_m;
  for (std::uint32_t row = 0; row < cloud.height; ++row) {
    const std::uint8_t* p = cloud.data.data() + std::size_t{row} * cloud.row_step;
    for (std::uint32_t col = 0; col < cloud.width; ++col, p += cloud.point_step) {
      const float bg = model.range_m[std::size_t{row} * cloud.width + col];
      if (std::isnan(bg))
        continue;  // nothing of the static cell within range: any return is nearer
      const double x = read_float(p + layout.x_offset, swap);
      const double y = read_float(p + layout.y_offset, swap);
      const double z = read_float(p + layout.z_offset, swap);
      const double r = std::sqrt(x * x + y * y + z * z);
      // NaN (no return) fails every comparison: it counts against the sensor.
      const bool seen = r >= s.range_min_m && r <= s.range_max_m && r <= bg + tol;
      if (!seen)
        ++c.mismatched;
    }
  }
  if (static_cast<double>(c.mismatched) >
      model.params.max_mismatch_fraction * static_cast<double>(model.expected)) {
    c.error =
        "its view does not show its reference background (farther, or no return, beyond "
        "background.max_mismatch_fraction of its pixels): blind, covered or moved";
    return c;
  }
  c.ok = true;
  return c;
}

}  // namespace cobot_guard
