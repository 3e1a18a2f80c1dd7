#pragma once
/// Measured human speed towards the robot (ISO/TS 15066 5.5.4 lets v_H come from measurement
/// instead of the ISO 13855 constants). Pure, no geometry library; buffers sized at
/// construction, nothing allocated per frame.
///
/// The last `window_frames` maps are kept (voxel centres in B with their time). At each new
/// frame, the distance of every kept map to the robot as it stands now is computed (the same
/// robot pose for all, so the robot's own motion drops out), and the least-squares line
/// d_j = a + b t_j is fitted. The approach speed is -b, and its upper bound
///
///   v_H = -b + k se(b),   se(b) = s / sqrt(sum (t_j - mean t)^2),  s^2 = sum r_j^2 / (n - 2),
///
/// so voxel flicker and a closest point that jumps between people widen the bound instead of
/// hiding an approach. Unknown (NaN) with fewer than 3 frames, an empty frame in the window
/// (somebody appeared or left), or a gap longer than max_gap_s between frames: the monitor then
/// falls back to the ISO 13855 constants. The service never uses it below
/// safety.ssm.human_speed_floor_m_per_s. A limit to know: the fit lags a sudden reach by up to
/// the window (6 frames at 30 Hz: 0.17 s), which is why the floor exists and the ISO constants
/// stay the default.

#include <cstdint>
#include <span>
#include <vector>

#include "perception/human_map.hpp"

namespace cobot_guard {

struct HumanSpeedParams {
  std::size_t window_frames = 6;  ///< frames in the fit (>= 3)
  double confidence_k = 2.0;      ///< standard errors added to the slope
  double max_gap_s = 0.2;         ///< frames further apart end the estimate
};

struct HumanSpeedEstimate {
  bool known = false;
  double approach_m_per_s = 0.0;  ///< -b, the fitted approach speed (negative: moving away)
  double upper_m_per_s = 0.0;     ///< -b + k se(b)
  std::size_t frames = 0;
};

class HumanSpeedTracker {
 public:
  /// `max_voxels`: most voxels a frame keeps (more are ignored: the estimate becomes unknown).
  HumanSpeedTracker(const HumanSpeedParams& params, std::size_t max_voxels);

  /// Adds the map of a frame taken at t_ns (monotonic or simulated clock).
  void add_frame(std::int64_t t_ns, std::span<const Voxel> voxels) noexcept;
  /// Forgets every frame (after invalid data).
  void clear() noexcept;
  /// The estimate against the robot capsules as they are now.
  [[nodiscard]] HumanSpeedEstimate estimate(std::span<const CapsuleB> robot) const noexcept;

 private:
  struct Frame {
    std::int64_t t_ns = 0;
    std::vector<Eigen::Vector3d> c_B;
    bool overflow = false;
  };
  HumanSpeedParams params_;
  std::vector<Frame> ring_;
  std::size_t next_ = 0;
  std::size_t count_ = 0;
};

}  // namespace cobot_guard
