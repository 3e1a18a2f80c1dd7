#pragma once
/// Kinematic calibration by least squares (seed Ex.2): Delta x = Phi Delta zeta with
/// Phi = dk/d[a, alpha, d, theta] (6 x 4n), stacked over l poses and solved with the left
/// pseudoinverse, iterated to a threshold. Parameters that the measurements cannot tell apart
/// (rank deficiency of the stacked Phi) are detected, reported and left at their nominal
/// values instead of being given nonsense. Offline code.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "model/robot_model.hpp"

namespace cobot_guard {

/// One measurement: joint positions and the measured tool pose in the robot base frame.
struct PoseMeasurement {
  std::vector<double> q;
  Eigen::Isometry3d X_BT = Eigen::Isometry3d::Identity();
};

struct CalibrationOptions {
  bool use_orientation = true;  ///< false: positions only (3 rows per pose)
  int max_iterations = 50;
  double threshold = 1e-10;      ///< stop when |Delta zeta| falls below [m, rad]
  double rank_tolerance = 1e-9;  ///< on |R_ii| / |R_00| of the column-scaled stacked Phi
};

struct CalibrationResult {
  RobotModel calibrated;
  std::vector<std::string> parameter_names;  ///< 4n: a_1..a_n, alpha_1.., d_1.., theta_1..
  Eigen::VectorXd correction;                ///< calibrated - nominal, per parameter [m, rad]
  std::vector<std::string> unidentifiable;   ///< kept at nominal
  int iterations = 0;
  bool converged = false;
  double position_rms_before_m = 0.0;
  double position_rms_after_m = 0.0;
  double orientation_rms_before_rad = 0.0;
  double orientation_rms_after_rad = 0.0;
};

/// Pose error Delta x = [p_meas - p_nom; theta u] with theta u the rotation vector of
/// R_meas R_nom^T (small for a calibrated robot).
[[nodiscard]] Eigen::Matrix<double, 6, 1> pose_error(const Eigen::Isometry3d& measured,
                                                     const Eigen::Isometry3d& nominal);

/// Phi (6 x 4n) at q by central differences of forward kinematics of the tool pose.
[[nodiscard]] Eigen::MatrixXd calibration_matrix(const RobotModel& model,
                                                 const std::vector<double>& q);

/// Calibrates the DH parameters of `nominal`. Throws std::invalid_argument when there are too
/// few measurements or a measurement has the wrong number of joints.
[[nodiscard]] CalibrationResult calibrate(const RobotModel& nominal,
                                          const std::vector<PoseMeasurement>& measurements,
                                          const CalibrationOptions& options);

}  // namespace cobot_guard
