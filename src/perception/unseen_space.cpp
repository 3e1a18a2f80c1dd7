#include "perception/unseen_space.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "perception/background.hpp"
#include "perception/geometry.hpp"

namespace cobot_guard {

namespace {

constexpr double kPi = 3.14159265358979323846;

/// Dilates one line of `len` cells `stride` apart by n cells each way (a 1 within n of a cell
/// sets it): two passes, O(len) whatever n.
void dilate_line(const std::uint8_t* in, std::uint8_t* out, std::int64_t len, std::int64_t stride,
                 std::int64_t n) noexcept {
  std::int64_t since = std::numeric_limits<std::int64_t>::max() / 2;
  for (std::int64_t i = 0; i < len; ++i) {
    since = in[i * stride] != 0 ? 0 : since + 1;
    out[i * stride] = since <= n ? 1 : 0;
  }
  since = std::numeric_limits<std::int64_t>::max() / 2;
  for (std::int64_t i = len - 1; i >= 0; --i) {
    since = in[i * stride] != 0 ? 0 : since + 1;
    if (since <= n)
      out[i * stride] = 1;
  }
}

}  // namespace

UnseenCamera unseen_camera(const BackgroundSensor& sensor, const BackgroundScene& scene) {
  UnseenCamera c;
  c.X_WS = sensor.X_WS;
  c.width_px = sensor.width_px;
  c.height_px = sensor.height_px;
  c.tan_half_h = std::tan(0.5 * sensor.fov_horizontal_deg * kPi / 180.0);
  c.tan_half_v = std::tan(0.5 * sensor.fov_vertical_deg * kPi / 180.0);
  c.range_min_m = sensor.range_min_m;
  c.range_max_m = sensor.range_max_m;
  const std::size_t pixels =
      static_cast<std::size_t>(std::max(0, c.width_px)) * std::max(0, c.height_px);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  c.surface_z_m.assign(pixels, nan);
  c.solid_end_z_m.assign(pixels, nan);
  const Eigen::Vector3d o = sensor.X_WS.translation();
  for (int v = 0; v < c.height_px; ++v)
    for (int u = 0; u < c.width_px; ++u) {
      const Eigen::Vector3d ray_S =
          Eigen::Vector3d(c.tan_half_h * (2.0 * (u + 0.5) / c.width_px - 1.0),
                          c.tan_half_v * (2.0 * (v + 0.5) / c.height_px - 1.0), 1.0)
              .normalized();
      const Eigen::Vector3d d = sensor.X_WS.linear() * ray_S;
      double t_hit = std::numeric_limits<double>::infinity();
      double t_end = std::numeric_limits<double>::infinity();
      if (d.z() < -1e-12) {
        const double t = (scene.floor_z_m - o.z()) / d.z();
        if (t > 0.0)
          t_hit = t;
      }
      for (const Eigen::AlignedBox3d& b : scene.boxes) {
        double t_in = 0.0, t_out = 0.0;
        if (ray_box_span(o, d, b.min(), b.max(), t_in, t_out) && t_in > 0.0 && t_in < t_hit) {
          t_hit = t_in;
          t_end = t_out;
        }
      }
      if (!(t_hit <= sensor.range_max_m))
        continue;
      if (std::isfinite(t_end) && (o + t_end * d).z() <= scene.floor_z_m + 1e-9)
        t_end = std::numeric_limits<double>::infinity();  // out through its bottom: the floor
      const std::size_t i = static_cast<std::size_t>(v) * c.width_px + u;
      c.surface_z_m[i] = static_cast<float>(t_hit * ray_S.z());
      c.solid_end_z_m[i] = static_cast<float>(t_end * ray_S.z());  // +inf stays +inf
    }
  return c;
}

UnseenSpace::UnseenSpace(const UnseenParams& params, std::vector<UnseenCamera> cameras,
                         const Eigen::Isometry3d& X_WB)
    : p_(params) {
  const double e = p_.voxel_size_m;
  const double h = 0.5 * e;
  const Eigen::Isometry3d X_BW = X_WB.inverse();
  Eigen::Vector3d lo_B = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi_B = -lo_B;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d q_W((corner & 1) ? p_.volume_max_W.x() : p_.volume_min_W.x(),
                              (corner & 2) ? p_.volume_max_W.y() : p_.volume_min_W.y(),
                              (corner & 4) ? p_.volume_max_W.z() : p_.volume_min_W.z());
    const Eigen::Vector3d q_B = X_BW * q_W;
    lo_B = lo_B.cwiseMin(q_B);
    hi_B = hi_B.cwiseMax(q_B);
  }
  for (int a = 0; a < 3; ++a) {
    lo_[a] = static_cast<int>(std::floor(lo_B[a] / e));
    const int hi = static_cast<int>(std::ceil(hi_B[a] / e));
    (a == 0 ? nx_ : a == 1 ? ny_ : nz_) = std::max(1, hi - lo_[a]);
  }
  const std::size_t n = static_cast<std::size_t>(nx_ * ny_ * nz_);
  space_.assign(n, 0);
  visible_.assign(n, 0);
  open_m_.assign(n, std::numeric_limits<float>::infinity());
  r_.assign(n, 0);
  scratch_.assign(n, 0);
  not_r_.assign(n, 0);
  emit_.assign(n, 0);
  removed_.reserve(n);
  occupied_.assign(n, 0);
  visit_.assign(n, 0);
  since_.assign(static_cast<std::size_t>(nx_ * ny_), 0);
  surface_.reserve(n);
  surface_cells_.reserve(n);
  const double v_min_cells = p_.min_person_volume_m3 / (e * e * e);
  pocket_cells_ = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::min(std::ceil(v_min_cells - 1e-9), 1e7)));
  queue_.reserve(pocket_cells_ + 32);

  // A voxel's half extent along each axis of W (its box is a rotated cube there).
  const Eigen::Matrix3d& R_WB = X_WB.linear();
  const Eigen::Vector3d ext_W = h * R_WB.cwiseAbs().rowwise().sum();
  const auto inside_box_wholly = [&](const Eigen::Vector3d& c_B, const Eigen::AlignedBox3d& b) {
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d d((corner & 1) ? h : -h, (corner & 2) ? h : -h, (corner & 4) ? h : -h);
      if (!b.contains(X_WB * (c_B + d)))
        return false;
    }
    return true;
  };
  for (auto& cam : cameras) {
    Camera c;
    c.X_SB = cam.X_WS.inverse() * X_WB;
    c.X_BS = c.X_SB.inverse();
    c.footprint.resize(static_cast<std::size_t>(nx_ * ny_ * nz_));
    c.z_extent_m = h * c.X_SB.linear().row(2).cwiseAbs().sum();
    // The static cell's own frame: each pixel sees its floor or box, clearing to its far side.
    c.clear_z.resize(cam.surface_z_m.size());
    c.clear_tmp.resize(cam.surface_z_m.size());
    for (std::size_t i = 0; i < c.clear_z.size(); ++i)
      c.clear_z[i] = std::isnan(cam.surface_z_m[i]) ? -std::numeric_limits<float>::infinity()
                                                    : cam.solid_end_z_m[i];
    c.c = std::move(cam);
    cameras_.push_back(std::move(c));
  }
  if (cameras_.size() > 8)
    cameras_.resize(8);  // one bit each in visible_ (the cell refuses more; never here)
  for (std::size_t c = 0; c < n; ++c) {
    const Eigen::Vector3d c_B = centre_B(c);
    const Eigen::Vector3d c_W = X_WB * c_B;
    // Space when its box reaches into the volume (review: a voxel whose centre lay outside
    // was never possibly occupied, a slab along every face); its cell-frame bounding box is
    // the test, a superset for a turned base.
    if (!((c_W.array() - ext_W.array() < p_.volume_max_W.array()).all() &&
          (c_W.array() + ext_W.array() > p_.volume_min_W.array()).all()))
      continue;
    if (c_W.z() + ext_W.z() <= p_.floor_z_m)
      continue;
    bool solid = false;
    for (const Eigen::AlignedBox3d& b : p_.solid_W)
      solid = solid || inside_box_wholly(c_B, b);
    if (solid)
      continue;
    space_[c] = 1;
    float open = std::numeric_limits<float>::infinity();
    for (int a = 0; a < 3; ++a) {
      if (p_.open_face[2 * a])
        open = std::min(open,
                        static_cast<float>(std::max(0.0, c_W[a] - ext_W[a] - p_.volume_min_W[a])));
      if (p_.open_face[2 * a + 1])
        open = std::min(open,
                        static_cast<float>(std::max(0.0, p_.volume_max_W[a] - c_W[a] - ext_W[a])));
    }
    open_m_[c] = open;
    if (std::isfinite(open))
      open_cells_.emplace_back(open, static_cast<std::uint32_t>(c));
    for (std::size_t s = 0; s < cameras_.size(); ++s) {
      Camera& cam = cameras_[s];
      Footprint f;
      if (footprint_of(cam, c_B, f) &&
          clears(f, cam.clear_z.data(), static_cast<std::size_t>(cam.c.width_px))) {
        visible_[c] |= static_cast<std::uint8_t>(1u << s);
        cam.footprint[c] = f;
      }
    }
  }
  std::sort(open_cells_.begin(), open_cells_.end());
  restart();
}

void UnseenSpace::restart() noexcept {
  std::copy(space_.begin(), space_.end(), r_.begin());
  surface_.clear();
  timed_ = false;
  budget_m_ = 0.0;
  for (Camera& c : cameras_)
    c.has_evidence = false;
}

bool UnseenSpace::confirm_clear() noexcept {
  // Before every camera has shown a frame there is no time for the set to grow from (the
  // first frame would set t_R to its own stamp, and the time since the confirmation would be
  // lost; review, helper-22).
  if (!timed_ || !std::all_of(cameras_.begin(), cameras_.end(),
                              [](const Camera& c) { return c.has_evidence; }))
    return false;
  // R stands for the same time as before (t_R unchanged): the next growth from the open faces
  // counts from then, not from the confirmation (conservative).
  std::fill(r_.begin(), r_.end(), std::uint8_t{0});
  std::fill(emit_.begin(), emit_.end(), std::uint8_t{0});
  budget_m_ = 0.0;
  return true;
}

Eigen::Vector3d UnseenSpace::centre_B(std::size_t c) const noexcept {
  const std::int64_t i = static_cast<std::int64_t>(c) % nx_;
  const std::int64_t j = (static_cast<std::int64_t>(c) / nx_) % ny_;
  const std::int64_t k = static_cast<std::int64_t>(c) / (nx_ * ny_);
  return (Eigen::Vector3d(static_cast<double>(i + lo_.x()), static_cast<double>(j + lo_.y()),
                          static_cast<double>(k + lo_.z())) +
          Eigen::Vector3d::Constant(0.5)) *
         p_.voxel_size_m;
}

bool UnseenSpace::cell_of(const Eigen::Vector3d& p_B, std::size_t& c) const noexcept {
  const Eigen::Vector3d g = p_B / p_.voxel_size_m;
  const std::int64_t i = static_cast<std::int64_t>(std::floor(g.x())) - lo_.x();
  const std::int64_t j = static_cast<std::int64_t>(std::floor(g.y())) - lo_.y();
  const std::int64_t k = static_cast<std::int64_t>(std::floor(g.z())) - lo_.z();
  if (!std::isfinite(g.sum()) || i < 0 || j < 0 || k < 0 || i >= nx_ || j >= ny_ || k >= nz_)
    return false;
  c = index(i, j, k);
  return true;
}

bool UnseenSpace::footprint_of(const Camera& cam, const Eigen::Vector3d& c_B, Footprint& f,
                               double extra_m) const noexcept {
  const UnseenCamera& k = cam.c;
  const Eigen::Vector3d c = cam.X_SB * c_B;
  if (c.z() - cam.z_extent_m - extra_m < k.range_min_m)
    return false;  // nearer than the camera can see
  // The voxel's image (grown by extra_m all round) lies within that of its bounding sphere,
  // and that within the box of ratios x/z, y/z over [c - rho, c + rho] (z > 0 there).
  const double rho = 0.5 * std::sqrt(3.0) * p_.voxel_size_m + extra_m;
  const double z_lo = c.z() - rho, z_hi = c.z() + rho;
  if (z_lo <= 1e-6)
    return false;
  const auto pixel_span = [&](double centre, double tan_half, int px, std::uint16_t& first,
                              std::uint16_t& last) {
    const double lo = centre - rho, hi = centre + rho;
    const double t_lo = std::min(lo / z_lo, lo / z_hi), t_hi = std::max(hi / z_lo, hi / z_hi);
    const double s_lo = (t_lo / tan_half + 1.0) * 0.5 * px;
    const double s_hi = (t_hi / tan_half + 1.0) * 0.5 * px;
    if (!(s_lo >= 0.0) || !(s_hi < px) || px > 65535)
      return false;  // partly out of view (or not finite)
    first = static_cast<std::uint16_t>(std::floor(s_lo));
    last = static_cast<std::uint16_t>(std::floor(s_hi));
    return true;
  };
  if (!pixel_span(c.x(), k.tan_half_h, k.width_px, f.u0, f.u1) ||
      !pixel_span(c.y(), k.tan_half_v, k.height_px, f.v0, f.v1))
    return false;
  // Rounded up to the next float: the comparison must not clear a voxel a double would not.
  f.z_far_m = std::nextafter(static_cast<float>(c.z() + cam.z_extent_m + extra_m),
                             std::numeric_limits<float>::infinity());
  return true;
}

bool UnseenSpace::clears(const Footprint& f, const float* clear_z, std::size_t width) noexcept {
  for (std::size_t v = f.v0; v <= f.v1; ++v) {
    const float* row = clear_z + v * width;
    for (std::size_t u = f.u0; u <= f.u1; ++u) {
      if (!(f.z_far_m < row[u]))  // not seen through that far (NaN: nothing proven)
        return false;
    }
  }
  return true;
}

void UnseenSpace::clearing_depths(Camera& cam, std::span<const float> depth_z,
                                  std::span<const CapsuleB> robot) const noexcept {
  const UnseenCamera& k = cam.c;
  const float neg = -std::numeric_limits<float>::infinity();
  const double reach = p_.robot_margin_m;
  // The capsules' bounding box (B): most returns are far from the robot.
  Eigen::AlignedBox3d near_robot;
  for (const CapsuleB& cap : robot) {
    near_robot.extend(Eigen::Vector3d(cap.a.cwiseMin(cap.b).array() - cap.radius_m - reach));
    near_robot.extend(Eigen::Vector3d(cap.a.cwiseMax(cap.b).array() + cap.radius_m + reach));
  }
  for (int v = 0; v < k.height_px; ++v)
    for (int u = 0; u < k.width_px; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * k.width_px + u;
      const double d = depth_z[i];
      if (!(d > 0.0)) {
        cam.clear_tmp[i] = neg;
        continue;
      }
      double clear = d - p_.depth_margin_m;
      if (std::abs(d - k.surface_z_m[i]) <= p_.scene_tolerance_m) {
        clear = std::max(clear, static_cast<double>(k.solid_end_z_m[i]));
      } else if (!robot.empty()) {
        const Eigen::Vector3d ray(k.tan_half_h * (2.0 * (u + 0.5) / k.width_px - 1.0),
                                  k.tan_half_v * (2.0 * (v + 0.5) / k.height_px - 1.0), 1.0);
        const Eigen::Vector3d p_S = ray * d;  // on the pixel's ray at depth d
        const Eigen::Vector3d p_B = cam.X_BS * p_S;
        if (near_robot.contains(p_B)) {
          const Eigen::Vector3d dir_B = cam.X_BS.linear() * ray.normalized();
          for (const CapsuleB& cap : robot) {
            const Eigen::Vector3d q = closest_on_segment(cap.a, cap.b, p_B);
            const Eigen::Vector3d m = p_B - q;
            const double reach_r = cap.radius_m + reach;
            if (m.squaredNorm() > reach_r * reach_r)
              continue;  // not this capsule's return
            // The ray leaves the ball of the link's own radius about q (inside the link) at
            // t = -b + sqrt(b^2 - c); the band of the margin behind it is not seen (review).
            const double c2 = m.squaredNorm() - cap.radius_m * cap.radius_m;
            const double b = m.dot(dir_B);
            const double disc = b * b - c2;
            if (disc < 0.0)
              continue;
            const double t_out = -b + std::sqrt(disc);
            if (t_out > 0.0)
              clear = std::max(clear, d + t_out * dir_B.dot(cam.X_BS.linear().col(2)));
          }
        }
      }
      cam.clear_tmp[i] = static_cast<float>(clear);
    }
  const int w = k.width_px, h = k.height_px;
  // A pixel without a return whose 8 neighbours all return the cell's own floor or boxes (not
  // the robot, not a person; not at the image's edge) clears as far as the nearest of their
  // clearing depths, and no farther than its own ray's static solid ends: anything in its ray
  // that touches anything else crosses a neighbour's ray or passes between their centres, the
  // sensor's resolution, as for any pixel (review: a dark hand pointing at the camera, its
  // neighbours on the forearm behind it, is not cleared). A pair or a stripe of such pixels (a
  // dark sleeve) clears nothing (docs/architecture.md, "Unseen space").
  for (int v = 1; v + 1 < h; ++v)
    for (int u = 1; u + 1 < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      if (depth_z[i] > 0.0f || !(k.surface_z_m[i] > 0.0f))
        continue;
      float low = k.solid_end_z_m[i];
      bool isolated = true;
      for (int dv = -1; dv <= 1 && isolated; ++dv)
        for (int du = -1; du <= 1; ++du) {
          if (du == 0 && dv == 0)
            continue;
          const std::size_t n = static_cast<std::size_t>(v + dv) * w + (u + du);
          if (!(depth_z[n] > 0.0f) ||
              !(std::abs(depth_z[n] - k.surface_z_m[n]) <= p_.scene_tolerance_m)) {
            isolated = false;
            break;
          }
          low = std::min(low, cam.clear_tmp[n]);
        }
      if (isolated)
        cam.clear_tmp[i] = low;
    }
  // A pixel's return is a sample at its centre; between centres nothing is seen. The smallest
  // clearing depth of the 3 x 3 pixels about each stands for its footprint (a sliver at a
  // grazing edge, a flying pixel, a return up to the ray tolerance off its ray; review).
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      float low = std::numeric_limits<float>::infinity();
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const int uu = std::clamp(u + du, 0, w - 1), vv = std::clamp(v + dv, 0, h - 1);
          const float z = cam.clear_tmp[static_cast<std::size_t>(vv) * w + uu];
          low = z < low || std::isnan(z) ? z : low;
        }
      cam.clear_z[static_cast<std::size_t>(v) * w + u] = low;
    }
}

void UnseenSpace::dilate(std::vector<std::uint8_t>& a, std::int64_t n) noexcept {
  if (n <= 0)
    return;
  if (n <= 3) {
    // A few cells: that many dilations by one, each three ORs of shifted copies (vectorised).
    for (std::int64_t step = 0; step < n; ++step)
      dilate_one(a);
    return;
  }
  // x: each line on its own (contiguous), into scratch_.
  for (std::int64_t k = 0; k < nz_; ++k)
    for (std::int64_t j = 0; j < ny_; ++j) {
      const std::size_t o = index(0, j, k);
      dilate_line(a.data() + o, scratch_.data() + o, nx_, 1, n);
    }
  // y and z: whole rows (planes) at a time, a counter per column, so the inner loop runs along
  // x (contiguous, vectorised): forward then backward.
  const std::uint16_t far = static_cast<std::uint16_t>(std::min<std::int64_t>(n + 1, 65535));
  const std::uint16_t reach = static_cast<std::uint16_t>(std::min<std::int64_t>(n, 65534));
  const auto pass = [&](const std::uint8_t* in, std::uint8_t* out, std::int64_t lines,
                        std::int64_t stride, std::int64_t width, std::int64_t outer,
                        std::int64_t outer_stride) {
    std::uint16_t* since = since_.data();
    for (std::int64_t o = 0; o < outer; ++o) {
      const std::int64_t base = o * outer_stride;
      std::fill_n(since, width, far);
      for (std::int64_t l = 0; l < lines; ++l) {
        const std::uint8_t* src = in + base + l * stride;
        std::uint8_t* dst = out + base + l * stride;
        for (std::int64_t x = 0; x < width; ++x) {
          since[x] = src[x] != 0 ? 0 : static_cast<std::uint16_t>(std::min<int>(since[x] + 1, far));
          dst[x] = since[x] <= reach ? 1 : 0;
        }
      }
      std::fill_n(since, width, far);
      for (std::int64_t l = lines - 1; l >= 0; --l) {
        const std::uint8_t* src = in + base + l * stride;
        std::uint8_t* dst = out + base + l * stride;
        for (std::int64_t x = 0; x < width; ++x) {
          since[x] = src[x] != 0 ? 0 : static_cast<std::uint16_t>(std::min<int>(since[x] + 1, far));
          dst[x] = static_cast<std::uint8_t>(dst[x] | (since[x] <= reach ? 1 : 0));
        }
      }
    }
  };
  pass(scratch_.data(), a.data(), ny_, nx_, nx_, nz_, nx_ * ny_);    // y, plane by plane
  pass(a.data(), scratch_.data(), nz_, nx_ * ny_, nx_ * ny_, 1, 0);  // z, the whole grid
  a.swap(scratch_);
}

void UnseenSpace::dilate_one(std::vector<std::uint8_t>& a) noexcept {
  std::uint8_t* const in = a.data();
  std::uint8_t* const tmp = scratch_.data();
  const std::int64_t row = nx_, plane = nx_ * ny_;
  // x: neighbours in the row (the ends have one).
  for (std::int64_t r = 0; r < ny_ * nz_; ++r) {
    const std::uint8_t* src = in + r * row;
    std::uint8_t* dst = tmp + r * row;
    dst[0] = static_cast<std::uint8_t>(src[0] | (nx_ > 1 ? src[1] : 0));
    for (std::int64_t i = 1; i + 1 < nx_; ++i)
      dst[i] = static_cast<std::uint8_t>(src[i - 1] | src[i] | src[i + 1]);
    if (nx_ > 1)
      dst[nx_ - 1] = static_cast<std::uint8_t>(src[nx_ - 2] | src[nx_ - 1]);
  }
  // y: rows of the plane before and after.
  for (std::int64_t k = 0; k < nz_; ++k)
    for (std::int64_t j = 0; j < ny_; ++j) {
      const std::uint8_t* mid = tmp + k * plane + j * row;
      const std::uint8_t* before = j > 0 ? mid - row : mid;
      const std::uint8_t* after = j + 1 < ny_ ? mid + row : mid;
      std::uint8_t* dst = in + k * plane + j * row;
      for (std::int64_t i = 0; i < nx_; ++i)
        dst[i] = static_cast<std::uint8_t>(before[i] | mid[i] | after[i]);
    }
  // z: planes before and after.
  for (std::int64_t k = 0; k < nz_; ++k) {
    const std::uint8_t* mid = in + k * plane;
    const std::uint8_t* before = k > 0 ? mid - plane : mid;
    const std::uint8_t* after = k + 1 < nz_ ? mid + plane : mid;
    std::uint8_t* dst = tmp + k * plane;
    for (std::int64_t i = 0; i < plane; ++i)
      dst[i] = static_cast<std::uint8_t>(before[i] | mid[i] | after[i]);
  }
  a.swap(scratch_);
}

UnseenStats UnseenSpace::update(std::size_t camera, std::span<const float> depth_z,
                                std::int64_t stamp_ns, std::int64_t received_ns,
                                std::span<const CapsuleB> robot, std::span<const Voxel> occupied,
                                std::span<const CapsuleB> robot_now,
                                const ZoneB* excluded) noexcept {
  UnseenStats s;
  const double e = p_.voxel_size_m;
  const std::size_t n = r_.size();
  // 1. Growth. The invariant: a person is within budget_m_ (< one edge) of a box of R. The
  // budget grows at v_H by the larger advance of the two clocks; each whole edge of it is one
  // dilation by a cell (the boxes of D_1(R) hold every point within an edge of those of R).
  bool current = true;
  const std::int64_t waited_ns = std::max<std::int64_t>(0, received_ns - t_R_received_ns_);
  if (!timed_) {
    t_R_ns_ = stamp_ns;
    t_R_received_ns_ = received_ns;
    timed_ = true;
  } else if (stamp_ns >= t_R_ns_) {
    budget_m_ += p_.growth_speed_m_per_s *
                 static_cast<double>(std::max(stamp_ns - t_R_ns_, waited_ns)) * 1e-9;
    t_R_ns_ = stamp_ns;
    t_R_received_ns_ = received_ns;
  } else {
    current = false;  // older than R: its evidence is stale for it
  }
  if (budget_m_ >= e) {
    const double cells = std::floor(budget_m_ / e);
    const std::int64_t steps = static_cast<std::int64_t>(std::min(cells, 1e6));
    dilate(r_, steps);
    budget_m_ -= static_cast<double>(steps) * e;
    for (std::size_t c = 0; c < n; ++c)
      r_[c] &= space_[c];
    grown_m_ = static_cast<double>(steps) * e;
  } else {
    grown_m_ = 0.0;
  }
  // People come in through the open faces: the outside is always possibly occupied.
  for (const auto& [open, c] : open_cells_) {
    if (open > budget_m_ + grown_m_)
      break;
    r_[c] = 1;  // in space: open_cells_ holds only those
  }
  // 3. The robot's body when the frame was taken holds nobody; 2. nor does what this frame saw
  // through. A person within the budget of such a cell is in one of its 26 neighbours: those
  // the frame does not show free join R (marked 2 while this frame's are settled).
  removed_.clear();
  const double h = 0.5 * e;
  // Only for a frame of R's own time (review: an older frame's robot left cells it had
  // vacated since; robot empty: not known at the frame's stamp).
  for (const CapsuleB& cap : current ? robot : std::span<const CapsuleB>{}) {
    const Eigen::Vector3d lo = cap.a.cwiseMin(cap.b).array() - cap.radius_m;
    const Eigen::Vector3d hi = cap.a.cwiseMax(cap.b).array() + cap.radius_m;
    const Eigen::Vector3d g_lo = lo / e, g_hi = hi / e;
    if (!std::isfinite(g_lo.sum() + g_hi.sum()))
      continue;
    const auto first = [&](double g, int a) {
      return std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor(g)) - lo_[a]);
    };
    const auto last = [&](double g, int a, std::int64_t size) {
      return std::min<std::int64_t>(size - 1, static_cast<std::int64_t>(std::floor(g)) - lo_[a]);
    };
    const double r2 = cap.radius_m * cap.radius_m;
    for (std::int64_t k = first(g_lo.z(), 2); k <= last(g_hi.z(), 2, nz_); ++k)
      for (std::int64_t j = first(g_lo.y(), 1); j <= last(g_hi.y(), 1, ny_); ++j)
        for (std::int64_t i = first(g_lo.x(), 0); i <= last(g_hi.x(), 0, nx_); ++i) {
          const std::size_t c = index(i, j, k);
          if (r_[c] != 1)
            continue;
          const Eigen::Vector3d c_B = centre_B(c);
          bool wholly = true;
          for (int corner = 0; corner < 8 && wholly; ++corner) {
            const Eigen::Vector3d q(c_B.x() + ((corner & 1) ? h : -h),
                                    c_B.y() + ((corner & 2) ? h : -h),
                                    c_B.z() + ((corner & 4) ? h : -h));
            wholly = (q - closest_on_segment(cap.a, cap.b, q)).squaredNorm() <= r2;
          }
          if (wholly) {
            r_[c] = 2;
            removed_.push_back(c);
          }
        }
  }
  const bool evidence = current && camera < cameras_.size() && !depth_z.empty() &&
                        depth_z.size() == cameras_[camera].clear_z.size();
  Camera* cam = evidence ? &cameras_[camera] : nullptr;
  const std::uint8_t bit = static_cast<std::uint8_t>(1u << std::min<std::size_t>(camera, 7));
  const std::size_t width = cam != nullptr ? static_cast<std::size_t>(cam->c.width_px) : 0;
  const auto free_now = [&](std::size_t c) {
    return cam != nullptr && (visible_[c] & bit) != 0 &&
           clears(cam->footprint[c], cam->clear_z.data(), width);
  };
  // A neighbour the other cameras' latest frames saw free, grown by how far a person could
  // have come since (v_H times their age, by the larger advance of the two clocks), holds
  // nobody either: nobody was that near it then (without this, each camera's cut re-added the
  // neighbours only the others see, a layer or two of flicker where the views differ).
  const auto free_before = [&](std::size_t c) {
    for (std::size_t o = 0; o < cameras_.size(); ++o) {
      const Camera& other = cameras_[o];
      if (o == camera || !other.has_evidence || (visible_[c] >> o & 1u) == 0)
        continue;
      const std::int64_t age_ns = std::max<std::int64_t>(
          0, std::max(stamp_ns - other.t_ns, received_ns - other.received_ns));
      const double reach_m = p_.growth_speed_m_per_s * static_cast<double>(age_ns) * 1e-9;
      Footprint f;
      if (footprint_of(other, centre_B(c), f, reach_m) &&
          clears(f, other.clear_z.data(), static_cast<std::size_t>(other.c.width_px)))
        return true;
    }
    return false;
  };
  if (cam != nullptr) {
    s.cut = true;
    clearing_depths(*cam, depth_z, robot);
    for (std::size_t c = 0; c < n; ++c) {
      if (r_[c] != 1 || (visible_[c] & bit) == 0)
        continue;
      ++s.tested;
      if (clears(cam->footprint[c], cam->clear_z.data(), width)) {
        r_[c] = 2;
        removed_.push_back(c);
        ++s.cleared;
      }
    }
  }
  const std::size_t removed = removed_.size();
  if (cam != nullptr) {
    cam->has_evidence = true;
    cam->t_ns = stamp_ns;
    cam->received_ns = received_ns;
  }
  for (std::size_t q = 0; q < removed; ++q) {
    const std::size_t c = removed_[q];
    const std::int64_t i = static_cast<std::int64_t>(c) % nx_;
    const std::int64_t j = (static_cast<std::int64_t>(c) / nx_) % ny_;
    const std::int64_t k = static_cast<std::int64_t>(c) / (nx_ * ny_);
    for (std::int64_t dk = -1; dk <= 1; ++dk)
      for (std::int64_t dj = -1; dj <= 1; ++dj)
        for (std::int64_t di = -1; di <= 1; ++di) {
          if (i + di < 0 || j + dj < 0 || k + dk < 0 || i + di >= nx_ || j + dj >= ny_ ||
              k + dk >= nz_)
            continue;
          const std::size_t m = index(i + di, j + dj, k + dk);
          if (r_[m] != 0 || space_[m] == 0)
            continue;
          ++s.tested;
          if (free_now(m) || (current && free_before(m))) {
            r_[m] = 2;  // seen free: settled for this frame
            removed_.push_back(m);
          } else {
            r_[m] = 1;
          }
        }
  }
  for (const std::size_t c : removed_)
    r_[c] = 0;
  // 5. People in view are where they are.
  for (const Voxel& v : occupied) {
    std::size_t c = 0;
    if (cell_of(v.c_B, c)) {
      r_[c] = 1;
      occupied_[c] = 1;
    }
  }
  emit(s, robot_now.empty() ? robot : robot_now, excluded);
  for (const Voxel& v : occupied) {
    std::size_t c = 0;
    if (cell_of(v.c_B, c))
      occupied_[c] = 0;
  }
  for (std::size_t c = 0; c < n; ++c)
    s.possible += r_[c];
  s.surface = surface_.size();
  return s;
}

void UnseenSpace::emit(UnseenStats& s, std::span<const CapsuleB> robot,
                       const ZoneB* excluded) noexcept {
  // E = D_1(R): a person may be up to the budget (under an edge) beyond a box of R, so within
  // the boxes of its 26-neighbourhood. Its surface (a 26-neighbour outside E, or the grid's
  // border) seeds the pocket search, and what is left of it goes to the map.
  const std::size_t n = r_.size();
  std::copy(r_.begin(), r_.end(), emit_.begin());
  dilate(emit_, 1);
  for (std::size_t c = 0; c < n; ++c)
    emit_[c] &= space_[c];
  // The map leaves out the voxels in the operator zone while guiding: the zone is a hole in E,
  // so that E's surface runs round it (review: E's inside beyond the zone had no voxel).
  if (excluded != nullptr) {
    const double r = excluded->radius_m;
    const Eigen::Vector3d g_lo = (excluded->c_B.array() - r) / p_.voxel_size_m;
    const Eigen::Vector3d g_hi = (excluded->c_B.array() + r) / p_.voxel_size_m;
    if (std::isfinite(g_lo.sum() + g_hi.sum())) {
      const auto first = [&](double g, int a) {
        return std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor(g)) - lo_[a]);
      };
      const auto last = [&](double g, int a, std::int64_t size) {
        return std::min<std::int64_t>(size - 1, static_cast<std::int64_t>(std::floor(g)) - lo_[a]);
      };
      for (std::int64_t k = first(g_lo.z(), 2); k <= last(g_hi.z(), 2, nz_); ++k)
        for (std::int64_t j = first(g_lo.y(), 1); j <= last(g_hi.y(), 1, ny_); ++j)
          for (std::int64_t i = first(g_lo.x(), 0); i <= last(g_hi.x(), 0, nx_); ++i) {
            const std::size_t c = index(i, j, k);
            if ((centre_B(c) - excluded->c_B).squaredNorm() <= r * r)
              emit_[c] = 0;
          }
    }
  }
  for (std::size_t c = 0; c < n; ++c)
    not_r_[c] = static_cast<std::uint8_t>(emit_[c] ^ 1u);
  dilate(not_r_, 1);
  surface_cells_.clear();
  for (std::int64_t k = 0; k < nz_; ++k)
    for (std::int64_t j = 0; j < ny_; ++j) {
      const bool border_row = k == 0 || j == 0 || k == nz_ - 1 || j == ny_ - 1;
      const std::size_t o = index(0, j, k);
      for (std::int64_t i = 0; i < nx_; ++i) {
        const std::size_t c = o + static_cast<std::size_t>(i);
        if (emit_[c] != 0 && (not_r_[c] != 0 || border_row || i == 0 || i == nx_ - 1))
          surface_cells_.push_back(c);
      }
    }
  clear_pockets(s);
  surface_.clear();
  const auto key_of = [&](std::size_t c) {
    const std::int64_t i = static_cast<std::int64_t>(c) % nx_;
    const std::int64_t j = (static_cast<std::int64_t>(c) / nx_) % ny_;
    const std::int64_t k = static_cast<std::int64_t>(c) / (nx_ * ny_);
    return voxel_key(i + lo_.x(), j + lo_.y(), k + lo_.z());
  };
  for (const std::size_t c : surface_cells_) {
    if (emit_[c] != 0 && occupied_[c] == 0)
      surface_.push_back(key_of(c));
  }
  // A robot outside E is nearest to it at its surface; one whose axis runs inside E (a link in
  // unseen space) is not: the cells of E its axis passes through go too, at distance 0. Between
  // frames the robot reaches E's inside only across its surface, which the law sees coming.
  const double step = 0.5 * p_.voxel_size_m;
  for (const CapsuleB& cap : robot) {
    const double length = (cap.b - cap.a).norm();
    const int samples = std::min(100000, 1 + static_cast<int>(std::ceil(length / step)));
    std::size_t last = std::numeric_limits<std::size_t>::max();
    for (int q = 0; q <= samples; ++q) {
      const Eigen::Vector3d p = cap.a + (cap.b - cap.a) * (static_cast<double>(q) / samples);
      std::size_t c = 0;
      if (!cell_of(p, c) || c == last || emit_[c] == 0 || not_r_[c] != 0)
        continue;  // outside the grid or E, or on E's surface (already there)
      last = c;
      surface_.push_back(key_of(c));
    }
  }
}

void UnseenSpace::clear_pockets(UnseenStats& s) noexcept {
  // Bounded searches over E from its surface: a part that grows to a person's volume, or
  // reaches someone in view or an open face, is kept whole; a smaller one cannot hold a person
  // (a body is connected, in view where occupied, otherwise within E) and leaves R.
  const double e = p_.voxel_size_m;
  const std::size_t most = pocket_cells_;
  if (visit_stamp_ >= std::numeric_limits<std::uint32_t>::max() - (surface_cells_.size() + 4)) {
    std::fill(visit_.begin(), visit_.end(), 0u);
    visit_stamp_ = 0;
  }
  const std::uint32_t keep = ++visit_stamp_;
  for (const std::size_t seed : surface_cells_) {
    if (emit_[seed] == 0 || visit_[seed] == keep)
      continue;
    const std::uint32_t searching = ++visit_stamp_;
    queue_.clear();
    queue_.push_back(seed);
    visit_[seed] = searching;
    bool kept = false;
    for (std::size_t head = 0; head < queue_.size() && !kept; ++head) {
      const std::size_t c = queue_[head];
      const std::int64_t i = static_cast<std::int64_t>(c) % nx_;
      const std::int64_t j = (static_cast<std::int64_t>(c) / nx_) % ny_;
      const std::int64_t k = static_cast<std::int64_t>(c) / (nx_ * ny_);
      if (occupied_[c] != 0 || open_m_[c] <= e) {
        kept = true;
        break;
      }
      // Outside the grid is outside the volume: people come from there through open faces only.
      for (std::int64_t dk = -1; dk <= 1 && !kept; ++dk)
        for (std::int64_t dj = -1; dj <= 1 && !kept; ++dj)
          for (std::int64_t di = -1; di <= 1 && !kept; ++di) {
            if (i + di < 0 || j + dj < 0 || k + dk < 0 || i + di >= nx_ || j + dj >= ny_ ||
                k + dk >= nz_)
              continue;
            const std::size_t nc = index(i + di, j + dj, k + dk);
            if (emit_[nc] == 0 || visit_[nc] == searching)
              continue;
            if (visit_[nc] == keep || queue_.size() >= most) {
              kept = true;
              break;
            }
            visit_[nc] = searching;
            queue_.push_back(nc);
          }
    }
    kept = kept || queue_.size() >= most;  // as large as a person: kept (review: was cleared)
    for (const std::size_t c : queue_) {
      if (kept) {
        visit_[c] = keep;
      } else {
        s.pockets += r_[c];
        r_[c] = 0;
        emit_[c] = 0;
      }
    }
  }
}

std::span<const std::int64_t> UnseenSpace::surface_keys() const noexcept {
  return surface_;
}

bool UnseenSpace::possibly_occupied(const Eigen::Vector3d& p_B) const noexcept {
  std::size_t c = 0;
  return cell_of(p_B, c) && (timed_ ? emit_[c] : r_[c]) != 0;
}

bool UnseenSpace::reachable(const Eigen::Vector3d& p_B) const noexcept {
  std::size_t c = 0;
  return cell_of(p_B, c) && r_[c] != 0;
}

bool UnseenSpace::visible_to(std::size_t camera, const Eigen::Vector3d& p_B) const noexcept {
  std::size_t c = 0;
  return camera < cameras_.size() && cell_of(p_B, c) && (visible_[c] >> camera & 1u) != 0;
}

UnseenSpace::Coverage UnseenSpace::coverage() const noexcept {
  Coverage c;
  for (std::size_t i = 0; i < space_.size(); ++i) {
    if (space_[i] == 0)
      continue;
    ++c.space;
    const int cameras = std::popcount(static_cast<unsigned>(visible_[i]));
    c.seen += cameras >= 1 ? 1 : 0;
    c.seen_twice += cameras >= 2 ? 1 : 0;
  }
  return c;
}

std::size_t UnseenSpace::possible_count() const noexcept {
  std::size_t n = 0;
  for (std::uint8_t v : r_)
    n += v;
  return n;
}

}  // namespace cobot_guard
