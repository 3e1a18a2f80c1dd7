#pragma once
/// Measured human speed towards the robot, person by person and link by link (ISO/TS 15066
/// 5.5.4 lets v_H come from measurement instead of the ISO 13855 constants; issue 13 item 8).
/// Pure, no geometry library; buffers sized at construction, nothing allocated per frame.
///
/// People: each frame's voxels are split into connected components on a grid of cells of
/// 2 x 2 x 2 voxels: voxels of one cell, or of two cells sharing a face, an edge or a corner,
/// belong together. So voxels whose indices differ by at most 2 on every axis are always one
/// person (a gap of one empty voxel, a patch cut off by occlusion or the flicker of a sparse
/// surface, splits nobody), and up to 3 apart sometimes. That is Euclidean clustering of the
/// voxel centres with a box instead of a ball as the neighbourhood (PCL's
/// EuclideanClusterExtraction at a tolerance of 2 sqrt(3) edges joins every pair this always
/// joins), done with a hash table of the cells and union-find in O(n), with no k-d tree built
/// per frame. People less than about two voxels apart are one cluster. A cluster of at least
/// `min_person_voxels` voxels is a person (up to kMaxPeople per frame), a smaller one a patch
/// (up to kMaxPatches); any beyond those has no known speed.
///
/// Tracks: a person of this frame overlaps a person of the previous frame when one of its cells
/// is next to (or is) one of theirs. It continues that person's track only when the match is
/// one to one and the overlap is substantial (at least half the cells of the smaller of the
/// two touch the other): someone who walked on. Any other person starts a new track: somebody
/// new, or next to where somebody vanished; every part of a split; two people merging. A new
/// track that overlaps earlier people keeps, as a floor of its speed, the largest speed any of
/// them had (for as long as the track lasts: a gap, a bad cloud or a full buffer ends every
/// track); one of them with no fit yet and no floor makes it unknown for as long as it lasts.
/// So a fast person who joins a slow one is not read as the slow one, nor a part split off.
///
/// Speed of a track, for each robot link: the last `window_frames` frames of the track are
/// measured against that link's capsules as they stand now (the same robot pose for all, so the
/// robot's own motion drops out): d_j, the track's nearest distance to the link in frame j, and
/// the least-squares line d_j = a + b t_j. The approach speed is -b, and its upper bound
///
///   v_H = -b + k se(b),   se(b) = s / sqrt(sum (t_j - mean t)^2),  s^2 = sum r_j^2 / (n - 2),
///
/// so voxel flicker and a nearest point that jumps within the person widen the bound instead of
/// hiding an approach. Link by link, because a pair's v_H is the speed towards that pair: a
/// person walking along a long link at a constant distance from it, straight at the tool, does
/// not approach the long link but does approach the tool.
///
/// Patches (a leg seen below the table, a hand behind the arm) have no track. A patch within
/// `attach_m` of a person's box takes, link by link, the speed of the fastest person it is that
/// near, where it is no nearer to the link than that person's nearest voxel; nearer (a hand
/// reaching out ahead of its body, whose own speed no fit shows) it has no known speed, with
/// that person's as a floor. A patch near nobody has no known speed.
///
/// Unknown: fewer than 3 frames of the track, a gap longer than max_gap_s between frames, a
/// full buffer, the cases above. The monitor then takes the ISO 13855 constants for that pair,
/// or the floor if faster. The service never uses a speed below
/// safety.ssm.human_speed_floor_m_per_s. Limits to know: the fit lags a sudden reach by up to
/// the window (6 frames: 0.17 s at 30 Hz, 1 s at 6 Hz), which is why the floor exists and the
/// ISO constants stay the default; within one person the speed is that of the person's nearest
/// part to the link (a hand reaching out of a standing body, not apart from it, reads slower
/// until it leads).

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
  std::size_t min_person_voxels = 20;  ///< smaller clusters are patches: no track of their own
  double attach_m = 0.3;               ///< a patch this near a person's box may take its speed
};

struct HumanSpeedEstimate {
  /// false: see the header. upper_m_per_s is then a floor (0 if none) that the caller must not
  /// go below when its fallback (the ISO 13855 constants) is slower.
  bool known = false;
  double approach_m_per_s = 0.0;  ///< -b, the fitted approach speed (negative: moving away)
  double upper_m_per_s = 0.0;     ///< -b + k se(b), at least the track's inherited floor
  std::size_t frames = 0;         ///< frames in the fit
};

class HumanSpeedTracker {
 public:
  static constexpr std::size_t kMaxPeople = 64;    ///< people with a track, per frame
  static constexpr std::size_t kMaxPatches = 256;  ///< patches judged, per frame

  /// `max_voxels`: most voxels a frame keeps (more: everybody of that frame is unknown);
  /// `links`: capsules' link ids are below it (others count for no link).
  HumanSpeedTracker(const HumanSpeedParams& params, std::size_t max_voxels, std::size_t links = 16);

  /// Adds the map of a frame taken at t_ns (monotonic or simulated clock): its people, and
  /// their tracks continued from the previous frame.
  void add_frame(std::int64_t t_ns, std::span<const Voxel> voxels) noexcept;
  /// Forgets every frame (after invalid data).
  void clear() noexcept;
  /// Fits every person of the latest frame against each link's capsules as they are now, and
  /// judges the patches. Returns fastest().
  HumanSpeedEstimate estimate(std::span<const CapsuleB> robot) noexcept;
  /// The speed towards `link` of whoever's voxel of the latest frame holds p_B (in its closed
  /// box; on a face of two, the faster); unknown when no voxel holds it.
  [[nodiscard]] HumanSpeedEstimate person_at(const Eigen::Vector3d& p_B,
                                             std::uint16_t link) const noexcept;
  /// Over every person and patch and link of the latest frame: known only if every speed is,
  /// upper the largest (floors of unknown ones included). Unknown before estimate().
  [[nodiscard]] const HumanSpeedEstimate& fastest() const noexcept;
  /// Clusters (people and patches) of the latest frame.
  [[nodiscard]] std::size_t people() const noexcept;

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
  static constexpr std::uint32_t kNone = 0xffffffffu;
  static constexpr std::uint16_t kNoSlot = 0xffffu;
  struct Frame {
    std::int64_t t_ns = 0;
    bool overflow = false;  ///< more voxels than kept
    std::vector<Eigen::Vector3d> c_B;
    std::vector<std::uint32_t> reps;     ///< per coarse cell: its first voxel (the table's value)
    std::vector<std::uint32_t> cluster;  ///< per voxel
    // Per cluster:
    std::vector<std::uint32_t> size, cells;  ///< voxels, coarse cells
    std::vector<std::uint16_t> slot;         ///< person 0..kMaxPeople-1, patch beyond, or kNoSlot
    std::vector<std::int32_t> pred;          ///< the previous frame's person it continues, or -1
    std::vector<double> inherited;     ///< floor of its speed while the track lasts (-inf none)
    std::vector<std::uint8_t> doomed;  ///< no known speed while the track lasts
    std::vector<double> tmp_floor;     ///< a floor for the next tmp_left frames
    std::vector<std::uint8_t> tmp_left;
    std::vector<double> pass;               ///< the speed a track born of it keeps (-inf none)
    std::vector<std::uint8_t> pass_doomed;  ///< a track born of it has no known speed
    double frame_floor = 0.0;  ///< the previous frame's largest speed: the slotless' floor
    std::size_t clusters = 0;
    /// `fn` on every vector above (reserve them all, clear them all).
    template <class Fn>
    void each_vector(Fn&& fn) {
      fn(c_B);
      fn(reps);
      fn(cluster);
      fn(size);
      fn(cells);
      fn(slot);
      fn(pred);
      fn(inherited);
      fn(doomed);
      fn(tmp_floor);
      fn(tmp_left);
      fn(pass);
      fn(pass_doomed);
    }
  };
  struct Cell {
    std::int64_t x, y, z;
  };
  /// The coarse cell (2 x 2 x 2 voxels) of a voxel centre.
  [[nodiscard]] Cell coarse_of(const Eigen::Vector3d& c_B) const noexcept;
  [[nodiscard]] std::uint32_t find_root(std::uint32_t i) noexcept;
  void unite(std::uint32_t i, std::uint32_t j) noexcept;
  void segment(Frame& f) noexcept;
  void associate(const Frame& prev, Frame& f) noexcept;
  void judge_patches(Frame& L) noexcept;
  [[nodiscard]] double& dist(std::size_t back, std::size_t slot, std::size_t link) noexcept {
    return dist_[(back * (kMaxPeople + kMaxPatches) + slot) * links_count_ + link];
  }
  [[nodiscard]] HumanSpeedEstimate& est(std::size_t slot, std::size_t link) noexcept {
    return est_[slot * links_count_ + link];
  }

  HumanSpeedParams params_;
  std::size_t max_voxels_;
  std::size_t links_count_;
  std::vector<Frame> ring_;
  std::size_t next_ = 0;
  std::size_t count_ = 0;
  KeyTable tables_[2];
  std::size_t latest_table_ = 0;
  bool estimated_ = false;                   ///< estimate() ran on the latest frame
  std::vector<std::array<int, 3>> forward_;  ///< the 13 cell offsets after (0, 0, 0) in order
  std::vector<std::uint32_t> parent_;        ///< union-find
  std::vector<std::uint32_t> label_;         ///< per root voxel: its cluster
  std::vector<std::uint64_t> links_;         ///< (cluster, previous cluster) per touching cell
  std::vector<std::uint32_t> parents_, children_;  ///< distinct overlaps per cluster
  std::vector<bool> link_used_;                    ///< links with capsules, this estimate
  std::vector<double> dist_;  ///< [frame back][slot][link]: nearest distance (patches: latest)
  std::vector<HumanSpeedEstimate> est_;           ///< [slot][link] of the latest frame
  std::vector<Eigen::Vector3d> box_lo_, box_hi_;  ///< per slot: its voxels' box (latest frame)
  HumanSpeedEstimate fastest_;
};

}  // namespace cobot_guard
