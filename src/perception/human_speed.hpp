#pragma once
/// Measured human speed towards the robot, person by person (ISO/TS 15066 5.5.4 lets v_H come
/// from measurement instead of the ISO 13855 constants; issue 13 item 8). Pure, no geometry
/// library; buffers sized at construction, nothing allocated per frame.
///
/// People: each frame's voxels are split into connected components on a grid of cells of
/// 2 x 2 x 2 voxels: voxels of one cell, or of two cells sharing a face, an edge or a corner,
/// belong together. So voxels whose indices differ by at most 2 on every axis are always one
/// person (a gap of one empty voxel, a patch cut off by occlusion or the flicker of a sparse
/// surface, splits nobody), and up to 3 apart sometimes. That is Euclidean clustering of the
/// voxel centres with a box instead of a ball as the neighbourhood (PCL's
/// EuclideanClusterExtraction at a tolerance of 2 sqrt(3) edges joins every pair this always
/// joins), done with a hash table of the cells and union-find in O(n), with no k-d tree built
/// per frame. People less than about two voxels apart are one cluster.
///
/// Tracks: a cluster of the previous frame overlaps those of this frame that have a voxel in a
/// cell next to (or in) a cell of its own; its track goes on in the largest of them (its heir). A
/// cluster that overlaps several continues the largest one's track (two people merging) and
/// keeps, as a floor for its whole life, the speed of all of them; a cluster that is no
/// heir starts a new track, with the speed of those it overlaps as its floor (a part split
/// off). A track born of a person with no fit yet has no known speed for its whole life (the
/// ISO 13855 constants). So a fast person who joins a slow one is not read as the slow one.
/// Clusters of fewer than `min_person_voxels` voxels (a patch of a leg below the table, of a
/// hand behind the arm) take part in no overlap: a patch within `attach_m` of a person's box
/// takes the speed of the fastest person it is near (unknown if one of them is unknown), any
/// other patch has no known speed (the ISO 13855 constants); a person is hundreds of voxels.
/// The limit this leaves: a second person of whom only such a patch is in view, next to a
/// first, is read at the first's speed until 20 of their voxels are seen (and then, as a new
/// track, at the ISO 13855 constants until their own fit).
///
/// Speed of a track: the last `window_frames` frames of the track (its clusters in B with their
/// time) are measured against the robot as it stands now (the same robot pose for all, so the
/// robot's own motion drops out): d_j, the track's nearest distance in frame j, and the
/// least-squares line d_j = a + b t_j. The approach speed is -b, and its upper bound
///
///   v_H = -b + k se(b),   se(b) = s / sqrt(sum (t_j - mean t)^2),  s^2 = sum r_j^2 / (n - 2),
///
/// so voxel flicker and a nearest point that jumps within the person widen the bound instead of
/// hiding an approach. Unknown (NaN) with fewer than 3 frames of the track, or a gap longer than
/// max_gap_s between frames (every track ends), or a full buffer: the monitor then takes the
/// ISO 13855 constants for that person's pairs. The service never uses a speed below
/// safety.ssm.human_speed_floor_m_per_s. Limits to know: the fit lags a sudden reach by up to
/// the window (6 frames at 30 Hz: 0.17 s), which is why the floor exists and the ISO constants
/// stay the default; within one cluster the speed is that of its nearest part (a hand reaching
/// out of a standing body is the body's nearest part once it leads).

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "perception/human_map.hpp"

namespace cobot_guard {

struct HumanSpeedParams {
  std::size_t window_frames = 6;       ///< frames in the fit (>= 3)
  double confidence_k = 2.0;           ///< standard errors added to the slope
  double max_gap_s = 0.2;              ///< frames further apart end every track
  double voxel_size_m = 0.04;          ///< the map's grid (voxel centres at (key + 0.5) edge)
  std::size_t min_person_voxels = 20;  ///< smaller clusters: no track, unknown speed
  /// A patch (fewer than min_person_voxels) within this of a person's box takes the speed of
  /// the fastest person it is that near (unknown if one of them is); elsewhere it is unknown.
  double attach_m = 0.3;
};

struct HumanSpeedEstimate {
  /// false: too few frames of the track, a gap, a full buffer, a stray cluster; upper_m_per_s
  /// is then the floor the track inherited from a merge or split (0 if none), which the caller
  /// must not go below when its fallback (the ISO 13855 constants) is slower.
  bool known = false;
  double approach_m_per_s = 0.0;  ///< -b, the fitted approach speed (negative: moving away)
  double upper_m_per_s = 0.0;     ///< -b + k se(b), at least the track's inherited floor
  std::size_t frames = 0;         ///< frames in the fit
};

class HumanSpeedTracker {
 public:
  /// `max_voxels`: most voxels a frame keeps (more: every person of that frame is unknown).
  HumanSpeedTracker(const HumanSpeedParams& params, std::size_t max_voxels);

  /// Adds the map of a frame taken at t_ns (monotonic or simulated clock): its people, and
  /// their tracks continued from the previous frame.
  void add_frame(std::int64_t t_ns, std::span<const Voxel> voxels) noexcept;
  /// Forgets every frame (after invalid data).
  void clear() noexcept;
  /// Fits every person of the latest frame against the robot capsules as they are now. Returns
  /// the summary: known only if every person's speed is, upper and approach the largest of the
  /// known ones, frames the fewest.
  HumanSpeedEstimate estimate(std::span<const CapsuleB> robot) noexcept;
  /// The speed of the person whose voxel of the latest frame holds p_B (in its closed box; on a
  /// face shared by two voxels, the faster of their people); unknown when no voxel holds it.
  [[nodiscard]] HumanSpeedEstimate person_at(const Eigen::Vector3d& p_B) const noexcept;
  /// People (clusters) of the latest frame, and the speed of person k (after estimate()).
  [[nodiscard]] std::size_t people() const noexcept;
  [[nodiscard]] const HumanSpeedEstimate& person(std::size_t k) const noexcept;

 private:
  /// Coarse cells' keys to their first voxel's index, of one frame; open addressing,
  /// generation-stamped so that a new frame does not clear the table.
  struct KeyTable {
    std::vector<std::int64_t> key;
    std::vector<std::uint32_t> value, stamp;
    std::uint32_t generation = 0;
    void reset() noexcept;
    void put(std::int64_t k, std::uint32_t v) noexcept;
    [[nodiscard]] std::uint32_t find(std::int64_t k) const noexcept;  ///< kNone if absent
  };
  struct Frame {
    std::int64_t t_ns = 0;
    bool overflow = false;  ///< more voxels than kept, or its overlaps did not fit
    std::vector<Eigen::Vector3d> c_B;
    std::vector<std::uint32_t> reps;     ///< per coarse cell: its first voxel (the table's value)
    std::vector<std::uint32_t> cluster;  ///< per voxel
    std::vector<std::int32_t> pred;      ///< per cluster: the previous frame's it continues, -1
    std::vector<std::uint32_t> size;     ///< per cluster: voxels
    std::vector<double> inherited;  ///< per cluster: floor of its speed (-inf none, +inf unknown)
    std::vector<double> upper;      ///< per cluster: its speed as estimated (+inf unknown)
    std::size_t clusters = 0;
  };
  static constexpr std::uint32_t kNone = 0xffffffffu;

  struct Cell {
    std::int64_t x, y, z;
  };
  /// The coarse cell (2 x 2 x 2 voxels) of a voxel centre.
  [[nodiscard]] Cell coarse_of(const Eigen::Vector3d& c_B) const noexcept;
  void unite(std::uint32_t i, std::uint32_t j) noexcept;
  void segment(Frame& f) noexcept;
  void associate(const Frame& prev, Frame& f) noexcept;
  [[nodiscard]] std::uint32_t find_root(std::uint32_t i) noexcept;
  void attach_patches(const Frame& L) noexcept;

  HumanSpeedParams params_;
  std::size_t max_voxels_;
  std::vector<Frame> ring_;
  std::size_t next_ = 0;
  std::size_t count_ = 0;
  KeyTable tables_[2];
  std::size_t latest_table_ = 0;
  bool estimated_ = false;                        ///< estimate() ran on the latest frame
  std::vector<std::array<int, 3>> forward_;       ///< neighbour offsets after (0, 0, 0) in order
  std::vector<std::uint32_t> parent_;             ///< union-find
  std::vector<std::uint32_t> label_;              ///< per root voxel: its cluster
  std::vector<std::uint64_t> links_;              ///< (cluster, previous cluster) pairs
  std::vector<std::uint32_t> touches_cur_;        ///< per previous cluster: its heir
  std::vector<double> dmin_;                      ///< per frame and cluster, scratch
  std::vector<HumanSpeedEstimate> people_;        ///< of the latest frame
  std::vector<Eigen::Vector3d> box_lo_, box_hi_;  ///< per cluster: its voxels' box
  std::vector<std::uint32_t> people_of_patch_;    ///< per patch: people it is near
  std::vector<HumanSpeedEstimate> patch_;         ///< per patch: their fastest
};

}  // namespace cobot_guard
