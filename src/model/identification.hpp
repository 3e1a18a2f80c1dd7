#pragma once
/// The model linear in its dynamic parameters (seed Ex.1.3), its base parameters, and their
/// least-squares identification (seed Ex.1.4). Offline code: it uses heap-backed Eigen types.

#include <Eigen/Core>
#include <random>
#include <string>
#include <vector>

#include "model/dynamics.hpp"

namespace cobot_guard {

/// Regressor Y(q, qd, qdd) (n x 10n) with tau = Y Pi for the standard parameters Pi (10 per
/// link, order of parameter_name) and gravity model.g_B. Column k is inverse dynamics with
/// Pi = e_k (the model is linear in Pi). Needs forward_kinematics.
void regressor(const RobotModel& model, const RobotData& data, DynamicsData& dyn,
               std::span<const double> qd, std::span<const double> qdd, Eigen::MatrixXd& Y);

/// The standard parameter vector of the model (payload included in the last link).
[[nodiscard]] Eigen::VectorXd standard_parameters(const RobotModel& model);

/// Base parameters beta = K Pi: the identifiable combinations of the standard parameters,
/// found by QR with column pivoting of a regressor stacked over random samples.
struct BaseParameters {
  Eigen::Index rank = 0;
  std::vector<Eigen::Index> independent;    ///< standard columns kept, one per base parameter
  Eigen::MatrixXd K;                        ///< rank x 10n
  std::vector<std::string> expressions;     ///< "m_1 + 1 m_2", one per base parameter
  std::vector<std::string> unidentifiable;  ///< standard parameters absent from every beta
  /// Standard parameters that appear in some beta but cannot be identified alone (seed
  /// Ex.1.4: m_1 of seed_pr only in m_1 + m_2), and those that can.
  std::vector<std::string> only_in_combinations;
  std::vector<std::string> identifiable_alone;
  double tolerance = 0.0;  ///< rank threshold used on |R_ii| / |R_00|
};

/// Finds the base parameters of a model from `samples` random states (seeded).
[[nodiscard]] BaseParameters base_parameters(const RobotModel& model, int samples = 40,
                                             std::uint32_t seed = 1);

/// True when the functional w^T Pi can be identified (w lies in the row space of K).
[[nodiscard]] bool identifiable(const BaseParameters& base, const Eigen::VectorXd& w);

/// One recorded sample; qd, qdd may come from differentiation.
struct DynamicsSample {
  std::vector<double> q, qd, qdd, tau;
};

/// Result of a least-squares identification of the base parameters.
struct IdentificationResult {
  Eigen::VectorXd beta;           ///< estimate
  Eigen::VectorXd beta_std;       ///< standard deviation of each estimate
  Eigen::VectorXd beta_model;     ///< K Pi of the model file, for comparison
  Eigen::VectorXd residual_rms;   ///< per joint [N m or N]
  double condition_number = 0.0;  ///< of the stacked base regressor
  std::size_t samples = 0;
};

/// Least squares over the stacked base regressor: beta = W_b^# tau (left pseudoinverse via
/// SVD). Throws std::invalid_argument with a reason for too few or inconsistent samples.
[[nodiscard]] IdentificationResult identify(const RobotModel& model, const BaseParameters& base,
                                            const std::vector<DynamicsSample>& samples);

/// Savitzky-Golay (window 2 half + 1, quadratic) first and second derivatives of uniformly
/// sampled signals; the `half` samples at each end are dropped. Throws std::invalid_argument
/// for non-uniform or too short time vectors.
struct Derivatives {
  std::size_t first = 0;                    ///< index of the first sample with derivatives
  std::vector<std::vector<double>> d1, d2;  ///< [sample][joint]
};
[[nodiscard]] Derivatives savitzky_golay(const std::vector<double>& t_s,
                                         const std::vector<std::vector<double>>& q,
                                         std::size_t half);

}  // namespace cobot_guard
