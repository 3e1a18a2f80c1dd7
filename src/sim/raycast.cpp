#include "sim/raycast.hpp"

#include <array>
#include <cmath>
#include <cstring>
#include <limits>

namespace cobot_guard::sim {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

// Capsule = cylinder body + two end spheres (closed form, after Inigo Quilez).
double ray_capsule(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                   const LabeledCapsule& c) noexcept {
  const Eigen::Vector3d ba = c.b - c.a;
  const Eigen::Vector3d oa = o - c.a;
  const double baba = ba.dot(ba), bard = ba.dot(d), baoa = ba.dot(oa);
  const double rdoa = d.dot(oa), oaoa = oa.dot(oa), r2 = c.radius_m * c.radius_m;
  const double a = baba - bard * bard;
  double best = kInf;
  if (a > 1e-12 * std::max(1.0, baba)) {
    const double b = baba * rdoa - baoa * bard;
    const double cc = baba * oaoa - baoa * baoa - r2 * baba;
    const double h = b * b - a * cc;
    if (h < 0.0)
      return kInf;  // misses the infinite cylinder, so the capsule too
    const double t = (-b - std::sqrt(h)) / a;
    const double y = baoa + t * bard;
    if (t > 0.0 && y > 0.0 && y < baba)
      return t;
  }
  // End spheres.
  for (const Eigen::Vector3d* centre : {&c.a, &c.b}) {
    const Eigen::Vector3d oc = o - *centre;
    const double b = d.dot(oc);
    const double h = b * b - (oc.dot(oc) - r2);
    if (h >= 0.0) {
      const double t = -b - std::sqrt(h);
      if (t > 0.0 && t < best)
        best = t;
    }
  }
  return best;
}

double ray_box(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo,
               const Eigen::Vector3d& hi) noexcept {
  double t0 = 0.0, t1 = kInf;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-15) {
      if (o[i] < lo[i] || o[i] > hi[i])
        return kInf;
      continue;
    }
    double ta = (lo[i] - o[i]) / d[i], tb = (hi[i] - o[i]) / d[i];
    if (ta > tb)
      std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1)
      return kInf;
  }
  return t0 > 0.0 ? t0 : kInf;
}

PixelRays::PixelRays(const SensorModel& sensor) noexcept
    : tx(std::tan(0.5 * sensor.fov_horizontal_deg * M_PI / 180.0)),
      ty(std::tan(0.5 * sensor.fov_vertical_deg * M_PI / 180.0)),
      w(sensor.width_px),
      h(sensor.height_px) {}

void render_depth(const SensorModel& sensor, const SceneGeometry& scene, std::mt19937& rng,
                  std::int64_t stamp_ns, PointCloudSample& out, std::vector<int>* hit_capsule) {
  out.stamp_ns = stamp_ns;
  out.frame_id = sensor.name;
  out.width = static_cast<std::uint32_t>(sensor.width_px);
  out.height = static_cast<std::uint32_t>(sensor.height_px);
  out.point_step = sensor.labels ? 16 : 12;
  out.row_step = out.width * out.point_step;
  out.is_bigendian = false;
  out.is_dense = false;
  out.fields = {{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}};
  if (sensor.labels)
    out.fields.push_back({"label", 12, 2, 1});
  out.data.assign(std::size_t{out.row_step} * out.height, 0);
  if (hit_capsule)
    hit_capsule->assign(std::size_t{out.width} * out.height, -1);

  // Bounding spheres of runs of up to 2 capsules (a thigh and shin, an arm): most rays miss.
  struct Group {
    std::size_t begin, end;
    Eigen::Vector3d centre;
    double radius;
  };
  constexpr std::size_t kGroup = 2;
  std::vector<Group> groups;
  for (std::size_t i = 0; i < scene.capsules.size(); i += kGroup) {
    Group g{i, std::min(scene.capsules.size(), i + kGroup), Eigen::Vector3d::Zero(), 0.0};
    Eigen::AlignedBox3d box;
    for (std::size_t k = g.begin; k < g.end; ++k) {
      const LabeledCapsule& c = scene.capsules[k];
      box.extend(c.a - Eigen::Vector3d::Constant(c.radius_m));
      box.extend(c.b + Eigen::Vector3d::Constant(c.radius_m));
      box.extend(c.a + Eigen::Vector3d::Constant(c.radius_m));
      box.extend(c.b - Eigen::Vector3d::Constant(c.radius_m));
    }
    g.centre = box.center();
    g.radius = 0.5 * box.diagonal().norm();
    groups.push_back(g);
  }

  const PixelRays rays(sensor);
  const Eigen::Vector3d o = sensor.X_WS.translation();
  const Eigen::Matrix3d R = sensor.X_WS.linear();
  // Per-pixel randomness must be cheap (76 800 pixels per frame): a table of 4096 normal
  // samples drawn from `rng` each frame, indexed and thresholded by a xorshift seeded from it.
  std::normal_distribution<double> normal(0.0, 1.0);
  std::array<double, 4096> gauss{};
  for (double& g : gauss)
    g = sensor.range_noise_m * normal(rng);
  std::uint64_t x = (static_cast<std::uint64_t>(rng()) << 32) | rng() | 1u;
  const auto next = [&x]() {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    return x;
  };
  const auto dropout_threshold = static_cast<std::uint64_t>(
      std::min(1.0, std::max(0.0, sensor.dropout)) * 18446744073709551615.0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < sensor.height_px; ++v) {
    for (int u = 0; u < sensor.width_px; ++u) {
      const Eigen::Vector3d d_S = rays.ray_S(u, v);
      const Eigen::Vector3d d = R * d_S;
      double t = d.z() < 0.0 ? (scene.floor_z_m - o.z()) / d.z() : kInf;
      std::uint8_t label = 0;
      int hit = -1;
      for (const Eigen::AlignedBox3d& b : scene.boxes)
        t = std::min(t, ray_box(o, d, b.min(), b.max()));
      for (const Group& g : groups) {
        const Eigen::Vector3d oc = o - g.centre;
        const double b = d.dot(oc);
        if (b * b - (oc.squaredNorm() - g.radius * g.radius) < 0.0)
          continue;
        for (std::size_t k = g.begin; k < g.end; ++k) {
          const double tc = ray_capsule(o, d, scene.capsules[k]);
          if (tc < t) {
            t = tc;
            label = scene.capsules[k].region;
            hit = static_cast<int>(k);
          }
        }
      }
      std::uint8_t* dst =
          out.data.data() + std::size_t(v) * out.row_step + std::size_t(u) * out.point_step;
      float xyz[3] = {nan, nan, nan};
      const bool dropped = sensor.dropout > 0.0 && next() < dropout_threshold;
      if (std::isfinite(t) && !dropped) {
        if (sensor.range_noise_m > 0.0)
          t += gauss[next() >> 52];
        if (t >= sensor.range_min_m && t <= sensor.range_max_m) {
          const Eigen::Vector3f p = (d_S * t).cast<float>();
          xyz[0] = p.x();
          xyz[1] = p.y();
          xyz[2] = p.z();
          if (hit_capsule)
            (*hit_capsule)[std::size_t(v) * out.width + std::size_t(u)] = hit;
        } else {
          label = 0;
        }
      } else {
        label = 0;
      }
      std::memcpy(dst, xyz, 12);
      if (sensor.labels)
        dst[12] = label;
    }
  }
}

}  // namespace cobot_guard::sim
