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

/// The fit of d_j = a + b t_j (t relative to the newest frame [s]). The residuals' spread is
/// taken as at least half an edge, the largest error of rounding a distance to the voxel grid:
/// on a solid surface the rounded distances can lie exactly on a line slower than the body
/// (second review: 2.40 m/s for 2.6 with no spread; with the rounding's RMS, edge / sqrt(12),
/// still 2.57 in 33 of 200 fits).
HumanSpeedEstimate fit(const double* t, const double* d, std::size_t m, double k,
                       double voxel_m) noexcept {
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
  const double s2 = std::max(rss / static_cast<double>(m - 2), 0.25 * voxel_m * voxel_m);
  const double se = std::sqrt(s2 / stt);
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

HumanSpeedTracker::HumanSpeedTracker(const HumanSpeedParams& params, std::size_t max_voxels,
                                     std::size_t links)
    : params_(params),
      max_voxels_(max_voxels),
      links_count_(std::clamp<std::size_t>(links, 1, 64)),
      ring_(std::max<std::size_t>(params.window_frames, 3)) {
  for (Frame& f : ring_)
    f.each_vector([&](auto& v) { v.reserve(max_voxels); });
  const std::size_t slots = table_size_for(max_voxels);
  for (KeyTable& t : tables_) {
    t.key.assign(slots, 0);
    t.value.assign(slots, 0);
    t.stamp.assign(slots, 0);
  }
  parent_.resize(max_voxels);
  label_.resize(max_voxels);
  links_.reserve(2 * max_voxels);
  parents_.resize(max_voxels);
  children_.resize(max_voxels);
  link_used_.assign(links_count_, false);
  dist_.resize(ring_.size() * (kMaxPeople + kMaxPatches) * links_count_);
  est_.resize((kMaxPeople + kMaxPatches) * links_count_);
  box_lo_.resize(kMaxPeople + kMaxPatches);
  box_hi_.resize(kMaxPeople + kMaxPatches);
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

std::uint32_t HumanSpeedTracker::find_root(std::uint32_t i) noexcept {
  while (parent_[i] != i) {
    parent_[i] = parent_[parent_[i]];  // path halving
    i = parent_[i];
  }
  return i;
}

void HumanSpeedTracker::unite(std::uint32_t i, std::uint32_t j) noexcept {
  const std::uint32_t a = find_root(i), b = find_root(j);
  if (a != b)
    parent_[std::max(a, b)] = std::min(a, b);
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
  f.cells.clear();
  std::uint32_t clusters = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t r = find_root(i);
    if (r == i) {
      label_[i] = clusters++;
      f.size.push_back(0);
      f.cells.push_back(0);
    }
    f.cluster[i] = label_[r];  // a root has the smallest index of its set: labelled first
    ++f.size[f.cluster[i]];
  }
  for (const std::uint32_t i : f.reps)
    ++f.cells[f.cluster[i]];
  f.clusters = clusters;
  f.slot.assign(clusters, kNoSlot);
  // Slots largest first (a person is hundreds of voxels: clutter does not take their slot).
  std::uint32_t* order = children_.data();
  for (std::uint32_t c = 0; c < clusters; ++c)
    order[c] = c;
  std::sort(order, order + clusters, [&](std::uint32_t a, std::uint32_t b) {
    return f.size[a] != f.size[b] ? f.size[a] > f.size[b] : a < b;
  });
  std::size_t people = 0, patches = 0;
  for (std::uint32_t k = 0; k < clusters; ++k) {
    const std::uint32_t c = order[k];
    if (f.size[c] >= params_.min_person_voxels) {
      if (people < kMaxPeople)
        f.slot[c] = static_cast<std::uint16_t>(people++);
    } else if (patches < kMaxPatches) {
      f.slot[c] = static_cast<std::uint16_t>(kMaxPeople + patches++);
    }
  }
  f.pred.assign(clusters, -1);
  f.inherited.assign(clusters, -kInf);
  f.doomed.assign(clusters, 0);
  f.tmp_floor.assign(clusters, -kInf);
  f.tmp_left.assign(clusters, 0);
  f.pass.assign(clusters, -kInf);
  f.pass_doomed.assign(clusters, 1);  // until estimate() says otherwise
  f.frame_floor = 0.0;
}

void HumanSpeedTracker::associate(const Frame& prev, Frame& f) noexcept {
  const KeyTable& table = tables_[1 - latest_table_];
  const auto person = [](const Frame& fr, std::uint32_t c) { return fr.slot[c] < kMaxPeople; };
  const auto slotted = [](const Frame& fr, std::uint32_t c) { return fr.slot[c] != kNoSlot; };
  // The slotless of this frame are unknown with the previous frame's largest speed as floor.
  for (std::size_t p = 0; p < prev.clusters; ++p) {
    if (prev.pass[p] > f.frame_floor)
      f.frame_floor = prev.pass[p];
  }
  f.frame_floor = std::max(f.frame_floor, prev.frame_floor);
  links_.clear();
  bool full = false;
  // Cell by cell: each previous person or patch in a cell next to it, once per cell.
  for (std::size_t r = 0; r < f.reps.size() && !full; ++r) {
    const std::uint32_t i = f.reps[r];
    const std::uint32_t c = f.cluster[i];
    if (!slotted(f, c))
      continue;
    const Cell k = coarse_of(f.c_B[i]);
    std::array<std::uint32_t, 27> seen{};
    std::size_t n_seen = 0;
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const std::uint32_t j = table.find(voxel_key(k.x + dx, k.y + dy, k.z + dz));
          if (j == kNone || !slotted(prev, prev.cluster[j]))
            continue;
          const std::uint32_t p = prev.cluster[j];
          if (std::find(seen.begin(), seen.begin() + static_cast<std::ptrdiff_t>(n_seen), p) ==
              seen.begin() + static_cast<std::ptrdiff_t>(n_seen))
            seen[n_seen++] = p;
        }
      }
    }
    for (std::size_t s = 0; s < n_seen && !full; ++s) {
      if (links_.size() == links_.capacity())
        full = true;
      else
        links_.push_back(std::uint64_t{c} << 32 | seen[s]);
    }
  }
  if (full) {  // overlaps beyond the buffer: nobody's track is known to continue
    std::fill(f.doomed.begin(), f.doomed.end(), std::uint8_t{1});
    std::fill(f.inherited.begin(), f.inherited.end(), f.frame_floor);
    return;
  }
  // Sorted, a run of equal links counts the cells of c that touch p.
  std::sort(links_.begin(), links_.end());
  // parents_: each person's previous people; children_: each previous person's people now,
  // and (high half) its people and patches now.
  std::fill_n(parents_.begin(), f.clusters, 0u);
  std::fill_n(children_.begin(), prev.clusters, 0u);
  for (std::size_t a = 0; a < links_.size(); ++a) {
    if (a > 0 && links_[a] == links_[a - 1])
      continue;
    const auto c = static_cast<std::uint32_t>(links_[a] >> 32);
    const auto p = static_cast<std::uint32_t>(links_[a] & 0xffffffffu);
    if (!person(prev, p))
      continue;
    if (person(f, c)) {
      ++parents_[c];
      ++children_[p];
    }
    children_[p] += 1u << 16;
  }
  const auto window = static_cast<std::uint8_t>(std::min<std::size_t>(params_.window_frames, 64));
  for (std::size_t a = 0; a < links_.size();) {
    const auto c = static_cast<std::uint32_t>(links_[a] >> 32);
    std::size_t b = a;
    std::int32_t best = -1;
    double floor = -kInf, from_patches = -kInf;
    bool doomed = false;
    while (b < links_.size() && (links_[b] >> 32) == c) {
      const auto p = static_cast<std::uint32_t>(links_[b] & 0xffffffffu);
      std::size_t e = b;
      while (e < links_.size() && links_[e] == links_[b])
        ++e;
      if (person(prev, p)) {
        const std::size_t touching = e - b;  // c's cells next to p's
        const std::size_t smaller = std::min(f.cells[c], prev.cells[p]);
        if (parents_[c] == 1 && (children_[p] & 0xffffu) == 1 && 2 * touching >= smaller)
          best = static_cast<std::int32_t>(p);  // one to one, substantially: they walked on
        floor = std::max(floor, prev.pass[p]);
        doomed = doomed || prev.pass_doomed[p] != 0;
      } else {
        from_patches = std::max(from_patches, prev.pass[p]);  // a patch that joined or grew
      }
      b = e;
    }
    a = b;
    if (!person(f, c))
      continue;  // patches have no track
    f.pred[c] = best;
    if (best >= 0) {
      // Walked on: its own floors. A patch split off (its history's nearest part may be gone)
      // or joined: the speed it had, for a window.
      const auto q = static_cast<std::size_t>(best);
      f.inherited[c] = prev.inherited[q];
      f.doomed[c] = prev.doomed[q];
      f.tmp_floor[c] = prev.tmp_left[q] > 1 ? prev.tmp_floor[q] : -kInf;
      f.tmp_left[c] = prev.tmp_left[q] > 1 ? static_cast<std::uint8_t>(prev.tmp_left[q] - 1) : 0;
      double tmp = from_patches;
      if ((children_[q] >> 16) > 1)
        tmp = std::max(tmp, prev.pass[q]);
      if (tmp > -kInf) {
        f.tmp_floor[c] = std::max(f.tmp_floor[c], tmp);
        f.tmp_left[c] = window;
      }
    } else {
      // A new track born of others (a merge, a part of a split, next to somebody gone): the
      // largest speed of the people it came from while it lasts, unknown while it lasts if one
      // had no speed at all; of the patches it grew from, for a window.
      f.inherited[c] = floor;
      f.doomed[c] = doomed ? 1 : 0;
      if (from_patches > -kInf) {
        f.tmp_floor[c] = from_patches;
        f.tmp_left[c] = window;
      }
    }
  }
}

void HumanSpeedTracker::add_frame(std::int64_t t_ns, std::span<const Voxel> voxels) noexcept {
  const bool had_prev = count_ > 0;
  const std::size_t prev_index = (next_ + ring_.size() - 1) % ring_.size();
  Frame& f = ring_[next_];
  f.t_ns = t_ns;
  f.overflow = voxels.size() > max_voxels_;
  f.clusters = 0;
  f.frame_floor = 0.0;
  f.each_vector([](auto& v) { v.clear(); });
  latest_table_ = 1 - latest_table_;
  if (!f.overflow) {
    for (const Voxel& v : voxels)
      f.c_B.push_back(v.c_B);
    segment(f);
    const Frame& prev = ring_[prev_index];
    const bool continues = had_prev && !prev.overflow && t_ns > prev.t_ns &&
                           static_cast<double>(t_ns - prev.t_ns) * 1e-9 <= params_.max_gap_s;
    if (continues)
      associate(prev, f);
  } else {
    tables_[latest_table_].reset();  // nothing to find in an overflowed frame
  }
  next_ = (next_ + 1) % ring_.size();
  count_ = std::min(count_ + 1, ring_.size());
  estimated_ = false;
  fastest_ = HumanSpeedEstimate{};
}

void HumanSpeedTracker::clear() noexcept {
  count_ = 0;
  estimated_ = false;
  fastest_ = HumanSpeedEstimate{};
  tables_[latest_table_].reset();
}

HumanSpeedEstimate HumanSpeedTracker::estimate(std::span<const CapsuleB> robot) noexcept {
  estimated_ = false;
  fastest_ = HumanSpeedEstimate{};
  if (count_ == 0 || robot.empty())
    return fastest_;
  const std::size_t cap = ring_.size();
  const std::size_t latest = (next_ + cap - 1) % cap;
  Frame& L = ring_[latest];
  if (L.overflow || L.clusters == 0)
    return fastest_;
  std::fill(link_used_.begin(), link_used_.end(), false);
  for (const CapsuleB& c : robot) {
    if (c.link < links_count_)
      link_used_[c.link] = true;
  }
  // Each kept frame's nearest distance per person (patches: the latest frame only) and link,
  // against the robot as it is now.
  const std::size_t m =
      std::min({count_, cap, std::max<std::size_t>(params_.window_frames, 3), std::size_t{64}});
  const std::size_t slots = kMaxPeople + kMaxPatches;
  for (std::size_t back = 0; back < m; ++back) {
    const Frame& f = ring_[(latest + cap - back) % cap];
    std::fill_n(dist_.begin() + static_cast<std::ptrdiff_t>(back * slots * links_count_),
                slots * links_count_, kInf);
    for (std::size_t i = 0; i < f.c_B.size(); ++i) {
      const std::uint16_t s = f.slot[f.cluster[i]];
      if (s == kNoSlot || (back > 0 && s >= kMaxPeople))
        continue;
      const Eigen::Vector3d& c = f.c_B[i];
      for (const CapsuleB& k : robot) {
        if (k.link >= links_count_)
          continue;
        double& d = dist(back, s, k.link);
        d = std::min(d, (c - closest_on_segment(k.a, k.b, c)).norm() - k.radius_m);
      }
    }
  }
  std::array<double, 64> t{}, d{};
  std::array<std::int32_t, 64> chain{};
  for (std::size_t c = 0; c < L.clusters; ++c) {
    const std::uint16_t s = L.slot[c];
    if (s >= kMaxPeople)
      continue;
    // The track back through its frames (a person's pred is a person of the frame before).
    std::size_t k = 0;
    for (std::int32_t idx = static_cast<std::int32_t>(c); k < m && idx >= 0; ++k) {
      chain[k] = idx;
      idx = ring_[(latest + cap - k) % cap].pred[static_cast<std::size_t>(idx)];
    }
    // Its floor: the one it inherited, and the one of a window after a patch split off.
    const double floor = std::max(L.inherited[c], L.tmp_left[c] > 0 ? L.tmp_floor[c] : -kInf);
    const bool doomed = L.doomed[c] != 0;
    double pass = -kInf;
    bool fitted = false;
    for (std::size_t link = 0; link < links_count_; ++link) {
      HumanSpeedEstimate& e = est(s, link);
      e = HumanSpeedEstimate{};
      if (!link_used_[link])
        continue;
      for (std::size_t j = 0; j < k; ++j) {  // oldest first
        const std::size_t back = k - 1 - j;
        const Frame& f = ring_[(latest + cap - back) % cap];
        t[j] = static_cast<double>(f.t_ns - L.t_ns) * 1e-9;
        d[j] = dist(back, f.slot[static_cast<std::size_t>(chain[back])], link);
      }
      e = fit(t.data(), d.data(), k, params_.confidence_k, params_.voxel_size_m);
      fitted = e.known;
      if (doomed)
        e.known = false;
      if (e.known) {
        e.upper_m_per_s = std::max(e.upper_m_per_s, floor);
      } else {
        e.approach_m_per_s = 0.0;
        e.upper_m_per_s = floor > -kInf ? floor : 0.0;
      }
      if (e.known || floor > -kInf)
        pass = std::max(pass, e.upper_m_per_s);
    }
    // What a track born of it keeps: its fastest link's speed, or its floor; no known speed if
    // it has none itself (doomed: somebody with no speed at all is in it), or neither a fit nor
    // a floor.
    L.pass[c] = pass;
    L.pass_doomed[c] = doomed || (!fitted && !(floor > -kInf)) ? 1 : 0;
  }
  judge_patches(L);
  // The fastest of everyone: anyone beyond the slots is unknown, with their floor.
  fastest_.known = true;
  fastest_.frames = m;
  const auto take = [&](const HumanSpeedEstimate& e) {
    fastest_.known = fastest_.known && e.known;
    fastest_.upper_m_per_s = std::max(fastest_.upper_m_per_s, e.upper_m_per_s);
    fastest_.approach_m_per_s = std::max(fastest_.approach_m_per_s, e.approach_m_per_s);
    fastest_.frames = std::min(fastest_.frames, e.frames);
  };
  for (std::size_t c = 0; c < L.clusters; ++c) {
    const std::uint16_t s = L.slot[c];
    if (s == kNoSlot) {  // beyond the slots: unknown, the previous frame's fastest as floor
      HumanSpeedEstimate e;
      e.upper_m_per_s = L.frame_floor;
      take(e);
      continue;
    }
    for (std::size_t link = 0; link < links_count_; ++link) {
      if (link_used_[link])
        take(est(s, link));
    }
  }
  estimated_ = true;
  return fastest_;
}

void HumanSpeedTracker::judge_patches(Frame& L) noexcept {
  // Each slot's box (latest frame).
  for (std::size_t s = 0; s < kMaxPeople + kMaxPatches; ++s) {
    box_lo_[s] = Eigen::Vector3d::Constant(kInf);
    box_hi_[s] = Eigen::Vector3d::Constant(-kInf);
  }
  for (std::size_t i = 0; i < L.c_B.size(); ++i) {
    const std::uint16_t s = L.slot[L.cluster[i]];
    if (s == kNoSlot)
      continue;
    box_lo_[s] = box_lo_[s].cwiseMin(L.c_B[i]);
    box_hi_[s] = box_hi_[s].cwiseMax(L.c_B[i]);
  }
  const Eigen::Vector3d grow = Eigen::Vector3d::Constant(params_.attach_m);
  std::size_t people = 0;  // people hold the slots 0 .. people - 1
  for (std::size_t c = 0; c < L.clusters; ++c) {
    if (L.slot[c] < kMaxPeople)
      people = std::max<std::size_t>(people, L.slot[c] + std::size_t{1});
  }
  for (std::size_t c = 0; c < L.clusters; ++c) {
    const std::uint16_t s = L.slot[c];
    if (s == kNoSlot || s < kMaxPeople)
      continue;
    for (std::size_t link = 0; link < links_count_; ++link)
      est(s, link) = HumanSpeedEstimate{};
    std::array<bool, 64> first{};
    first.fill(true);
    for (std::size_t ps = 0; ps < people; ++ps) {
      const bool apart = ((box_lo_[s].array() > (box_hi_[ps] + grow).array()).any() ||
                          (box_hi_[s].array() < (box_lo_[ps] - grow).array()).any());
      if (apart)
        continue;
      for (std::size_t link = 0; link < links_count_; ++link) {
        if (!link_used_[link])
          continue;
        HumanSpeedEstimate e = est(ps, link);
        // Nearer to the link than the person's nearest voxel: the patch leads, at a speed no
        // fit shows; the person's speed is only its floor.
        if (dist(0, s, link) < dist(0, ps, link) - 1e-9) {
          e.known = false;
          e.frames = 0;
        }
        HumanSpeedEstimate& out = est(s, link);
        if (first[link]) {
          out = e;
          first[link] = false;
          continue;
        }
        out.known = out.known && e.known;
        if (e.upper_m_per_s > out.upper_m_per_s) {
          out.upper_m_per_s = e.upper_m_per_s;
          out.approach_m_per_s = e.approach_m_per_s;
          out.frames = e.frames;
        }
      }
    }
    // Near nobody: unknown, with no floor (as reset above). What a person grown from it or
    // joined by it keeps for a window: its speed or floor (nothing near nobody).
    double pass = -kInf;
    for (std::size_t link = 0; link < links_count_; ++link) {
      const HumanSpeedEstimate& e = est(s, link);
      if (link_used_[link] && (e.known || e.upper_m_per_s > 0.0))
        pass = std::max(pass, e.upper_m_per_s);
    }
    L.pass[c] = pass;
    L.pass_doomed[c] = 0;
  }
}

HumanSpeedEstimate HumanSpeedTracker::person_at(const Eigen::Vector3d& p_B,
                                                std::uint16_t link) const noexcept {
  HumanSpeedEstimate out;
  if (!estimated_ || link >= links_count_)
    return out;
  const double v = params_.voxel_size_m, eps = 1e-6;
  const KeyTable& table = tables_[latest_table_];
  const Frame& L = ring_[(next_ + ring_.size() - 1) % ring_.size()];
  std::int64_t lo[3], hi[3];  // the cells of the voxels whose closed box holds p_B
  for (int a = 0; a < 3; ++a) {
    lo[a] = static_cast<std::int64_t>(std::floor(p_B[a] / v - eps)) >> 1;
    hi[a] = static_cast<std::int64_t>(std::floor(p_B[a] / v + eps)) >> 1;
  }
  bool found = false, all_known = true;
  for (std::int64_t x = lo[0]; x <= hi[0]; ++x) {
    for (std::int64_t y = lo[1]; y <= hi[1]; ++y) {
      for (std::int64_t z = lo[2]; z <= hi[2]; ++z) {
        const std::uint32_t i = table.find(voxel_key(x, y, z));
        if (i == kNone)
          continue;
        const std::uint32_t c = L.cluster[i];
        HumanSpeedEstimate e;
        if (L.slot[c] != kNoSlot) {
          e = est_[L.slot[c] * links_count_ + link];
        } else {
          e.upper_m_per_s = L.frame_floor;  // beyond the slots
        }
        all_known = all_known && e.known;
        if (!found || e.upper_m_per_s > out.upper_m_per_s)
          out = e;
        found = true;
      }
    }
  }
  // On a face of two: the faster, unknown if either is (with the larger floor).
  out.known = found && all_known && out.known;
  return out;
}

const HumanSpeedEstimate& HumanSpeedTracker::fastest() const noexcept {
  return fastest_;
}

std::size_t HumanSpeedTracker::people() const noexcept {
  const Frame& L = ring_[(next_ + ring_.size() - 1) % ring_.size()];
  return count_ == 0 ? 0 : L.clusters;
}

}  // namespace cobot_guard
