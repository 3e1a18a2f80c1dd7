#include "perception/human_map.hpp"

#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <bitset>
#include <cmath>
#include <limits>

#include "perception/geometry.hpp"

namespace cobot_guard {

namespace {

constexpr std::int64_t kKeyBits = 21;
constexpr std::int64_t kKeyOffset = std::int64_t{1} << (kKeyBits - 1);

/// Whether p_W lies within `margin_m` of the scene: at or below the floor plus it, or within it
/// of a box.
bool near_scene(const SceneW& scene, const Eigen::Vector3d& p_W, double margin_m) noexcept {
  if (p_W.z() <= scene.floor_z_m + margin_m)
    return true;
  for (const Eigen::AlignedBox3d& box : scene.boxes) {
    if (box.exteriorDistance(p_W) <= margin_m)
      return true;
  }
  return false;
}

/// The centre of the voxel whose voxel_key is k, for a grid of edge e.
Eigen::Vector3d key_centre(std::int64_t k, double e) noexcept {
  const std::int64_t mask = (std::int64_t{1} << kKeyBits) - 1;
  return (Eigen::Vector3d(static_cast<double>(((k >> (2 * kKeyBits)) & mask) - kKeyOffset),
                          static_cast<double>(((k >> kKeyBits) & mask) - kKeyOffset),
                          static_cast<double>((k & mask) - kKeyOffset)) +
          Eigen::Vector3d::Constant(0.5)) *
         e;
}

octomap::point3d octomap_point(const Eigen::Vector3d& c_B) noexcept {
  return {static_cast<float>(c_B.x()), static_cast<float>(c_B.y()), static_cast<float>(c_B.z())};
}

bool inside_capsule(const Eigen::Vector3d& p, const CapsuleB& c, double margin) noexcept {
  const double r = c.radius_m + margin;
  return (p - closest_on_segment(c.a, c.b, p)).squaredNorm() <= r * r;
}

/// The pair's link, region and witness points: on the capsule's surface and on the voxel's box.
void set_witness(MapDistance& d, const CapsuleB& c, const Voxel& v,
                 const SegmentBoxDistance& sb) noexcept {
  d.link = c.link;
  d.region = v.region;
  d.region_also = v.region_also;
  d.two_regions = v.two_regions;
  d.unseen = v.unseen;
  d.p_human_B = sb.on_box;
  const Eigen::Vector3d dir = sb.on_box - sb.on_segment;
  const double n = dir.norm();
  d.p_robot_B = n > 0 ? Eigen::Vector3d(sb.on_segment + dir / n * std::min(c.radius_m, n))
                      : Eigen::Vector3d(sb.on_segment);
}

/// a is at least as strict as b at every robot mass (first or equal in both rankings).
template <class Ranks>
bool at_least_as_strict(const Ranks& m, std::uint8_t a, std::uint8_t b) noexcept {
  return m.rank_light[a] <= m.rank_light[b] && m.rank_heavy[a] <= m.rank_heavy[b];
}

/// A point of region c joins voxel v (HumanMap::set_region_ranks).
template <class Ranks>
void merge_region(const Ranks& m, Voxel& v, std::uint8_t c) noexcept {
  // r takes c if c is as strict; true: c is settled by r.
  const auto absorbs = [&](std::uint8_t& r) {
    if (c == r)
      return true;
    const bool c_first = at_least_as_strict(m, c, r), r_first = at_least_as_strict(m, r, c);
    if (c_first && r_first) {
      r = std::min(r, c);
      return true;
    }
    if (c_first) {
      r = c;
      return true;
    }
    return r_first;
  };
  if (absorbs(v.region)) {
    if (v.two_regions && at_least_as_strict(m, v.region, v.region_also))
      v.two_regions = false;  // the primary now covers the second
    return;
  }
  if (!v.two_regions) {
    v.region_also = c;
    v.two_regions = true;
    return;
  }
  if (absorbs(v.region_also)) {
    if (at_least_as_strict(m, v.region_also, v.region)) {
      v.region = v.region_also;
      v.two_regions = false;
    }
    return;
  }
  v.region = 0;  // a third region no ranking orders: unknown, the most restrictive
  v.two_regions = false;
}

}  // namespace

struct HumanMap::Impl {
  Impl(const PerceptionParams& p, std::size_t sensors)
      : params(p),
        parts(std::max<std::size_t>(sensors, 1)),
        tree(std::make_shared<octomap::OcTree>(p.voxel_size_m)),
        fcl_tree(std::make_shared<fcl::OcTree<double>>(tree)),
        fcl_tree_object(fcl_tree) {
    // Shadows add up to occlusion_depth / (voxel / 2) samples per human point.
    const double shadow =
        p.occluded_behind_people_occupied ? 2.0 * p.occlusion_depth_m / p.voxel_size_m : 0.0;
    const std::size_t part = std::min<std::size_t>(
        p.max_points * static_cast<std::size_t>(1.0 + shadow), std::size_t{8} << 20);
    for (auto& k : parts)
      k.reserve(part);
    if (parts.size() > 1)  // one sensor's part is the map's own (no copy)
      keyed.reserve(part * parts.size());
    // Possibly occupied voxels (add_unseen): at most the monitored volume's voxels.
    const Eigen::Vector3d cells = (p.monitored_max_W - p.monitored_min_W) / p.voxel_size_m;
    unseen_capacity = p.unseen_possibly_occupied
                          ? static_cast<std::size_t>(std::min((cells.array() + 2.0).prod(),
                                                              static_cast<double>(1u << 21)))
                          : 0;
    voxels.reserve(part * parts.size() + unseen_capacity);
    voxel_keys.reserve(voxels.capacity());
    tree_keys.reserve(voxels.capacity());
    next_keys.reserve(voxels.capacity());
    key_changes.reserve(2 * voxels.capacity());  // what went and what came, at most
    block_members.reserve(voxels.capacity());
    voxel_block.reserve(voxels.capacity());
    // Blocks: the voxels lie in the monitored volume, whose box in B (any rotation) fits in a
    // cube of its diagonal; the dense grid of blocks over their span is sized to that.
    const double diag = (p.monitored_max_W - p.monitored_min_W).norm();
    const auto per_axis = static_cast<std::size_t>(
        std::ceil(std::min(diag, 1e3) / (static_cast<double>(kVoxelBlockEdge) * p.voxel_size_m)) +
        2.0);
    block_grid.resize(std::min<std::size_t>(per_axis * per_axis * per_axis, std::size_t{1} << 22));
    blocks.reserve(std::min(block_grid.size(), voxels.capacity()) + 1);
    lower_bound_m.reserve(blocks.capacity());
    tree_follows_unseen = p.unseen_possibly_occupied;
    for (std::size_t r = 0; r < rank_light.size(); ++r)
      rank_light[r] = rank_heavy[r] = static_cast<std::uint8_t>(r);
    for (std::size_t i = 0; i < kMaxCapsules; ++i) {
      capsule_shapes[i] = std::make_shared<fcl::Capsule<double>>(0.1, 0.1);
      capsule_objects[i] = std::make_unique<fcl::CollisionObject<double>>(capsule_shapes[i]);
    }
  }

  static constexpr std::size_t kMaxCapsules = 64;
  PerceptionParams params;
  // Each sensor's human points of its latest frame (voxel key, region), and all of them.
  std::vector<std::vector<std::pair<std::int64_t, std::uint8_t>>> parts;
  std::vector<std::pair<std::int64_t, std::uint8_t>> keyed;
  std::array<std::uint8_t, 256> rank_light{}, rank_heavy{};  // restrictiveness per region
  std::vector<Voxel> voxels;
  std::vector<std::int64_t> voxel_keys;  ///< each voxel's voxel_key, in the order of voxels
  /// The OctoMap's leaves, sorted (tree_keys_valid: unless an update of it threw midway), and
  /// sync_tree's scratch: the keys it is to hold, and those that went then came.
  std::vector<std::int64_t> tree_keys, next_keys, key_changes;
  bool tree_keys_valid = true;
  /// In a map with possibly occupied voxels the OctoMap follows add_unseen, not build: build
  /// would drop the set's surface from it and add_unseen put the same back (tens of thousands
  /// of nodes each frame). Between the two it is stale, and channel A fails if asked.
  bool tree_follows_unseen = false;
  bool tree_stale = false;
  void sync_tree();
  std::size_t observed = 0;  ///< voxels[0, observed) were seen; the rest are add_unseen's
  std::size_t unseen_capacity = 0;
  /// The voxels by block (index_blocks): each block's members in block_members[begin, end);
  /// block_grid and voxel_block are the counting sort's scratch, lower_bound_m the searches'.
  std::vector<VoxelBlock> blocks;
  std::vector<std::uint32_t> block_members, voxel_block, block_grid;
  mutable std::vector<double> lower_bound_m;
  mutable std::array<std::uint32_t, kMaxRegionSlots> best_index{};
  mutable std::array<bool, kMaxRegionSlots> slot_present{};
  /// The regions some voxel of the map has (index_blocks): a search finds its slots from them,
  /// not by scanning every voxel each cycle.
  std::bitset<256> regions_present;
  void index_blocks() noexcept;
  /// The sorted keys of the seen voxels (one sensor's part or all of them), after build.
  const std::vector<std::pair<std::int64_t, std::uint8_t>>* observed_keys = nullptr;
  std::shared_ptr<octomap::OcTree> tree;
  std::shared_ptr<fcl::OcTree<double>> fcl_tree;
  fcl::CollisionObject<double> fcl_tree_object;
  std::array<std::shared_ptr<fcl::Capsule<double>>, kMaxCapsules> capsule_shapes;
  std::array<std::unique_ptr<fcl::CollisionObject<double>>, kMaxCapsules> capsule_objects;
};

void HumanMap::Impl::index_blocks() noexcept {
  // A counting sort of the voxels by the block of kVoxelBlockEdge^3 grid cells they lie in,
  // over the dense grid of blocks their span covers (one block of everything if it were
  // larger than the grid: correct, without the skipping).
  blocks.clear();
  block_members.clear();
  voxel_block.clear();
  regions_present.reset();
  for (const Voxel& v : voxels)
    regions_present.set(v.region);
  const std::size_t n = voxels.size();
  if (n == 0)
    return;
  const double inv = 1.0 / params.voxel_size_m;
  const auto block_of = [&](const Eigen::Vector3d& c_B) {
    // Centres at (i + 0.5) e: the floor is the grid index i, then its block (floored).
    const auto f = [&](double x) {
      const auto i = static_cast<std::int64_t>(std::floor(x * inv));
      return i >= 0 ? i / kVoxelBlockEdge : -((kVoxelBlockEdge - 1 - i) / kVoxelBlockEdge);
    };
    return Eigen::Array<std::int64_t, 3, 1>(f(c_B.x()), f(c_B.y()), f(c_B.z()));
  };
  Eigen::Array<std::int64_t, 3, 1> lo = block_of(voxels[0].c_B), hi = lo;
  for (const Voxel& v : voxels) {
    const Eigen::Array<std::int64_t, 3, 1> b = block_of(v.c_B);
    lo = lo.min(b);
    hi = hi.max(b);
  }
  const Eigen::Array<std::int64_t, 3, 1> dims = hi - lo + 1;
  const auto cells = static_cast<std::size_t>(dims.prod());
  const bool dense = cells <= block_grid.size() && cells <= (std::size_t{1} << 31);
  voxel_block.resize(n);  // within the reserved capacity
  block_members.resize(n);
  if (dense) {
    std::fill_n(block_grid.begin(), cells, 0u);
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Array<std::int64_t, 3, 1> b = block_of(voxels[i].c_B) - lo;
      const auto cell = static_cast<std::uint32_t>((b.z() * dims.y() + b.y()) * dims.x() + b.x());
      voxel_block[i] = cell;
      ++block_grid[cell];
    }
    std::uint32_t at = 0;
    for (std::size_t cell = 0; cell < cells; ++cell) {
      const std::uint32_t count = block_grid[cell];
      if (count == 0)
        continue;
      VoxelBlock b;
      b.begin = at;
      b.end = at + count;
      blocks.push_back(b);
      block_grid[cell] = at;  // now the write cursor of its block
      at += count;
    }
    for (std::size_t i = 0; i < n; ++i)
      block_members[block_grid[voxel_block[i]]++] = static_cast<std::uint32_t>(i);
  } else {
    VoxelBlock b;
    b.end = static_cast<std::uint32_t>(n);
    blocks.push_back(b);
    for (std::size_t i = 0; i < n; ++i)
      block_members[i] = static_cast<std::uint32_t>(i);
  }
  // Each block's ball: the middle of its centres' box, and half that box's diagonal.
  for (VoxelBlock& b : blocks) {
    Eigen::Vector3d c_lo = voxels[block_members[b.begin]].c_B, c_hi = c_lo;
    for (std::uint32_t k = b.begin; k < b.end; ++k) {
      c_lo = c_lo.cwiseMin(voxels[block_members[k]].c_B);
      c_hi = c_hi.cwiseMax(voxels[block_members[k]].c_B);
    }
    b.c_B = 0.5 * (c_lo + c_hi);
    b.radius_m = 0.5 * (c_hi - c_lo).norm() * (1.0 + 1e-12) + 1e-12;
  }
}

void HumanMap::Impl::sync_tree() {
  // Stale until it holds every voxel, whoever calls (review: add_unseen after a build that had
  // synced the tree left it half patched, and channel A valid, when OctoMap threw midway).
  tree_stale = true;
  // The keys the tree is to hold: the seen voxels' are sorted already (build), the possibly
  // occupied ones come in the set's order.
  next_keys.assign(voxel_keys.begin(), voxel_keys.end());
  const auto seen_end = next_keys.begin() + static_cast<std::ptrdiff_t>(observed);
  std::sort(seen_end, next_keys.end());
  if (!std::is_sorted(next_keys.begin(), next_keys.end())) {
    key_changes.clear();
    std::merge(next_keys.begin(), seen_end, seen_end, next_keys.end(),
               std::back_inserter(key_changes));
    next_keys.assign(key_changes.begin(), key_changes.end());  // each keeps its buffer
  }
  next_keys.erase(std::unique(next_keys.begin(), next_keys.end()), next_keys.end());
  // What changed since the last frame: the leaves that went, then those that came, set in the
  // tree (lazily: no pruning, nothing freed), and then every inner node's occupancy from its
  // children, against rebuilding all of it. A leaf that went is set free, not deleted:
  // OctoMap 1.9.7's deleteNode leaks the child array of every inner node it empties (and
  // asserts on it in a debug build; OctoMap issues #287, #288), and leaves the root behind,
  // occupied, when it empties the tree (#307). A free leaf is no voxel to FCL, which skips it
  // and every subtree whose occupancy (the largest of its children's) is free; a key that
  // comes back finds its node and allocates nothing, which is most of the saving, since the
  // set's surface flickers between the cameras' frames. The tree is rebuilt when it holds many
  // more nodes than voxels (or after OctoMap threw midway), so free leaves stay bounded.
  key_changes.clear();
  std::size_t went = 0;
  if (tree_keys_valid) {
    std::set_difference(tree_keys.begin(), tree_keys.end(), next_keys.begin(), next_keys.end(),
                        std::back_inserter(key_changes));
    went = key_changes.size();
    std::set_difference(next_keys.begin(), next_keys.end(), tree_keys.begin(), tree_keys.end(),
                        std::back_inserter(key_changes));
  }
  const double e = params.voxel_size_m;
  // One hit's occupancy (0.7 > 0.5): occupied at once; free at the clamping minimum.
  const float occupied = tree->getProbHitLog(), vacant = tree->getClampingThresMinLog();
  const bool patch = tree_keys_valid && tree->size() <= 2 * (next_keys.size() + 4096);
  tree_keys_valid = false;  // until the tree holds next_keys (OctoMap may throw)
  if (patch) {
    for (std::size_t i = 0; i < key_changes.size(); ++i)
      tree->setNodeValue(octomap_point(key_centre(key_changes[i], e)), i < went ? vacant : occupied,
                         true);
  } else {
    tree->clear();
    for (const std::int64_t k : next_keys)
      tree->setNodeValue(octomap_point(key_centre(k, e)), occupied, true);
  }
  // FCL trusts inner-node occupancy (pitfall: without this it skips occupied leaves).
  tree->updateInnerOccupancy();
  fcl_tree_object.computeAABB();
  tree_keys.swap(next_keys);
  tree_keys_valid = true;
  tree_stale = false;
}

std::size_t nearest_slot(std::span<const MapDistance> row) noexcept {
  std::size_t nearest = 0;
  for (std::size_t k = 1; k < row.size(); ++k) {
    if (row[k].valid && (!row[nearest].valid || row[k].distance_m < row[nearest].distance_m))
      nearest = k;
  }
  return nearest;
}

HumanMap::HumanMap(const PerceptionParams& params, std::size_t sensors)
    : impl_(std::make_unique<Impl>(params, sensors)) {}

std::size_t HumanMap::sensors() const noexcept {
  return impl_->parts.size();
}

void HumanMap::clear_sensor(std::size_t sensor) noexcept {
  if (sensor < impl_->parts.size())
    impl_->parts[sensor].clear();
}
HumanMap::~HumanMap() = default;

std::size_t HumanMap::mark_clampable(const SceneW& scene, const Eigen::Isometry3d& X_WB,
                                     double distance_m) noexcept {
  const double half_diag = 0.5 * voxel_size_m() * std::sqrt(3.0);
  std::size_t marked = 0;
  for (Voxel& v : mutable_voxels()) {
    if (near_scene(scene, X_WB * v.c_B, distance_m + half_diag)) {
      v.region = 0;
      v.region_also = 0;
      v.two_regions = false;
      ++marked;
    }
  }
  return marked;
}

std::int64_t voxel_key(std::int64_t x, std::int64_t y, std::int64_t z) noexcept {
  const std::int64_t m = (std::int64_t{1} << kKeyBits) - 1;
  return ((x + kKeyOffset) & m) << (2 * kKeyBits) | ((y + kKeyOffset) & m) << kKeyBits |
         ((z + kKeyOffset) & m);
}

MapDistance capsule_voxel_pair(const CapsuleB& c, const Voxel& v, double voxel_size_m) noexcept {
  const Eigen::Vector3d h = Eigen::Vector3d::Constant(0.5 * voxel_size_m);
  const SegmentBoxDistance sb = segment_box_distance(c.a, c.b, v.c_B - h, v.c_B + h);
  MapDistance d;
  d.valid = true;
  d.empty = false;
  d.distance_m = std::max(0.0, sb.distance - c.radius_m);
  set_witness(d, c, v, sb);
  return d;
}

std::span<const Voxel> HumanMap::voxels() const noexcept {
  return impl_->voxels;
}

std::span<const Voxel> HumanMap::observed_voxels() const noexcept {
  return std::span<const Voxel>(impl_->voxels.data(), impl_->observed);
}

std::span<const VoxelBlock> HumanMap::voxel_blocks() const noexcept {
  return impl_->blocks;
}

std::span<const std::uint32_t> HumanMap::block_members() const noexcept {
  return impl_->block_members;
}

std::size_t HumanMap::add_unseen(std::span<const std::int64_t> keys, const ZoneB* excluded,
                                 bool& full) {
  Impl& m = *impl_;
  full = false;
  const double e = m.params.voxel_size_m;
  std::size_t added = 0;
  // As in build: no index over voxels it may not cover, should OctoMap throw.
  m.blocks.clear();
  m.block_members.clear();
  m.regions_present.reset();
  for (const std::int64_t k : keys) {
    if (m.observed_keys != nullptr) {
      const auto it = std::lower_bound(m.observed_keys->begin(), m.observed_keys->end(),
                                       std::pair<std::int64_t, std::uint8_t>(k, 0));
      if (it != m.observed_keys->end() && it->first == k)
        continue;  // seen: the map has it with its region
    }
    Voxel v;
    v.c_B = key_centre(k, e);
    if (excluded != nullptr &&
        (v.c_B - excluded->c_B).squaredNorm() <= excluded->radius_m * excluded->radius_m)
      continue;
    if (m.voxels.size() >= m.voxels.capacity()) {
      full = true;
      break;
    }
    v.unseen = true;
    m.voxels.push_back(v);
    m.voxel_keys.push_back(k);
    ++added;
  }
  if (added > 0 || m.tree_stale)
    m.sync_tree();
  m.index_blocks();
  return added;
}

void HumanMap::set_region_ranks(const std::array<std::uint8_t, 256>& light,
                                const std::array<std::uint8_t, 256>& heavy) noexcept {
  impl_->rank_light = light;
  impl_->rank_heavy = heavy;
}

MapStats HumanMap::build(const DecodedCloud& cloud, const Eigen::Isometry3d& X_WS,
                         const Eigen::Isometry3d& X_WB, const SceneW& scene,
                         std::span<const CapsuleB> robot, const ZoneB* excluded) {
  return build(0, cloud, X_WS, X_WB, scene, robot, excluded);
}

MapStats HumanMap::build(std::size_t sensor, const DecodedCloud& cloud,
                         const Eigen::Isometry3d& X_WS, const Eigen::Isometry3d& X_WB,
                         const SceneW& scene, std::span<const CapsuleB> robot,
                         const ZoneB* excluded) {
  Impl& m = *impl_;
  const PerceptionParams& p = m.params;
  MapStats s;
  s.input = cloud.p_S.size();
  if (sensor >= m.parts.size()) {
    s.dropped = s.input;  // no part for it: nothing of it could be kept
    return s;
  }
  std::vector<std::pair<std::int64_t, std::uint8_t>>& keyed = m.parts[sensor];
  keyed.clear();
  const Eigen::Isometry3d X_BS = X_WB.inverse() * X_WS;
  const double inv = 1.0 / p.voxel_size_m;
  const auto key_of = [&](const Eigen::Vector3d& p_B) {
    return voxel_key(static_cast<std::int64_t>(std::floor(p_B.x() * inv)),
                     static_cast<std::int64_t>(std::floor(p_B.y() * inv)),
                     static_cast<std::int64_t>(std::floor(p_B.z() * inv)));
  };
  const auto in_volume = [&](const Eigen::Vector3d& p_W) {
    return (p_W.array() >= p.monitored_min_W.array()).all() &&
           (p_W.array() <= p.monitored_max_W.array()).all();
  };
  for (std::size_t i = 0; i < cloud.p_S.size(); ++i) {
    const Eigen::Vector3d p_S = cloud.p_S[i].cast<double>();
    const Eigen::Vector3d p_W = X_WS * p_S;
    if (!in_volume(p_W)) {
      ++s.cropped;
      continue;
    }
    // A point labelled with a body region is a person's wherever it is: the margins, which
    // are there for the scene's and the robot's own unlabelled points, would hide fingers flat
    // on the table or a hand on the arm (issue 13 item 10).
    const bool human = cloud.label[i] != 0;
    if (!human && near_scene(scene, p_W, p.scene_margin_m)) {
      ++s.scene;
      continue;
    }
    const Eigen::Vector3d p_B = X_BS * p_S;
    bool on_robot = false;
    for (const CapsuleB& c : robot) {
      if (human)
        break;
      if (inside_capsule(p_B, c, p.self_filter_margin_m)) {
        on_robot = true;
        break;
      }
    }
    if (on_robot) {
      ++s.robot;
      continue;
    }
    if (excluded != nullptr &&
        (p_B - excluded->c_B).squaredNorm() <= excluded->radius_m * excluded->radius_m) {
      ++s.zone;
      continue;
    }
    ++s.kept;
    if (keyed.size() < keyed.capacity())
      keyed.emplace_back(key_of(p_B), cloud.label[i]);
    else
      ++s.dropped;
    if (p.occluded_behind_people_occupied) {
      // March away from the sensor behind the point, half a voxel per step.
      const Eigen::Vector3d dir_S = p_S.normalized();
      const double step = 0.5 * p.voxel_size_m;
      for (double t = step; t <= p.occlusion_depth_m; t += step) {
        const Eigen::Vector3d q_S = p_S + t * dir_S;
        if (!in_volume(X_WS * q_S))
          break;
        if (keyed.size() >= keyed.capacity()) {
          ++s.dropped;
          break;
        }
        keyed.emplace_back(key_of(X_BS * q_S), cloud.label[i]);
        ++s.shadow;
      }
    }
  }
  // Fused: every sensor's latest points (a voxel is occupied if any sensor's latest frame puts
  // a human point there). Voxel grid (equivalent of PCL's VoxelGrid, one point per voxel):
  // sort keys, keep unique; a voxel holding points of several regions keeps the most
  // restrictive (smallest rank; an unknown point, region 0, ranks first unless a rank says
  // otherwise).
  std::vector<std::pair<std::int64_t, std::uint8_t>>& all =
      m.parts.size() == 1 ? m.parts[0] : m.keyed;
  if (m.parts.size() > 1) {
    m.keyed.clear();
    for (const auto& part : m.parts)
      m.keyed.insert(m.keyed.end(), part.begin(), part.end());
  }
  std::sort(all.begin(), all.end());
  // The index first: should OctoMap throw below, an empty index over voxels fails channel B
  // (every slot invalid) instead of pointing at voxels that are gone (review).
  m.blocks.clear();
  m.block_members.clear();
  m.regions_present.reset();
  m.voxels.clear();
  m.voxel_keys.clear();
  m.tree_stale = true;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (i > 0 && all[i].first == all[i - 1].first) {
      merge_region(m, m.voxels.back(), all[i].second);
      continue;
    }
    Voxel v;
    v.c_B = key_centre(all[i].first, p.voxel_size_m);
    v.region = all[i].second;
    m.voxels.push_back(v);
    m.voxel_keys.push_back(all[i].first);
  }
  m.observed = m.voxels.size();
  m.observed_keys = &all;
  if (!m.tree_follows_unseen)
    m.sync_tree();
  m.index_blocks();
  s.voxels = m.voxels.size();
  return s;
}

std::span<Voxel> HumanMap::mutable_voxels() noexcept {
  return impl_->voxels;
}

double HumanMap::voxel_size_m() const noexcept {
  return impl_->params.voxel_size_m;
}

MapDistance HumanMap::distance_direct(std::span<const CapsuleB> robot) const noexcept {
  const Impl& m = *impl_;
  MapDistance d;
  d.valid = true;
  d.empty = m.voxels.empty();
  if (d.empty || robot.empty()) {
    d.distance_m = std::numeric_limits<double>::infinity();
    return d;
  }
  const double half = 0.5 * m.params.voxel_size_m;
  const double half_diag = half * std::sqrt(3.0);
  const Eigen::Vector3d h = Eigen::Vector3d::Constant(half);
  double best = std::numeric_limits<double>::infinity();
  for (const CapsuleB& c : robot) {
    // Pass 1: centre distance bounds the box distance within half a diagonal.
    double ub = std::numeric_limits<double>::infinity();
    for (const Voxel& v : m.voxels)
      ub = std::min(ub, (v.c_B - closest_on_segment(c.a, c.b, v.c_B)).norm());
    if (ub - half_diag - c.radius_m >= best)
      continue;
    // Pass 2: exact segment-box distance for the voxels that can still win.
    for (const Voxel& v : m.voxels) {
      const double centre = (v.c_B - closest_on_segment(c.a, c.b, v.c_B)).norm();
      if (centre - half_diag > ub || centre - half_diag - c.radius_m >= best)
        continue;
      const SegmentBoxDistance sb = segment_box_distance(c.a, c.b, v.c_B - h, v.c_B + h);
      const double dist = std::max(0.0, sb.distance - c.radius_m);
      if (dist < best) {
        best = dist;
        set_witness(d, c, v, sb);
      }
    }
  }
  d.distance_m = best;
  d.valid = std::isfinite(best);
  return d;
}

void HumanMap::distance_direct_by_region(std::span<const CapsuleB> robot,
                                         std::span<const std::uint8_t, 256> slot_of,
                                         std::size_t slots,
                                         std::span<MapDistance> out) const noexcept {
  const Impl& m = *impl_;
  slots = std::min(slots, kMaxRegionSlots);
  const double inf = std::numeric_limits<double>::infinity();
  const double half = 0.5 * m.params.voxel_size_m;
  const double half_diag = half * std::sqrt(3.0);
  const Eigen::Vector3d h = Eigen::Vector3d::Constant(half);
  // The slots some voxel of the map falls in: a block is skipped when it cannot improve any of
  // them (a slot without voxels stays at +inf and must not keep every block in).
  std::fill_n(m.slot_present.begin(), slots, false);
  for (std::size_t r = 0; r < m.regions_present.size(); ++r) {
    const std::size_t s = slot_of[r];
    if (m.regions_present.test(r) && s < slots)
      m.slot_present[s] = true;
  }
  const std::span<const VoxelBlock> blocks = m.blocks;
  m.lower_bound_m.resize(blocks.size());  // within the reserved capacity
  for (std::size_t i = 0; i < robot.size() && (i + 1) * slots <= out.size(); ++i) {
    const CapsuleB& c = robot[i];
    MapDistance* o = out.data() + i * slots;
    for (std::size_t s = 0; s < slots; ++s) {
      o[s] = MapDistance{};
      o[s].empty = m.voxels.empty();
      o[s].valid = o[s].empty;
      o[s].distance_m = inf;
      m.best_index[s] = std::numeric_limits<std::uint32_t>::max();
    }
    // The largest of the present slots' best distances: no voxel farther can change a result.
    const auto worst = [&] {
      double w = 0.0;
      for (std::size_t s = 0; s < slots; ++s) {
        if (m.slot_present[s])
          w = std::max(w, o[s].distance_m);
      }
      return w;
    };
    // Each voxel's exact pair; ties go to the smaller index (the order of a plain scan).
    const auto judge_block = [&](const VoxelBlock& b) {
      for (std::uint32_t k = b.begin; k < b.end; ++k) {
        const std::uint32_t idx = m.block_members[k];
        const Voxel& v = m.voxels[idx];
        const std::size_t s = slot_of[v.region];
        if (s >= slots)
          continue;
        const double centre = (v.c_B - closest_on_segment(c.a, c.b, v.c_B)).norm();
        if (centre - half_diag - c.radius_m > o[s].distance_m)
          continue;
        const SegmentBoxDistance sb = segment_box_distance(c.a, c.b, v.c_B - h, v.c_B + h);
        const double dist = std::max(0.0, sb.distance - c.radius_m);
        if (dist < o[s].distance_m || (dist == o[s].distance_m && idx < m.best_index[s])) {
          o[s].distance_m = dist;
          o[s].valid = true;
          m.best_index[s] = idx;
          set_witness(o[s], c, v, sb);
        }
      }
    };
    // Every voxel of a block is at least its ball's distance less the half diagonal away: the
    // nearest block first (a good bound at once), then every block that may still do better.
    std::size_t first = 0;
    for (std::size_t b = 0; b < blocks.size(); ++b) {
      const VoxelBlock& blk = blocks[b];
      const double rho = (blk.c_B - closest_on_segment(c.a, c.b, blk.c_B)).norm();
      m.lower_bound_m[b] = rho - blk.radius_m - half_diag - c.radius_m;
      if (m.lower_bound_m[b] < m.lower_bound_m[first])
        first = b;
    }
    if (blocks.empty())
      continue;
    judge_block(blocks[first]);
    double w = worst();
    for (std::size_t b = 0; b < blocks.size(); ++b) {
      if (b == first || m.lower_bound_m[b] > w)
        continue;
      judge_block(blocks[b]);
      w = worst();
    }
  }
}

MapDistance HumanMap::distance_fcl(std::span<const CapsuleB> robot,
                                   std::span<const double> search_below_m,
                                   std::span<double> each_m) noexcept {
  Impl& m = *impl_;
  MapDistance d;
  d.empty = m.voxels.empty();
  for (double& e : each_m)
    e = std::numeric_limits<double>::quiet_NaN();
  if (m.tree_stale)
    return d;  // built, its possibly occupied voxels not added yet, or OctoMap threw: invalid
  if (!d.empty && m.tree->getRoot() == nullptr)
    return d;  // voxels the octree cannot hold (FCL would read a tree without a root): invalid
  if (d.empty || robot.empty()) {
    d.valid = true;
    d.distance_m = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < robot.size() && i < each_m.size(); ++i)
      each_m[i] = d.distance_m;
    return d;
  }
  if (robot.size() > Impl::kMaxCapsules)
    return d;
  double best = std::numeric_limits<double>::infinity();
  try {
    for (std::size_t i = 0; i < robot.size(); ++i) {
      const CapsuleB& c = robot[i];
      const Eigen::Vector3d axis = c.b - c.a;
      const double length = axis.norm();
      *m.capsule_shapes[i] = fcl::Capsule<double>(c.radius_m, length);
      m.capsule_shapes[i]->computeLocalAABB();
      fcl::Transform3<double> X = fcl::Transform3<double>::Identity();
      X.translation() = 0.5 * (c.a + c.b);
      if (length > 0) {
        X.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis / length)
                         .toRotationMatrix();
      }
      fcl::CollisionObject<double>& obj = *m.capsule_objects[i];
      obj.setTransform(X);
      obj.computeAABB();
      fcl::DistanceRequest<double> request;  // unsigned distance (pitfall: signed can abort)
      // FCL's own GJK: allocation-free (libccd's creates two GJK objects per octree leaf it
      // visits) and exact to ~1e-5 m for capsule-box; safe with unsigned distance only.
      request.gjk_solver_type = fcl::GST_INDEP;
      fcl::DistanceResult<double> result;
      // FCL updates the result only below its min_distance and does not reset it.
      if (i < search_below_m.size() && std::isfinite(search_below_m[i]))
        result.min_distance = search_below_m[i];
      fcl::distance(&obj, &m.fcl_tree_object, request, result);
      // A penetration is reported as a negative or zero distance: contact.
      const double dist = std::max(0.0, result.min_distance);
      if (i < each_m.size())
        each_m[i] = dist;
      if (dist < best) {
        best = dist;
        d.link = c.link;
      }
    }
  } catch (...) {  // FCL may throw (EPA); never let it escape the cycle
    d.valid = false;
    for (double& e : each_m)
      e = std::numeric_limits<double>::quiet_NaN();
    return d;
  }
  d.distance_m = best;
  d.valid = std::isfinite(best);
  return d;
}

}  // namespace cobot_guard
