#pragma once
/// The cell's configuration as the simulator's inputs (the simulator does not depend on the
/// configuration library): its first depth sensor and its static scene. For the runner and the
/// benchmarks.

#include "config/config.hpp"
#include "sim/raycast.hpp"

namespace cobot_guard {

/// The simulated depth sensor for a configured one; `labels`: the cloud carries body regions.
[[nodiscard]] inline sim::SensorModel simulated_sensor(const SensorConfig& c, bool labels) {
  sim::SensorModel s;
  s.name = c.name;
  s.X_WS = c.X_WS;
  s.width_px = c.width_px;
  s.height_px = c.height_px;
  s.fov_horizontal_deg = c.fov_horizontal_deg;
  s.fov_vertical_deg = c.fov_vertical_deg;
  s.range_min_m = c.range_min_m;
  s.range_max_m = c.range_max_m;
  s.range_noise_m = c.range_noise_m;
  s.dropout = c.dropout;
  s.labels = labels;
  return s;
}

/// The floor and the static boxes of the cell (no capsules yet).
[[nodiscard]] inline sim::SceneGeometry simulated_scene(const CellConfig& cell) {
  sim::SceneGeometry g;
  g.floor_z_m = cell.floor_z_m;
  for (const BoxConfig& b : cell.boxes)
    g.boxes.emplace_back(b.center_m - 0.5 * b.size_m, b.center_m + 0.5 * b.size_m);
  return g;
}

}  // namespace cobot_guard
