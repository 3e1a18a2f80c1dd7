#pragma once
/// A simulated robot driven by joint velocity commands (hand guiding): the commands are
/// integrated into a position reference, q_ref += qd_cmd dt, which a joint position loop of
/// bandwidth omega = 2 pi f_b tracks as a first-order lag, qd = omega (q_ref - q), discretised
/// exactly: q+ = q_ref + (q - q_ref) exp(-omega dt). A command older than the timeout counts
/// as zero (the reference holds), so a silent monitor leaves the robot standing.

#include <vector>

namespace cobot_guard::sim {

struct VelocityPlantParams {
  double bandwidth_hz = 0.0;       ///< position loop bandwidth f_b [Hz]
  double command_timeout_s = 0.0;  ///< older commands count as zero
};

class VelocityPlant {
 public:
  VelocityPlant(std::vector<double> q0, const VelocityPlantParams& params);

  /// A velocity command (one per joint) arrived at now_s. Wrong size or non-finite: zero.
  void on_command(double now_s, const std::vector<double>& qd_cmd) noexcept;
  /// Advances by dt_s to now_s (after the step).
  void step(double now_s, double dt_s) noexcept;

  [[nodiscard]] const std::vector<double>& q() const noexcept { return q_; }
  [[nodiscard]] const std::vector<double>& qd() const noexcept { return qd_; }
  [[nodiscard]] const std::vector<double>& q_ref() const noexcept { return q_ref_; }

 private:
  VelocityPlantParams params_;
  std::vector<double> q_, qd_, q_ref_, cmd_;
  double last_command_s_ = -1.0;
};

}  // namespace cobot_guard::sim
