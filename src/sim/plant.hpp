#pragma once
/// The simulated robot plant: follows a joint-space trajectory given at nominal speed, its
/// progress along the path scaled by the received speed scaling (path-consistent time scaling,
/// as the UR controller does), the scaling rate changing no faster than its limits, so
/// stopping takes time and distance. Without a fresh scaling it stops by itself. At a waypoint
/// where the path's velocity changes the robot crosses no faster than it can change each
/// joint's velocity within one step at its limit (a reversal: at rest, landing on it; a slight
/// bend: a little slower), its rate falling within the joints' limits on the way there (a jump
/// of joint velocity would be an infinite acceleration). At the end it arrives at rest.

#include <cstdint>
#include <vector>

namespace cobot_guard::sim {

struct TrajectoryPoint {
  double t_s = 0.0;       ///< time at nominal speed
  std::vector<double> q;  ///< joint positions
};

struct PlantParams {
  double scale_decel_per_s = 0.0;  ///< max decrease of the time-scaling rate [1/s]; 0: none
  double scale_accel_per_s = 0.0;  ///< max increase [1/s]
  double scaling_timeout_s = 0.0;  ///< no scaling for this long: command 0
  bool loop = false;               ///< restart the trajectory at its end
  /// Each joint's acceleration limit [rad/s^2 or m/s^2] (empty: none). The rate of the path's
  /// time scaling then changes no faster than every joint can follow: on a segment where joint
  /// j moves at q'_j per unit of nominal time, |d rate / dt| <= a_j / |q'_j| (the path is
  /// piecewise linear, so q'' = 0 within a segment). Braking is physics, not a stopping model.
  std::vector<double> joint_accel_max;
  /// The controller applies a received scaling this long after it arrived [s].
  double command_delay_s = 0.0;
};

class RobotPlant {
 public:
  RobotPlant(std::vector<TrajectoryPoint> trajectory, const PlantParams& params);

  /// A speed-scaling sample arrived at time now_s.
  void on_scaling(double now_s, double scale) noexcept;
  /// Advances by dt_s to now_s (after the step).
  void step(double now_s, double dt_s) noexcept;

  [[nodiscard]] const std::vector<double>& q() const noexcept { return q_; }
  [[nodiscard]] const std::vector<double>& qd() const noexcept { return qd_; }
  [[nodiscard]] double rate() const noexcept { return rate_; }  ///< actual ds/dt in [0, 1]
  /// The rate of the last step's own motion (the landing step on a stop moves at its rate,
  /// though rate() is 0 after it).
  [[nodiscard]] double step_rate() const noexcept { return step_rate_; }
  [[nodiscard]] double path_time_s() const noexcept { return s_; }  ///< progress, nominal time
  [[nodiscard]] bool finished() const noexcept { return finished_; }
  /// The fastest fall of the rate, a stop's: the joints' limit on the present segment (or the
  /// plant's own limit); +inf on a hold, where no joint moves [1/s].
  [[nodiscard]] double rate_fall_limit_per_s() const noexcept;
  /// The fastest rise of the rate the plant can make now (its own limit and the joints' on the
  /// present segment) [1/s].
  [[nodiscard]] double rate_rise_limit_per_s() const noexcept;

 private:
  void sample(double s, std::vector<double>& q) const noexcept;

  std::vector<TrajectoryPoint> traj_;
  PlantParams params_;
  double s_ = 0.0;
  double rate_ = 0.0;
  double commanded_ = 0.0;
  double last_scaling_s_ = -1.0;
  bool finished_ = false;
  std::vector<double> q_, qd_;
  std::vector<double> path_q_;     ///< the path's joint positions at s (the joints follow them)
  std::vector<double> path_prev_;  ///< the same at the previous step
  struct Pending {
    double apply_s = 0.0;
    double scale = 0.0;
  };
  std::vector<Pending> pending_;  ///< received, not yet applied (command_delay_s)
  /// Per waypoint, per joint: the change of nominal joint velocity there [rad/s per unit rate].
  std::vector<std::vector<double>> jump_;
  bool resting_ = false;
  double step_rate_ = 0.0;  ///< landed on a stop waypoint: the next step stays at rest
  /// The fastest rate at which waypoint k is crossed: each joint's velocity change there made
  /// within one step at its acceleration limit (0 at the end; +inf without limits).
  [[nodiscard]] double corner_rate(std::size_t k, double dt_s) const noexcept;
  /// The fastest change of the rate the joints allow on the segment at s [1/s].
  [[nodiscard]] double joint_rate_limit(double s) const noexcept;
};

}  // namespace cobot_guard::sim
