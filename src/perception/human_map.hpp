#pragma once
/// The map of the people in the cell and the two distance channels.
///
/// Per cloud (build): decoded points -> cell frame W -> crop to the monitored volume -> drop
/// the floor and the static boxes (padded) -> robot base frame B -> drop the robot's own points
/// (capsules padded) -> voxel grid (one point per occupied voxel) -> OctoMap, whose leaves are
/// exactly the map's voxels after each cloud: a voxel seen in this cloud is occupied now, one
/// not seen is not (no three-hit delay of OctoMap's default sensor model, no decay lag; the
/// sensor's rate and the input timeout bound how old the map can be). The tree is brought to
/// the voxels by setting free the leaves that went and occupied those that came, then every
/// inner node's occupancy (HumanMap::Impl::sync_tree says why not deleting).
///
/// Per joint state (distance): channel A is FCL 0.7 (capsule vs fcl::OcTree, unsigned
/// distance, inner occupancy updated after every build); channel B, written here, is the exact
/// capsule-to-voxel-box distance with a centre-distance bound that prunes the search. The
/// service compares them each cycle.
///
/// FCL, OctoMap headers stay in the .cpp. Buffers are sized at construction.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "perception/cloud_decode.hpp"

namespace cobot_guard {

/// Most groups of body regions HumanMap::distance_direct_by_region tells apart.
inline constexpr std::size_t kMaxRegionSlots = 256;

/// Perception settings of the cell (config key `perception`).
struct PerceptionParams {
  double voxel_size_m = 0.0;
  double self_filter_margin_m = 0.0;  ///< robot capsules grow by this before removing points
  double scene_margin_m = 0.0;        ///< floor and boxes grow by this
  Eigen::Vector3d monitored_min_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d monitored_max_W = Eigen::Vector3d::Zero();
  double max_non_finite_fraction = 0.0;
  std::size_t max_points = 0;
  double channel_tolerance_m = 0.0;  ///< allowed disagreement between the distance channels
  /// Conservative mode: the space hidden behind each human point (seen from the sensor, up to
  /// occlusion_depth_m further and inside the monitored volume) counts as occupied, since a
  /// hand may be there. Off: hidden space counts as free.
  bool occluded_behind_people_occupied = false;
  double occlusion_depth_m = 0.0;
  /// Unseen space is possibly occupied (perception/unseen_space.hpp): the default of the
  /// bundled cells. Faces of the monitored volume people can enter through (x-, x+, y-, y+,
  /// z-, z+), the smallest person the cell admits, and how far beyond a voxel a return must
  /// lie to show it free.
  bool unseen_possibly_occupied = false;
  std::array<bool, 6> open_face{};
  double min_person_volume_m3 = 0.0;
  double unseen_depth_margin_m = 0.0;
  /// A reset (/safety/reset) while the robot is held also confirms that nobody is in unseen
  /// space (the restart interlock of ISO 13849-1 5.2.2: the operator resets from outside with a
  /// view of the cell): the set restarts from the open faces. Off: a reset clears faults only.
  bool unseen_reset_confirms_clear = false;
};

/// A robot collision capsule in the base frame.
struct CapsuleB {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
  std::uint16_t link = 0;  ///< 1-based link index
};

/// The static scene in the cell frame.
struct SceneW {
  double floor_z_m = 0.0;
  std::vector<Eigen::AlignedBox3d> boxes;
};

/// An occupied voxel: centre in B and the body region of its points (0 unknown).
/// The key of the voxel with grid indices (x, y, z) (its centre at ((x, y, z) + 0.5) edge in B):
/// 21 bits per axis, the order of the map's voxels.
[[nodiscard]] std::int64_t voxel_key(std::int64_t x, std::int64_t y, std::int64_t z) noexcept;

struct Voxel {
  Eigen::Vector3d c_B = Eigen::Vector3d::Zero();
  std::uint8_t region = 0;
  /// A second region of its points, when neither is the stricter at every robot mass (the
  /// law takes the stricter at the pair's own mass).
  std::uint8_t region_also = 0;
  bool two_regions = false;
  /// Possibly occupied, not seen (HumanMap::add_unseen): region 0, no measured speed.
  bool unseen = false;
};

struct MapStats {
  std::size_t input = 0;    ///< finite points decoded
  std::size_t cropped = 0;  ///< outside the monitored volume
  std::size_t scene = 0;    ///< floor and boxes
  std::size_t robot = 0;    ///< the robot's own points
  std::size_t zone = 0;     ///< inside the excluded zone (hand guiding)
  std::size_t kept = 0;     ///< human points
  std::size_t shadow = 0;   ///< occluded voxel samples added (conservative mode)
  /// Human points or shadow samples left out because the map's buffer was full: the map then
  /// misses part of what was seen (the monitor treats it as invalid human data).
  std::size_t dropped = 0;
  std::size_t voxels = 0;
};

/// A sphere in B whose points the map leaves out (the hand-guiding operator's zone).
struct ZoneB {
  Eigen::Vector3d c_B = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
};

/// Minimum distance between the robot capsules and the map.
struct MapDistance {
  bool valid = false;       ///< false: the channel failed (exception, non-finite)
  bool empty = true;        ///< no occupied voxel: nobody seen
  double distance_m = 0.0;  ///< >= 0; 0 means contact
  Eigen::Vector3d p_robot_B = Eigen::Vector3d::Zero();  ///< on the capsule surface
  Eigen::Vector3d p_human_B = Eigen::Vector3d::Zero();  ///< in the voxel
  std::uint16_t link = 0;
  std::uint8_t region = 0;
  std::uint8_t region_also = 0;  ///< Voxel::region_also, when two_regions
  bool two_regions = false;
  bool unseen = false;  ///< the voxel is possibly occupied, not seen (Voxel::unseen)
};

/// The exact pair of capsule c and voxel v's box (edge voxel_size_m): segment-to-box distance
/// less the radius (0 in contact), the capsule's link, the voxel's regions, and the witness
/// points (on the capsule's surface, in the box). Channel B's own pair, for one voxel.
[[nodiscard]] MapDistance capsule_voxel_pair(const CapsuleB& c, const Voxel& v,
                                             double voxel_size_m) noexcept;

/// A block of the map's voxels (HumanMap::voxel_blocks): those of one cube of
/// kVoxelBlockEdge^3 grid cells, as a ball that holds their centres (`c_B`, `radius_m`) and
/// their indices in HumanMap::voxels() (`HumanMap::block_members()[begin, end)`, ascending). A
/// point at distance rho from c_B is at least rho - radius_m from every centre in it: one test
/// bounds every voxel of the block.
struct VoxelBlock {
  Eigen::Vector3d c_B = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
  std::uint32_t begin = 0, end = 0;
};
inline constexpr std::int64_t kVoxelBlockEdge = 8;

/// Index of the nearest valid pair in one capsule's row of distance_direct_by_region (0 when
/// none is valid).
[[nodiscard]] std::size_t nearest_slot(std::span<const MapDistance> row) noexcept;

class HumanMap {
 public:
  /// `sensors`: how many sensors' frames the map fuses (at least 1).
  explicit HumanMap(const PerceptionParams& params, std::size_t sensors = 1);
  ~HumanMap();
  HumanMap(const HumanMap&) = delete;
  HumanMap& operator=(const HumanMap&) = delete;

  /// Replaces sensor `sensor`'s part of the map with the human points of this decoded cloud
  /// and rebuilds the map from every sensor's latest part (fused: a voxel is occupied when any
  /// part puts a point there). X_WS: that sensor in the cell frame; X_WB: robot base; `robot`:
  /// the capsules when that frame was taken. Points inside `excluded` (when given) are left
  /// out: during hand guiding, the operator's own hands at the handle. The stats are this
  /// cloud's (voxels: the fused map's). OctoMap allocates its nodes here and may throw
  /// (std::bad_alloc). In a map of possibly occupied voxels (PerceptionParams::
  /// unseen_possibly_occupied) the OctoMap is brought up to date by add_unseen, which must
  /// follow; until then channel A is invalid.
  MapStats build(std::size_t sensor, const DecodedCloud& cloud, const Eigen::Isometry3d& X_WS,
                 const Eigen::Isometry3d& X_WB, const SceneW& scene,
                 std::span<const CapsuleB> robot, const ZoneB* excluded = nullptr);
  /// The same for sensor 0 (a map of one sensor: rebuilt from each cloud alone).
  MapStats build(const DecodedCloud& cloud, const Eigen::Isometry3d& X_WS,
                 const Eigen::Isometry3d& X_WB, const SceneW& scene,
                 std::span<const CapsuleB> robot, const ZoneB* excluded = nullptr);
  /// Forgets sensor `sensor`'s part (its frame was bad); the map is rebuilt at the next build.
  void clear_sensor(std::size_t sensor) noexcept;
  [[nodiscard]] std::size_t sensors() const noexcept;

  /// Every voxel: those seen (build), then the possibly occupied ones (add_unseen).
  [[nodiscard]] std::span<const Voxel> voxels() const noexcept;
  /// Only the voxels seen in the sensors' latest frames.
  [[nodiscard]] std::span<const Voxel> observed_voxels() const noexcept;
  /// The voxels grouped by blocks (VoxelBlock), rebuilt with them (build, add_unseen): the
  /// distance searches skip a whole block that cannot hold a nearer or binding voxel.
  [[nodiscard]] std::span<const VoxelBlock> voxel_blocks() const noexcept;
  [[nodiscard]] std::span<const std::uint32_t> block_members() const noexcept;
  /// Adds the possibly occupied voxels (voxel_key in B; perception/unseen_space.hpp) that no
  /// seen voxel holds, outside `excluded` when given, as region 0 (unknown, the most
  /// restrictive) with Voxel::unseen, to both channels. Call after build (which drops them).
  /// Returns how many it added; false in `full` when its buffer could not hold them all.
  std::size_t add_unseen(std::span<const std::int64_t> keys, const ZoneB* excluded, bool& full);

  /// How restrictive each body region is, by two rankings (the monitor's: by permitted contact
  /// speed at a very light and a very heavy robot, between which the order of two regions
  /// cannot turn, since their ratio is monotonic in the robot's mass). A voxel holding points of
  /// regions a and b takes the one that ranks first in both (ties: first in one, equal in the
  /// other); when they disagree, neither is the stricter at every mass: the voxel keeps both
  /// (Voxel::region_also) for the law to judge at the pair's own mass, and a third such region
  /// makes it unknown (0, the most restrictive). Default: both the id itself, so 0 wins, then
  /// the smaller id.
  void set_region_ranks(const std::array<std::uint8_t, 256>& light,
                        const std::array<std::uint8_t, 256>& heavy) noexcept;

  /// Channel B: exact capsule-to-voxel distance, written in the project.
  [[nodiscard]] MapDistance distance_direct(std::span<const CapsuleB> robot) const noexcept;
  /// Channel B for each capsule and each group of body regions (the law runs at every link and
  /// every body region: a chest behind a hand, a head behind it, are constraints of their own).
  /// out[i * slots + s] is robot[i]'s closest pair among the voxels whose region r has
  /// slot_of[r] == s; slot_of[r] >= slots leaves those voxels out. A slot without voxels gives
  /// valid = false and distance +inf (nobody of those regions: not a failure); an empty map
  /// gives empty = true, valid = true, +inf everywhere. The smallest over a capsule's slots is
  /// its closest pair. Requires slots <= kMaxRegionSlots, out.size() >= robot.size() * slots.
  void distance_direct_by_region(std::span<const CapsuleB> robot,
                                 std::span<const std::uint8_t, 256> slot_of, std::size_t slots,
                                 std::span<MapDistance> out) const noexcept;
  /// Gives every unlabelled voxel (region 0) the region `region_of(c_B, half_size_m)` returns
  /// (0: stays unknown). Call after build; for a cell's rule for unlabelled points.
  template <class RegionOf>
  void label_unlabelled(RegionOf&& region_of) noexcept {
    const double half = 0.5 * voxel_size_m();
    for (Voxel& v : mutable_voxels()) {
      if (v.region == 0 && !v.unseen)
        v.region = region_of(static_cast<const Eigen::Vector3d&>(v.c_B), half);
    }
  }
  /// Clamping (issue 13 item 7): every voxel that may lie within `distance_m` of the scene
  /// (the floor or a box; `X_WB` places B in W; the voxel's centre less its half diagonal)
  /// becomes unknown, region 0, which permits no contact: a body part there cannot recoil.
  /// Returns how many voxels it marked.
  std::size_t mark_clampable(const SceneW& scene, const Eigen::Isometry3d& X_WB,
                             double distance_m) noexcept;
  /// Channel A: FCL over the OctoMap. With `search_below_m` (one per capsule), capsule i's
  /// search starts from that bound instead of infinity (FCL prunes every octree node farther
  /// than its best so far, so a good bound saves most of the traversal): a capsule with no voxel
  /// nearer reports the bound itself, a lower bound of its distance. A channel B result plus
  /// more than the channels' tolerance keeps the check: a channel B that is too far is still
  /// found out (the nearer voxel lies below the bound), one too near disagrees by the margin.
  /// `each_m` (when given) receives each capsule's result (NaN where FCL failed), so the
  /// channels can be compared link by link.
  [[nodiscard]] MapDistance distance_fcl(std::span<const CapsuleB> robot,
                                         std::span<const double> search_below_m = {},
                                         std::span<double> each_m = {}) noexcept;

 private:
  [[nodiscard]] std::span<Voxel> mutable_voxels() noexcept;
  [[nodiscard]] double voxel_size_m() const noexcept;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cobot_guard
