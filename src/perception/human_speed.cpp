#include "perception/human_speed.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "perception/geometry.hpp"

namespace cobot_guard {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::size_t table_size_for(std::size_t n) noexcept {
  std::size_t s = 16;
  while (s < 2 * n + 1)
    s *= 2;
  return s;
}

std::size_t slot_of(std::int64_t k, std::size_t size) noexcept {
  const auto h = static_cast<std::uint64_t>(k) * 0x9E3779B97F4A7C15ull;
  return static_cast<std::size_t>(h >> 32) & (size - 1);
}

/// The fit of d_j = a + b t_j (t relative to the newest frame [s]).
HumanSpeedEstimate fit(const double* t, const double* d, std::size_t m, double k) noexcept {
  HumanSpeedEstimate e;
  if (m < 3)
    return e;
  double tm = 0.0, dm = 0.0;
  for (std::size_t j = 0; j < m; ++j) {
    tm += t[j];
    dm += d[j];
  }
  tm /= static_cast<double>(m);
  dm /= static_cast<double>(m);
  double stt = 0.0, std_ = 0.0;
  for (std::size_t j = 0; j < m; ++j) {
    stt += (t[j] - tm) * (t[j] - tm);
    std_ += (t[j] - tm) * (d[j] - dm);
  }
  if (!(stt > 0.0))
    return e;
  const double b = std_ / stt;
  double rss = 0.0;
  for (std::size_t j = 0; j < m; ++j) {
    const double r = d[j] - (dm + b * (t[j] - tm));
    rss += r * r;
  }
  const double se = std::sqrt(rss / static_cast<double>(m - 2) / stt);
  e.approach_m_per_s = -b;
  e.upper_m_per_s = -b + k * se;
  e.frames = m;
  e.known = std::isfinite(e.upper_m_per_s);
  return e;
}

}  // namespace

void HumanSpeedTracker::KeyTable::reset() noexcept {
  if (++generation == 0) {  // wrapped: stamps of 2^32 frames ago would match again
    std::fill(stamp.begin(), stamp.end(), 0u);
    generation = 1;
  }
}

void HumanSpeedTracker::KeyTable::put(std::int64_t k, std::uint32_t v) noexcept {
  const std::size_t n = key.size();
  for (std::size_t s = slot_of(k, n);; s = (s + 1) & (n - 1)) {
    if (stamp[s] != generation || key[s] == k) {
      stamp[s] = generation;
      key[s] = k;
      value[s] = v;
      return;
    }
  }
}

std::uint32_t HumanSpeedTracker::KeyTable::find(std::int64_t k) const noexcept {
  const std::size_t n = key.size();
  for (std::size_t s = slot_of(k, n);; s = (s + 1) & (n - 1)) {
    if (stamp[s] != generation)
      return kNone;
    if (key[s] == k)
      return value[s];
  }
}

HumanSpeedTracker::HumanSpeedTracker(const HumanSpeedParams& params, std::size_t max_voxels)
    : params_(params),
      max_voxels_(max_voxels),
      ring_(std::max<std::size_t>(params.window_frames, 3)) {
  for (Frame& f : ring_) {
    f.c_B.reserve(max_voxels);
    f.reps.reserve(max_voxels);
    f.cluster.reserve(max_voxels);
    f.pred.reserve(max_voxels);
    f.size.reserve(max_voxels);
    f.inherited.reserve(max_voxels);
    f.upper.reserve(max_voxels);
  }
  const std::size_t slots = table_size_for(max_voxels);
  for (KeyTable& t : tables_) {
    t.key.assign(slots, 0);
    t.value.assign(slots, 0);
    t.stamp.assign(slots, 0);
  }
  parent_.resize(max_voxels);
  label_.resize(max_voxels);
  links_.reserve(max_voxels);
  touches_cur_.resize(max_voxels);
  dmin_.resize(ring_.size() * max_voxels);
  people_.reserve(max_voxels);
  box_lo_.resize(max_voxels);
  box_hi_.resize(max_voxels);
  people_of_patch_.reserve(max_voxels);
  patch_.reserve(max_voxels);
  for (int dx = 0; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        if (dx > 0 || dy > 0 || (dy == 0 && dz > 0))
          forward_.push_back({dx, dy, dz});
      }
    }
  }
}

HumanSpeedTracker::Cell HumanSpeedTracker::coarse_of(const Eigen::Vector3d& c_B) const noexcept {
  const double v = params_.voxel_size_m;
  // Floor division by 2 (an arithmetic shift floors negative indices too).
  return {std::llround(c_B.x() / v - 0.5) >> 1, std::llround(c_B.y() / v - 0.5) >> 1,
          std::llround(c_B.z() / v - 0.5) >> 1};
}

void HumanSpeedTracker::unite(std::uint32_t i, std::uint32_t j) noexcept {
  const std::uint32_t a = find_root(i), b = find_root(j);
  if (a != b)
    parent_[std::max(a, b)] = std::min(a, b);
}

std::uint32_t HumanSpeedTracker::find_root(std::uint32_t i) noexcept {
  while (parent_[i] != i) {
    parent_[i] = parent_[parent_[i]];  // path halving
    i = parent_[i];
  }
  return i;
}

void HumanSpeedTracker::segment(Frame& f) noexcept {
  // On the coarse grid (cells of 2 x 2 x 2 voxels): the voxels of one cell are one person, and
  // so are those of adjacent cells. Voxels whose indices differ by at most 2 on every axis are
  // in the same or adjacent cells; a cell's first voxel stands for it in the table.
  KeyTable& table = tables_[latest_table_];
  table.reset();
  f.reps.clear();
  const auto n = static_cast<std::uint32_t>(f.c_B.size());
  for (std::uint32_t i = 0; i < n; ++i) {
    parent_[i] = i;
    const Cell c = coarse_of(f.c_B[i]);
    const std::int64_t k = voxel_key(c.x, c.y, c.z);
    const std::uint32_t r = table.find(k);
    if (r == kNone) {
      table.put(k, i);
      f.reps.push_back(i);
    } else {
      unite(i, r);
    }
  }
  // Each cell with its 13 neighbours that come after in (x, y, z) order: every pair once.
  for (const std::uint32_t i : f.reps) {
    const Cell c = coarse_of(f.c_B[i]);
    for (const std::array<int, 3>& o : forward_) {
      const std::uint32_t j = table.find(voxel_key(c.x + o[0], c.y + o[1], c.z + o[2]));
      if (j != kNone)
        unite(i, j);
    }
  }
  f.cluster.resize(n);
  f.size.clear();
  std::uint32_t clusters = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t r = find_root(i);
    if (r == i) {
      label_[i] = clusters++;
      f.size.push_back(0);
    }
    f.cluster[i] = label_[r];  // a root has the smallest index of its set: labelled first
    ++f.size[f.cluster[i]];
  }
  f.clusters = clusters;
  f.pred.assign(clusters, -1);
  f.inherited.assign(clusters, -kInf);
  f.upper.assign(clusters, kInf);
}

void HumanSpeedTracker::associate(const Frame& prev, Frame& f) noexcept {
  const KeyTable& table = tables_[1 - latest_table_];
  const std::size_t min_size = params_.min_person_voxels;
  links_.clear();
  bool full = false;
  // Cells come in key order: neighbours mostly repeat the last overlap, skipped at once.
  std::uint64_t last = ~std::uint64_t{0};
  // Cell by cell: a cell of this frame overlaps the previous frame's cells next to it.
  for (std::size_t r = 0; r < f.reps.size() && !full; ++r) {
    const std::uint32_t i = f.reps[r];
    const std::uint32_t c = f.cluster[i];
    if (f.size[c] < min_size)
      continue;
    const Cell k = coarse_of(f.c_B[i]);
    for (int dx = -1; dx <= 1 && !full; ++dx) {
      for (int dy = -1; dy <= 1 && !full; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const std::uint32_t j = table.find(voxel_key(k.x + dx, k.y + dy, k.z + dz));
          if (j == kNone || prev.size[prev.cluster[j]] < min_size)
            continue;
          const std::uint64_t link = std::uint64_t{c} << 32 | prev.cluster[j];
          if (link == last)
            continue;
          if (links_.size() == links_.capacity()) {
            full = true;
            break;
          }
          links_.push_back(last = link);
        }
      }
    }
  }
  if (full) {  // overlaps beyond the buffer: nobody's track is known to continue
    std::fill(f.inherited.begin(), f.inherited.end(), kInf);
    return;
  }
  std::sort(links_.begin(), links_.end());
  links_.erase(std::unique(links_.begin(), links_.end()), links_.end());
  // Each previous cluster's heir: the largest of the clusters it overlaps now (a split leaves
  // the person's track to the larger part; the smaller ones start tracks of their own).
  std::uint32_t* heir = touches_cur_.data();
  std::fill_n(heir, prev.clusters, kNone);
  for (const std::uint64_t l : links_) {
    const auto c = static_cast<std::uint32_t>(l >> 32);
    const auto p = static_cast<std::uint32_t>(l & 0xffffffffu);
    if (heir[p] == kNone || f.size[c] > f.size[heir[p]])
      heir[p] = c;
  }
  // Links come grouped by cluster: a cluster continues the largest previous cluster whose heir
  // it is; one that overlaps several (a merge: a fast person who joins a slow one) keeps all
  // their speeds as its floor; a part split off keeps its person's.
  for (std::size_t a = 0; a < links_.size();) {
    const auto c = static_cast<std::uint32_t>(links_[a] >> 32);
    std::size_t b = a;
    std::int32_t best = -1;
    for (; b < links_.size() && (links_[b] >> 32) == c; ++b) {
      const auto p = static_cast<std::uint32_t>(links_[b] & 0xffffffffu);
      if (heir[p] == c && (best < 0 || prev.size[p] > prev.size[static_cast<std::size_t>(best)]))
        best = static_cast<std::int32_t>(p);
    }
    f.pred[c] = best;
    double floor = best >= 0 ? prev.inherited[static_cast<std::size_t>(best)] : -kInf;
    // A merge keeps every parent's speed, the continued one's too: the merged person's nearest
    // part may be the slower one from now on.
    const bool merge = b - a > 1;
    for (std::size_t k = a; k < b; ++k) {
      const auto p = static_cast<std::uint32_t>(links_[k] & 0xffffffffu);
      if (merge || static_cast<std::int32_t>(p) != best)
        floor = std::max(floor, prev.upper[p]);
    }
    f.inherited[c] = floor;
    a = b;
  }
}

void HumanSpeedTracker::add_frame(std::int64_t t_ns, std::span<const Voxel> voxels) noexcept {
  const bool had_prev = count_ > 0;
  const std::size_t prev_index = (next_ + ring_.size() - 1) % ring_.size();
  Frame& f = ring_[next_];
  f.t_ns = t_ns;
  f.c_B.clear();
  f.overflow = voxels.size() > max_voxels_;
  f.clusters = 0;
  f.cluster.clear();
  f.size.clear();
  f.pred.clear();
  f.inherited.clear();
  f.upper.clear();
  latest_table_ = 1 - latest_table_;
  if (!f.overflow) {
    for (const Voxel& v : voxels)
      f.c_B.push_back(v.c_B);
    segment(f);
    const Frame& prev = ring_[prev_index];
    const bool continues = had_prev && !prev.overflow &&
                           static_cast<double>(t_ns - prev.t_ns) * 1e-9 <= params_.max_gap_s &&
                           t_ns > prev.t_ns;
    if (continues)
      associate(prev, f);
  } else {
    tables_[latest_table_].reset();  // nothing to find in an overflowed frame
  }
  next_ = (next_ + 1) % ring_.size();
  count_ = std::min(count_ + 1, ring_.size());
  people_.clear();
  estimated_ = false;
}

void HumanSpeedTracker::clear() noexcept {
  count_ = 0;
  people_.clear();
  estimated_ = false;
  tables_[latest_table_].reset();
}

HumanSpeedEstimate HumanSpeedTracker::estimate(std::span<const CapsuleB> robot) noexcept {
  HumanSpeedEstimate summary;
  people_.clear();
  estimated_ = true;
  if (count_ == 0)
    return summary;
  const std::size_t cap = ring_.size();
  const std::size_t latest = (next_ + cap - 1) % cap;
  Frame& L = ring_[latest];
  if (L.overflow || L.clusters == 0)
    return summary;
  // Each kept frame's nearest distance per cluster, against the robot as it is now.
  const std::size_t m =
      std::min(count_, params_.window_frames < 3 ? std::size_t{3} : params_.window_frames);
  for (std::size_t back = 0; back < std::min(m, cap); ++back) {
    const Frame& f = ring_[(latest + cap - back) % cap];
    double* d = dmin_.data() + back * max_voxels_;
    std::fill_n(d, f.clusters, kInf);
    for (std::size_t i = 0; i < f.c_B.size(); ++i) {
      const Eigen::Vector3d& c = f.c_B[i];
      double best = d[f.cluster[i]];
      for (const CapsuleB& cap_ : robot)
        best = std::min(best, (c - closest_on_segment(cap_.a, cap_.b, c)).norm() - cap_.radius_m);
      d[f.cluster[i]] = best;
    }
  }
  summary.known = !robot.empty();
  summary.frames = std::numeric_limits<std::size_t>::max();
  std::array<double, 64> t{}, d{};
  for (std::size_t c = 0; c < L.clusters; ++c) {
    // The track back through its frames, oldest first in the arrays.
    std::size_t k = 0;
    std::int32_t idx = static_cast<std::int32_t>(c);
    std::array<std::int32_t, 64> chain{};
    for (std::size_t back = 0; back < std::min({m, cap, chain.size()}) && idx >= 0; ++back) {
      chain[k++] = idx;
      idx = ring_[(latest + cap - back) % cap].pred[static_cast<std::size_t>(idx)];
    }
    for (std::size_t j = 0; j < k; ++j) {
      const std::size_t back = k - 1 - j;
      const Frame& f = ring_[(latest + cap - back) % cap];
      t[j] = static_cast<double>(f.t_ns - L.t_ns) * 1e-9;
      d[j] = dmin_[back * max_voxels_ + static_cast<std::size_t>(chain[back])];
    }
    HumanSpeedEstimate e =
        robot.empty() ? HumanSpeedEstimate{} : fit(t.data(), d.data(), k, params_.confidence_k);
    const double inherited = L.inherited[c];
    if (L.size[c] < params_.min_person_voxels || inherited == kInf)
      e.known = false;
    if (e.known) {
      e.upper_m_per_s = std::max(e.upper_m_per_s, inherited);
    } else {
      // No fit yet: the floor it inherited, for a caller whose fallback may be slower.
      e.approach_m_per_s = 0.0;
      e.upper_m_per_s = inherited < kInf && inherited > -kInf ? inherited : 0.0;
    }
    // What a merge or split passes on: the track's speed, or its floor while it has no fit.
    L.upper[c] = e.known ? e.upper_m_per_s : (inherited > -kInf ? inherited : kInf);
    people_.push_back(e);
  }
  attach_patches(L);
  for (const HumanSpeedEstimate& e : people_) {
    summary.known = summary.known && e.known;
    if (e.known) {
      summary.upper_m_per_s = std::max(summary.upper_m_per_s, e.upper_m_per_s);
      summary.approach_m_per_s = std::max(summary.approach_m_per_s, e.approach_m_per_s);
    }
    summary.frames = std::min(summary.frames, e.frames);
  }
  return summary;
}

void HumanSpeedTracker::attach_patches(const Frame& L) noexcept {
  // Each person's box, grown by attach_m.
  const std::size_t min_size = params_.min_person_voxels;
  const Eigen::Vector3d grow = Eigen::Vector3d::Constant(params_.attach_m);
  for (std::size_t c = 0; c < L.clusters; ++c) {
    box_lo_[c] = Eigen::Vector3d::Constant(kInf);
    box_hi_[c] = Eigen::Vector3d::Constant(-kInf);
  }
  for (std::size_t i = 0; i < L.c_B.size(); ++i) {
    const std::uint32_t c = L.cluster[i];
    box_lo_[c] = box_lo_[c].cwiseMin(L.c_B[i]);
    box_hi_[c] = box_hi_[c].cwiseMax(L.c_B[i]);
  }
  people_of_patch_.assign(L.clusters, 0u);
  patch_.assign(L.clusters, HumanSpeedEstimate{});
  for (std::size_t i = 0; i < L.c_B.size(); ++i) {
    const std::uint32_t c = L.cluster[i];
    if (L.size[c] >= min_size)
      continue;
    for (std::size_t k = 0; k < L.clusters; ++k) {
      if (L.size[k] < min_size || (L.c_B[i].array() < (box_lo_[k] - grow).array()).any() ||
          (L.c_B[i].array() > (box_hi_[k] + grow).array()).any())
        continue;
      // Near person k: the patch is as fast as the fastest person it is near, unknown if one
      // of them is.
      HumanSpeedEstimate& p = patch_[c];
      const HumanSpeedEstimate& e = people_[k];
      if (people_of_patch_[c]++ == 0) {
        p = e;
      } else if (!e.known || !p.known) {
        p.known = false;
        p.upper_m_per_s = std::max(p.upper_m_per_s, e.upper_m_per_s);
      } else if (e.upper_m_per_s > p.upper_m_per_s) {
        p = e;
      }
    }
  }
  for (std::size_t c = 0; c < L.clusters; ++c) {
    if (L.size[c] < min_size && people_of_patch_[c] > 0)
      people_[c] = patch_[c];
  }
}

HumanSpeedEstimate HumanSpeedTracker::person_at(const Eigen::Vector3d& p_B) const noexcept {
  HumanSpeedEstimate out;
  if (!estimated_ || people_.empty())
    return out;
  const double v = params_.voxel_size_m, eps = 1e-6;
  const KeyTable& table = tables_[latest_table_];
  const Frame& L = ring_[(next_ + ring_.size() - 1) % ring_.size()];
  std::int64_t lo[3], hi[3];  // the cells of the voxels whose closed box holds p_B
  for (int a = 0; a < 3; ++a) {
    lo[a] = static_cast<std::int64_t>(std::floor(p_B[a] / v - eps)) >> 1;
    hi[a] = static_cast<std::int64_t>(std::floor(p_B[a] / v + eps)) >> 1;
  }
  bool found = false;
  for (std::int64_t x = lo[0]; x <= hi[0]; ++x) {
    for (std::int64_t y = lo[1]; y <= hi[1]; ++y) {
      for (std::int64_t z = lo[2]; z <= hi[2]; ++z) {
        const std::uint32_t i = table.find(voxel_key(x, y, z));
        if (i == kNone)
          continue;
        const HumanSpeedEstimate& e = people_[L.cluster[i]];
        if (!e.known)
          return HumanSpeedEstimate{};
        if (!found || e.upper_m_per_s > out.upper_m_per_s)
          out = e;
        found = true;
      }
    }
  }
  return out;
}

std::size_t HumanSpeedTracker::people() const noexcept {
  return people_.size();
}

const HumanSpeedEstimate& HumanSpeedTracker::person(std::size_t k) const noexcept {
  return people_[k];
}

}  // namespace cobot_guard
