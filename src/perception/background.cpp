#include "perception/background.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>

namespace cobot_guard {

bool ray_box_span(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo,
                  const Eigen::Vector3d& hi, double& t_in, double& t_out) noexcept {
  double t_near = 0.0, t_far = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < lo[a] || o[a] > hi[a])
        return false;
      continue;
    }
    double t1 = (lo[a] - o[a]) / d[a], t2 = (hi[a] - o[a]) / d[a];
    if (t1 > t2)
      std::swap(t1, t2);
    t_near = std::max(t_near, t1);
    t_far = std::min(t_far, t2);
    if (t_near > t_far)
      return false;
  }
  t_in = t_near;
  t_out = t_far;
  return true;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Distance along the unit ray o + t d (t > 0) to the box [lo, hi], or +inf.
double ray_to_box(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo,
                  const Eigen::Vector3d& hi) noexcept {
  double t_in = 0.0, t_out = 0.0;
  if (!ray_box_span(o, d, lo, hi, t_in, t_out))
    return kInf;
  return t_in > 0.0 ? t_in : kInf;  // from inside a box: no background there
}

}  // namespace

/// Entry distance of the ray o + t d (t >= 0) into the box [lo, hi], or +inf.
double ray_into_box(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo,
                    const Eigen::Vector3d& hi) noexcept {
  const bool inside = (o.array() >= lo.array()).all() && (o.array() <= hi.array()).all();
  return inside ? 0.0 : ray_to_box(o, d, lo, hi);
}

namespace {

/// Tiles of the grid aligned with the image, then of the grid shifted by half a tile both ways
/// (a region centred on a corner of one is centred in a tile of the other).
int tiles_u(const BackgroundSensor& s, int shift) noexcept {
  return (s.width_px + shift + kTilePx - 1) / kTilePx;
}
int tiles_v(const BackgroundSensor& s, int shift) noexcept {
  return (s.height_px + shift + kTilePx - 1) / kTilePx;
}
constexpr int kShift = kTilePx / 2;

std::size_t tile_count(const BackgroundSensor& s) noexcept {
  return static_cast<std::size_t>(tiles_u(s, 0) * tiles_v(s, 0) +
                                  tiles_u(s, kShift) * tiles_v(s, kShift));
}

}  // namespace

std::size_t tile_of(const BackgroundSensor& s, int u, int v) noexcept {
  return static_cast<std::size_t>((v / kTilePx) * tiles_u(s, 0) + u / kTilePx);
}

std::size_t shifted_tile_of(const BackgroundSensor& s, int u, int v) noexcept {
  return static_cast<std::size_t>(tiles_u(s, 0) * tiles_v(s, 0) +
                                  ((v + kShift) / kTilePx) * tiles_u(s, kShift) +
                                  (u + kShift) / kTilePx);
}

namespace {

/// Each pixel's unit ray in the optical frame (pinhole of the sensor's field of view).
Eigen::Vector3d pixel_ray_S(const BackgroundSensor& s, int u, int v) noexcept {
  const double tx = std::tan(0.5 * s.fov_horizontal_deg * M_PI / 180.0);
  const double ty = std::tan(0.5 * s.fov_vertical_deg * M_PI / 180.0);
  return Eigen::Vector3d(tx * (2.0 * (u + 0.5) / s.width_px - 1.0),
                         ty * (2.0 * (v + 0.5) / s.height_px - 1.0), 1.0)
      .normalized();
}

}  // namespace

BackgroundModel background_from_ranges(const BackgroundSensor& sensor, std::vector<float> range_m,
                                       const BackgroundParams& params) {
  BackgroundModel m;
  m.sensor = sensor;
  m.params = params;
  const int w = std::max(0, sensor.width_px), h = std::max(0, sensor.height_px);
  const auto pixels = static_cast<std::size_t>(w * h);
  m.range_m = std::move(range_m);
  m.range_m.resize(pixels, std::numeric_limits<float>::quiet_NaN());
  m.ray_S.assign(pixels, Eigen::Vector3f::UnitZ());
  m.volume_in_m.assign(pixels, std::numeric_limits<float>::infinity());
  m.tile_expected.assign(tile_count(sensor), 0);
  const double pixel_rad = std::max(sensor.fov_horizontal_deg / std::max(w, 1),
                                    sensor.fov_vertical_deg / std::max(h, 1)) *
                           M_PI / 180.0;
  m.ray_cos_min = std::cos(kRayTolerancePx * pixel_rad);
  const Eigen::Vector3d o = sensor.X_WS.translation();
  const Eigen::Matrix3d R = sensor.X_WS.linear();
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v * w + u);
      const Eigen::Vector3d d_S = pixel_ray_S(sensor, u, v);
      m.ray_S[i] = d_S.cast<float>();
      m.volume_in_m[i] =
          static_cast<float>(ray_into_box(o, R * d_S, sensor.volume_min_W, sensor.volume_max_W));
      const float t = m.range_m[i];
      if (t >= sensor.range_min_m && t <= sensor.range_max_m) {  // NaN: false
        ++m.expected;
        ++m.tile_expected[tile_of(sensor, u, v)];
        ++m.tile_expected[shifted_tile_of(sensor, u, v)];
      } else {
        m.range_m[i] = std::numeric_limits<float>::quiet_NaN();
      }
    }
  }
  return m;
}

BackgroundModel make_background(const BackgroundSensor& sensor, const BackgroundScene& scene,
                                const BackgroundParams& params) {
  const int w = std::max(0, sensor.width_px), h = std::max(0, sensor.height_px);
  std::vector<float> range(static_cast<std::size_t>(w * h),
                           std::numeric_limits<float>::quiet_NaN());
  const Eigen::Vector3d o = sensor.X_WS.translation();
  const Eigen::Matrix3d R = sensor.X_WS.linear();
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3d d = R * pixel_ray_S(sensor, u, v);
      double t = d.z() < 0.0 ? (scene.floor_z_m - o.z()) / d.z() : kInf;
      for (const Eigen::AlignedBox3d& b : scene.boxes)
        t = std::min(t, ray_to_box(o, d, b.min(), b.max()));
      if (std::isfinite(t))
        range[static_cast<std::size_t>(v * w + u)] = static_cast<float>(t);
    }
  }
  return background_from_ranges(sensor, std::move(range), params);
}

TaughtBackground teach_background(const BackgroundModel& computed,
                                  const std::vector<PointCloudSample>& frames) {
  TaughtBackground t;
  const BackgroundSensor& s = computed.sensor;
  const auto pixels = static_cast<std::size_t>(std::max(0, s.width_px * s.height_px));
  if (frames.empty()) {
    t.error = "no frames to teach from";
    return t;
  }
  std::vector<float> samples(pixels * frames.size(), std::numeric_limits<float>::quiet_NaN());
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const PointCloudSample& c = frames[f];
    const CloudLayoutCheck lc = check_cloud_layout(c);
    if (!lc.ok) {
      t.error = "frame " + std::to_string(f) + ": " + lc.error;
      return t;
    }
    if (c.width != static_cast<std::uint32_t>(s.width_px) ||
        c.height != static_cast<std::uint32_t>(s.height_px)) {
      t.error = "frame " + std::to_string(f) + ": " + std::to_string(c.width) + " x " +
                std::to_string(c.height) + " points, not organized at the sensor's resolution_px";
      return t;
    }
    const bool swap = c.is_bigendian != (std::endian::native == std::endian::big);
    for (std::size_t i = 0; i < pixels; ++i) {
      const std::uint8_t* p =
          c.data.data() + (i / c.width) * c.row_step + (i % c.width) * c.point_step;
      const double x = read_float32(p + lc.layout.x_offset, swap);
      const double y = read_float32(p + lc.layout.y_offset, swap);
      const double z = read_float32(p + lc.layout.z_offset, swap);
      const double r = std::sqrt(x * x + y * y + z * z);
      const Eigen::Vector3f& ray = computed.ray_S[i];
      const bool on_ray = (x * ray.x() + y * ray.y() + z * ray.z()) >= computed.ray_cos_min * r;
      if (r >= s.range_min_m && r <= s.range_max_m && on_ray)
        samples[i * frames.size() + f] = static_cast<float>(r);
    }
  }
  t.range_m.assign(pixels, std::numeric_limits<float>::quiet_NaN());
  std::vector<float> valid;
  valid.reserve(frames.size());
  for (std::size_t i = 0; i < pixels; ++i) {
    valid.clear();
    for (std::size_t f = 0; f < frames.size(); ++f) {
      const float r = samples[i * frames.size() + f];
      if (!std::isnan(r))
        valid.push_back(r);
    }
    if (2 * valid.size() >= frames.size()) {
      std::nth_element(valid.begin(), valid.begin() + valid.size() / 2, valid.end());
      t.range_m[i] = valid[valid.size() / 2];
      ++t.taught;
    }
  }
  t.farther_than_cell = farther_than_cell(computed, t.range_m);
  t.nearer_than_cell = nearer_than_cell(computed, t.range_m);
  if (!taught_agrees_with_cell(computed, t.range_m)) {
    t.error = std::to_string(t.farther_than_cell) + " farther or empty and " +
              std::to_string(t.nearer_than_cell) + " nearer of the " +
              std::to_string(computed.expected) +
              " pixels where the cell's floor and boxes must be seen (at most "
              "background.max_mismatch_fraction farther, 60 % nearer): the camera is not where "
              "the cell's pose puts it, or its view is covered, blocked or blind; not taught";
    return t;
  }
  t.ok = true;
  return t;
}

std::size_t farther_than_cell(const BackgroundModel& computed, const std::vector<float>& range_m) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < computed.range_m.size(); ++i) {
    const float cell = computed.range_m[i];
    const float r = i < range_m.size() ? range_m[i] : std::numeric_limits<float>::quiet_NaN();
    if (!std::isnan(cell) && (std::isnan(r) || r > cell + computed.params.tolerance_m))
      ++n;
  }
  return n;
}

std::size_t nearer_than_cell(const BackgroundModel& computed, const std::vector<float>& range_m) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < computed.range_m.size() && i < range_m.size(); ++i) {
    const float cell = computed.range_m[i];
    n += !std::isnan(cell) && range_m[i] < cell - computed.params.tolerance_m;  // NaN: false
  }
  return n;
}

bool taught_agrees_with_cell(const BackgroundModel& computed, const std::vector<float>& range_m) {
  const auto expected = static_cast<double>(computed.expected);
  return static_cast<double>(farther_than_cell(computed, range_m)) <=
             computed.params.max_mismatch_fraction * expected &&
         static_cast<double>(nearer_than_cell(computed, range_m)) <= kMaxNearerFraction * expected;
}

void write_background_pcd(const std::string& file, int width_px, int height_px,
                          const std::vector<float>& range_m,
                          const std::vector<Eigen::Vector3f>& ray_S) {
  const auto pixels = static_cast<std::size_t>(width_px * height_px);
  if (range_m.size() != pixels || ray_S.size() != pixels)
    throw std::runtime_error(file + ": internal error: ranges and rays do not match the size");
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out)
    throw std::runtime_error(file + ": cannot be written");
  out << "# .PCD v0.7 - cobot-guard taught reference background (docs/formats.md)\n"
      << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
      << "WIDTH " << width_px << "\nHEIGHT " << height_px << "\nVIEWPOINT 0 0 0 1 0 0 0\n"
      << "POINTS " << pixels << "\nDATA binary\n";
  for (std::size_t i = 0; i < pixels; ++i) {
    const Eigen::Vector3f p = ray_S[i] * range_m[i];  // NaN stays NaN
    static_assert(std::endian::native == std::endian::little, "PCD binary is little-endian here");
    out.write(reinterpret_cast<const char*>(p.data()), 12);
  }
  out.flush();
  if (!out)
    throw std::runtime_error(file + ": write failed");
}

std::vector<float> read_background_pcd(const std::string& file, int width_px, int height_px) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw std::runtime_error(file + ": cannot be read");
  const auto pixels = static_cast<std::size_t>(width_px * height_px);
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"VERSION", "0.7"},
      {"FIELDS", "x y z"},
      {"SIZE", "4 4 4"},
      {"TYPE", "F F F"},
      {"COUNT", "1 1 1"},
      {"WIDTH", std::to_string(width_px)},
      {"HEIGHT", std::to_string(height_px)},
      {"VIEWPOINT", ""},
      {"POINTS", std::to_string(pixels)},
      {"DATA", "binary"}};
  std::string line;
  int line_no = 0;
  std::size_t next = 0;
  while (next < expected.size()) {
    if (!std::getline(in, line))
      throw std::runtime_error(file + ": ends in its header (" + expected[next].first +
                               " missing)");
    ++line_no;
    if (line.empty() || line[0] == '#')
      continue;
    const std::string where = file + ":" + std::to_string(line_no) + ": ";
    const std::size_t sp = line.find(' ');
    const std::string key = line.substr(0, sp);
    const std::string value = sp == std::string::npos ? "" : line.substr(sp + 1);
    if (key != expected[next].first)
      throw std::runtime_error(where + "expected " + expected[next].first + ", found '" + key +
                               "'");
    if (!expected[next].second.empty() && value != expected[next].second) {
      throw std::runtime_error(where + key + " is '" + value + "', expected '" +
                               expected[next].second +
                               "' (x y z float32, organized at the sensor's resolution_px, "
                               "binary)");
    }
    ++next;
  }
  std::vector<float> xyz(pixels * 3);
  in.read(reinterpret_cast<char*>(xyz.data()), static_cast<std::streamsize>(xyz.size() * 4));
  if (in.gcount() != static_cast<std::streamsize>(xyz.size() * 4))
    throw std::runtime_error(file + ": its data is shorter than " + std::to_string(pixels) +
                             " points");
  std::vector<float> range(pixels);
  for (std::size_t i = 0; i < pixels; ++i) {
    const float x = xyz[3 * i], y = xyz[3 * i + 1], z = xyz[3 * i + 2];
    if (std::isinf(x) || std::isinf(y) || std::isinf(z))
      throw std::runtime_error(file + ": point " + std::to_string(i) + " is infinite");
    range[i] = std::sqrt(x * x + y * y + z * z);  // NaN stays NaN
  }
  return range;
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
  std::size_t nearer = 0;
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
        nearer += valid && r < bg - tol;
      }
      if (against) {
        ++c.mismatched;
        ++tile_mismatched[tile_of(s, static_cast<int>(col), static_cast<int>(row))];
        ++tile_mismatched[shifted_tile_of(s, static_cast<int>(col), static_cast<int>(row))];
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
  if (static_cast<double>(nearer) > kMaxNearerFraction * static_cast<double>(model.expected)) {
    c.error =
        "most of its view is nearer than its reference background (more than 60 % of its "
        "pixels): covered or blocked in front of the lens";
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

bool depth_image(const BackgroundModel& model, const PointCloudSample& cloud,
                 const CloudLayout& layout, std::span<float> out_z) noexcept {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::fill(out_z.begin(), out_z.end(), nan);
  const BackgroundSensor& s = model.sensor;
  const std::size_t pixels = static_cast<std::size_t>(s.width_px) * s.height_px;
  if (cloud.width != static_cast<std::uint32_t>(s.width_px) ||
      cloud.height != static_cast<std::uint32_t>(s.height_px) || out_z.size() != pixels ||
      model.ray_S.size() != pixels)
    return false;
  const bool swap = cloud.is_bigendian != (std::endian::native == std::endian::big);
  for (std::uint32_t row = 0; row < cloud.height; ++row) {
    const std::uint8_t* p = cloud.data.data() + std::size_t{row} * cloud.row_step;
    for (std::uint32_t col = 0; col < cloud.width; ++col, p += cloud.point_step) {
      const std::size_t i = std::size_t{row} * cloud.width + col;
      const Eigen::Vector3d q(read_float32(p + layout.x_offset, swap),
                              read_float32(p + layout.y_offset, swap),
                              read_float32(p + layout.z_offset, swap));
      const double range = q.norm();
      if (!std::isfinite(range) || range < s.range_min_m || range > s.range_max_m)
        continue;
      if (q.dot(model.ray_S[i].cast<double>()) < model.ray_cos_min * range)
        continue;  // off its pixel's ray: says nothing about that ray
      out_z[i] = static_cast<float>(q.z());
    }
  }
  return true;
}

}  // namespace cobot_guard
