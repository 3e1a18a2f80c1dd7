#pragma once
/// Space no camera sees is possibly occupied (issue 15; docs/architecture.md, "Unseen space").
///
/// A grid over the monitored volume, aligned with the map's voxels (frame B, edge voxel_size_m),
/// holds the set R of voxels a person could be in. Each accepted frame of a camera, at its
/// capture time t:
///  1. growth: the invariant is that a person lies within a budget b (under an edge) of a box
///     of R. b grows by v_H (t - t_R) (t_R: the time R stood for; the larger of the stamps' and
///     the arrivals' advance); each whole edge of it dilates R by a cell (the boxes of D_1(R)
///     hold every point within an edge of those of R). R takes the voxels within b of an open
///     face of the volume (people enter there);
///  2. evidence: a voxel leaves R when this frame saw through all of it: every pixel whose
///     footprint its bounding sphere can reach clears the voxel's depth range. A pixel clears
///     up to its return less depth_margin_m; when the return is the cell's floor or a box (within
///     scene_tolerance_m of the geometry's depth there), up to where the ray leaves that solid
///     (the floor: everything; a box: its far side, so space behind the table stays unseen); when
///     it is on the robot (within robot_margin_m of a capsule then), up to where the ray leaves
///     the ball of the capsule about the return (a lower bound of where it leaves the link). A
///     pixel without a valid return (not finite, out of range, off its ray) clears nothing;
///  3. what is no space: voxels wholly inside a static box, a guarded volume, below the floor,
///     or inside the robot's capsules when the frame was taken, are never in R;
///  4. pockets: a connected part (26-neighbours) of D_1(R), the set the map takes, that
///     touches no occupied voxel and no open face, smaller than min_person_volume_m3, cannot
///     hold a person (a body is connected; what of it is in view is occupied, the rest lies
///     within D_1(R)): it leaves R (the robot's own shadow at start-up).
///  5. R takes the map's occupied voxels (a person is there now; they grow from there).
/// A frame older than t_R cuts nothing (its evidence would be stale for R) but still counts
/// as a frame. At start-up R is all space.
///
/// Steps 2 and 3 leave the invariant true: a person within b of a cell that leaves R is in one
/// of its 26 neighbours, and those neither this frame nor another camera's latest (the voxel
/// grown by v_H times that frame's age) shows free join R.
/// The map (HumanMap) takes the surface of D_1(R) (R and the budget beyond it): voxels with a
/// 26-neighbour outside it. A robot outside the set is nearest to it at its surface; the cells
/// of the set a capsule's axis passes through go too (a link inside unseen space touches it). Pure:
/// no DDS, no FCL; buffers are sized at construction, the update allocates nothing.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/types.hpp"
#include "perception/cloud_layout.hpp"
#include "perception/human_map.hpp"

namespace cobot_guard {

struct BackgroundModel;
struct BackgroundSensor;
struct BackgroundScene;

/// Faces of the monitored volume, in the order of UnseenParams::open_face.
enum class VolumeFace : std::uint8_t { kXMin, kXMax, kYMin, kYMax, kZMin, kZMax };

struct UnseenParams {
  double voxel_size_m = 0.0;
  Eigen::Vector3d volume_min_W = Eigen::Vector3d::Zero(), volume_max_W = Eigen::Vector3d::Zero();
  /// Faces people can enter through (x-, x+, y-, y+, z-, z+); the others are walls or fences.
  std::array<bool, 6> open_face{};
  double growth_speed_m_per_s = 0.0;  ///< v_H of a person no camera sees (the ISO 13855 largest)
  double depth_margin_m = 0.0;        ///< a return must be this much beyond a voxel to clear it
  double scene_tolerance_m = 0.0;     ///< a return this near the floor's or a box's depth is it
  double robot_margin_m = 0.0;        ///< a return this near a capsule is the robot's
  double min_person_volume_m3 = 0.0;  ///< the smallest person the cell admits
  double floor_z_m = 0.0;
  /// Static boxes and guarded volumes (cell frame): no person is wholly inside them.
  std::vector<Eigen::AlignedBox3d> solid_W;
};

/// A camera as the evidence sees it: its pose and pinhole (as perception/background.hpp), and
/// per pixel the depth (optical z) where its ray meets the cell's floor or a box and where it
/// leaves that solid (+inf for the floor); NaN where it meets neither within range.
struct UnseenCamera {
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  int width_px = 0, height_px = 0;
  double tan_half_h = 0.0, tan_half_v = 0.0;
  double range_min_m = 0.0, range_max_m = 0.0;
  std::vector<float> surface_z_m, solid_end_z_m;
};

/// The camera of a sensor (its pinhole as in its reference background) over the cell's floor
/// and boxes.
[[nodiscard]] UnseenCamera unseen_camera(const BackgroundSensor& sensor,
                                         const BackgroundScene& scene);

struct UnseenStats {
  std::size_t possible = 0;  ///< voxels in R after the update
  std::size_t tested = 0;    ///< voxels the evidence was tested on
  std::size_t cleared = 0;   ///< left R by this frame's evidence
  std::size_t pockets = 0;   ///< voxels left R as pockets too small for a person
  std::size_t surface = 0;   ///< R's surface voxels given to the map
  bool cut = false;          ///< the frame's evidence was used (false: stale or no depth)
};

class UnseenSpace {
 public:
  /// `X_WB`: the robot base (the map's frame B) in the cell frame.
  UnseenSpace(const UnseenParams& params, std::vector<UnseenCamera> cameras,
              const Eigen::Isometry3d& X_WB);

  /// Start-up: every voxel of space possibly occupied, no time yet.
  void restart() noexcept;
  /// The operator confirms that nobody is in unseen space (a restart interlock's reset): R is
  /// emptied, and the next update grows it again from the open faces and the people in view,
  /// from t_R (the time the set stood for, before the confirmation). Refused (false, R kept)
  /// until every camera has given a frame of evidence. The map keeps the set's last surface
  /// until the next update.
  [[nodiscard]] bool confirm_clear() noexcept;

  /// One accepted frame of camera `camera` taken at `stamp_ns`: `depth_z` as depth_image gives
  /// (empty: no evidence, growth only); `robot` the capsules at the frame's stamp (empty when
  /// not known there: its body then leaves nothing); `occupied` the map's seen voxels with this
  /// frame; `robot_now` the capsules the law judges (empty: `robot`), whose axis cells inside
  /// the set go to the map; `excluded` the operator zone the map leaves out (a hole in the set's
  /// surface).
  /// `received_ns`: when it arrived (monotonic clock); R grows by the larger of the two clocks'
  /// advance since the last update, so stamps that advance too slowly do not slow it.
  UnseenStats update(std::size_t camera, std::span<const float> depth_z, std::int64_t stamp_ns,
                     std::int64_t received_ns, std::span<const CapsuleB> robot,
                     std::span<const Voxel> occupied, std::span<const CapsuleB> robot_now = {},
                     const ZoneB* excluded = nullptr) noexcept;

  /// R's surface voxels (voxel_key of their grid indices in B), after the latest update.
  [[nodiscard]] std::span<const std::int64_t> surface_keys() const noexcept;
  /// Whether the voxel holding p_B is possibly occupied: in R (at start-up) or, after an
  /// update, in the set the map takes (D_1(R): R and the budget beyond it). False outside the grid.
  [[nodiscard]] bool possibly_occupied(const Eigen::Vector3d& p_B) const noexcept;
  /// Whether the voxel holding p_B is in R itself (a person may be in it).
  [[nodiscard]] bool reachable(const Eigen::Vector3d& p_B) const noexcept;
  /// Whether camera `camera` can see the voxel holding p_B free when its view shows only the
  /// static background (in view, in range, in front of the scene).
  [[nodiscard]] bool visible_to(std::size_t camera, const Eigen::Vector3d& p_B) const noexcept;
  /// The monitored volume's voxels of space, and those some camera (at least two cameras) can
  /// see free when its view shows the static cell: the cameras' coverage of the volume.
  struct Coverage {
    std::size_t space = 0, seen = 0, seen_twice = 0;
  };
  [[nodiscard]] Coverage coverage() const noexcept;
  /// Voxels of R itself.
  [[nodiscard]] std::size_t possible_count() const noexcept;
  [[nodiscard]] std::size_t cameras() const noexcept { return cameras_.size(); }

 private:
  /// The pixels a voxel's image can cover and its farthest depth, for one camera (static).
  struct Footprint {
    std::uint16_t u0 = 0, u1 = 0, v0 = 0, v1 = 0;
    float z_far_m = 0.0f;
  };
  struct Camera {
    UnseenCamera c;
    std::vector<Footprint> footprint;  ///< per cell (meaningful where visible_ has its bit)
    Eigen::Isometry3d X_SB = Eigen::Isometry3d::Identity();
    double z_extent_m = 0.0;  ///< a voxel's half extent along the optical axis
    Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity();
    std::vector<float> clear_z;    ///< this frame's clearing depth per pixel
    std::vector<float> clear_tmp;  ///< ... before the 3 x 3 minimum
    bool has_evidence = false;     ///< clear_z holds a frame of it, taken at t_ns
    std::int64_t t_ns = 0, received_ns = 0;
  };
  [[nodiscard]] std::size_t index(std::int64_t i, std::int64_t j, std::int64_t k) const noexcept {
    return static_cast<std::size_t>((k * ny_ + j) * nx_ + i);
  }
  [[nodiscard]] Eigen::Vector3d centre_B(std::size_t c) const noexcept;
  [[nodiscard]] bool cell_of(const Eigen::Vector3d& p_B, std::size_t& c) const noexcept;
  /// The voxel at c_B's footprint in the camera; false when it is not wholly in view or nearer
  /// than the camera's range.
  [[nodiscard]] bool footprint_of(const Camera& cam, const Eigen::Vector3d& c_B, Footprint& f,
                                  double extra_m = 0.0) const noexcept;
  /// Whether every pixel of the footprint clears it (clear_z: per pixel, the depth up to which
  /// the pixel's ray was seen through or runs in a solid).
  [[nodiscard]] static bool clears(const Footprint& f, const float* clear_z,
                                   std::size_t width) noexcept;
  void clearing_depths(Camera& cam, std::span<const float> depth_z,
                       std::span<const CapsuleB> robot) const noexcept;
  void dilate(std::vector<std::uint8_t>& a, std::int64_t n) noexcept;
  void dilate_one(std::vector<std::uint8_t>& a) noexcept;
  void clear_pockets(UnseenStats& s) noexcept;
  void emit(UnseenStats& s, std::span<const CapsuleB> robot, const ZoneB* excluded) noexcept;

  UnseenParams p_;
  std::vector<Camera> cameras_;
  std::int64_t nx_ = 0, ny_ = 0, nz_ = 0;
  Eigen::Vector3i lo_ = Eigen::Vector3i::Zero();  ///< grid index of cell (0, 0, 0) in B's keys
  std::vector<std::uint8_t> space_;    ///< 1: a person may be there (in volume, not solid)
  std::vector<std::uint8_t> visible_;  ///< bit s: camera s can see it free (static)
  std::vector<float> open_m_;          ///< its box's distance to beyond an open face (+inf none)
  /// Cells within reach of an open face, nearest first (the growth takes those within r).
  std::vector<std::pair<float, std::uint32_t>> open_cells_;
  std::vector<std::uint16_t> since_;  ///< dilation scratch: cells since the last set one
  std::vector<std::uint8_t> r_;       ///< R
  std::vector<std::uint8_t> scratch_, not_r_, emit_, occupied_;
  std::vector<std::size_t> removed_;  ///< cells left R this frame (robot, seen free)
  std::vector<std::uint32_t> visit_;  ///< pocket search stamps
  std::uint32_t visit_stamp_ = 0;
  std::size_t pocket_cells_ = 1;  ///< the smallest person's volume in cells (rounded up)
  std::vector<std::size_t> queue_;
  std::vector<std::int64_t> surface_;
  std::vector<std::size_t> surface_cells_;
  std::int64_t t_R_ns_ = 0, t_R_received_ns_ = 0;
  double budget_m_ = 0.0;  ///< how far beyond R's boxes a person may be (< one edge)
  double grown_m_ = 0.0;   ///< this update's dilation
  bool timed_ = false;
};

}  // namespace cobot_guard
