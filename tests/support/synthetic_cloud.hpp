#pragma once
/// Synthetic depth clouds for the benchmarks: an organized PointCloud2 ray-cast from a sensor
/// of the cell, with label 5 (chest) on the person's points and NaN where a ray hits nothing.

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "core/types.hpp"

namespace cobot_guard::bench {

/// An empty cloud of `w` x `h` points in the monitor's layout: x, y, z (float32) and a label
/// (uint8) in 16 bytes, all zero; fill it with set_point.
inline cobot_guard::PointCloudSample xyzl_cloud(const std::string& frame_id, std::uint32_t w,
                                                std::uint32_t h) {
  cobot_guard::PointCloudSample c;
  c.frame_id = frame_id;
  c.width = w;
  c.height = h;
  c.point_step = 16;
  c.row_step = c.width * 16;
  c.fields = {{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}, {"label", 12, 2, 1}};
  c.data.assign(std::size_t{c.row_step} * c.height, 0);
  return c;
}

/// Point `i` (row-major) of an xyzl_cloud: its position in the sensor frame and its label.
inline void set_point(cobot_guard::PointCloudSample& c, std::size_t i, const Eigen::Vector3f& p_S,
                      std::uint8_t label) {
  std::uint8_t* dst = c.data.data() + i * 16;
  std::memcpy(dst, p_S.data(), 12);
  dst[12] = label;
}

/// An organized cloud from `sensor`: ray-cast floor and people (1.75 m cylinders of radius
/// 0.2 m standing at `people` in the cell frame; none: an empty room).
inline cobot_guard::PointCloudSample depth_cloud(
    const cobot_guard::SensorConfig& sensor, int w, int h,
    const std::vector<Eigen::Vector3d>& people,
    const std::vector<Eigen::AlignedBox3d>& boxes = {}) {
  namespace cg = cobot_guard;
  using Eigen::Vector3d;
  cg::PointCloudSample c =
      xyzl_cloud(sensor.name, static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h));
  const double fx = std::tan(sensor.fov_horizontal_deg * M_PI / 360.0);
  const double fy = std::tan(sensor.fov_vertical_deg * M_PI / 360.0);
  const Vector3d o = sensor.X_WS.translation();
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      // Pixel centres, as a camera's (and the monitor's reference background, docs/topics.md).
      const Vector3d d_S((2.0 * (u + 0.5) / w - 1) * fx, (2.0 * (v + 0.5) / h - 1) * fy, 1.0);
      const Vector3d d = (sensor.X_WS.linear() * d_S).normalized();
      double t = d.z() < 0 ? -o.z() / d.z() : 1e9;  // floor
      for (const Eigen::AlignedBox3d& b : boxes) {  // slab method
        double t0 = 0.0, t1 = 1e9;
        for (int a = 0; a < 3; ++a) {
          if (std::abs(d[a]) < 1e-12) {
            if (o[a] < b.min()[a] || o[a] > b.max()[a])
              t0 = 2e9;
            continue;
          }
          const double ta = (b.min()[a] - o[a]) / d[a], tb = (b.max()[a] - o[a]) / d[a];
          t0 = std::max(t0, std::min(ta, tb));
          t1 = std::min(t1, std::max(ta, tb));
        }
        if (t0 <= t1 && t0 > 0.0)
          t = std::min(t, t0);
      }
      std::uint8_t label = 0;
      // Vertical cylinders (people).
      for (const Vector3d& person : people) {
        const double a = d.x() * d.x() + d.y() * d.y();
        const double b = 2 * (d.x() * (o.x() - person.x()) + d.y() * (o.y() - person.y()));
        const double cc = std::pow(o.x() - person.x(), 2) + std::pow(o.y() - person.y(), 2) - 0.04;
        const double disc = b * b - 4 * a * cc;
        if (a > 0 && disc >= 0) {
          const double tc = (-b - std::sqrt(disc)) / (2 * a);
          const double z = o.z() + tc * d.z();
          if (tc > 0 && tc < t && z > 0 && z < 1.75) {
            t = tc;
            label = 5;
          }
        }
      }
      Eigen::Vector3f p = (t < 1e8 && t >= sensor.range_min_m && t <= sensor.range_max_m
                               ? Vector3d(d_S.normalized() * t)
                               : Vector3d::Constant(NAN))
                              .cast<float>();
      set_point(c, std::size_t(v) * c.width + std::size_t(u), p, label);
    }
  }
  return c;
}

/// The cell's sensor `sensor` at its resolution, seeing the cell's floor (at z = 0) and boxes
/// and these people: a frame that matches its reference background.
inline cobot_guard::PointCloudSample depth_cloud(const cobot_guard::CellConfig& cell,
                                                 std::size_t sensor,
                                                 const std::vector<Eigen::Vector3d>& people) {
  std::vector<Eigen::AlignedBox3d> boxes;
  for (const cobot_guard::BoxConfig& b : cell.boxes)
    boxes.emplace_back(b.center_m - 0.5 * b.size_m, b.center_m + 0.5 * b.size_m);
  const cobot_guard::SensorConfig& s = cell.sensors.at(sensor);
  return depth_cloud(s, s.width_px, s.height_px, people, boxes);
}
inline cobot_guard::PointCloudSample depth_cloud(const cobot_guard::CellConfig& cell,
                                                 std::size_t sensor,
                                                 const Eigen::Vector3d& person) {
  return depth_cloud(cell, sensor, std::vector<Eigen::Vector3d>{person});
}

/// One person standing at `person`.
inline cobot_guard::PointCloudSample depth_cloud(const cobot_guard::SensorConfig& sensor, int w,
                                                 int h, const Eigen::Vector3d& person) {
  return depth_cloud(sensor, w, h, std::vector<Eigen::Vector3d>{person});
}

/// The frame `k`: like a real sensor's, never bit-identical to any of the last few (the
/// monitor treats a repeated frame as a frozen camera): its first finite point wobbles by 0.1
/// mm, its second by k um (modulo 4093).
inline cobot_guard::PointCloudSample fresh_frame(cobot_guard::PointCloudSample cloud, int k) {
  int moved = 0;
  for (std::size_t i = 0; i + 4 <= cloud.data.size() && moved < 2; i += cloud.point_step) {
    float x;
    std::memcpy(&x, cloud.data.data() + i, 4);
    if (std::isfinite(x)) {
      x += moved == 0 ? (k % 2 == 0 ? 1e-4f : -1e-4f) : 1e-6f * static_cast<float>(k % 4093);
      std::memcpy(cloud.data.data() + i, &x, 4);
      ++moved;
    }
  }
  return cloud;
}

}  // namespace cobot_guard::bench
