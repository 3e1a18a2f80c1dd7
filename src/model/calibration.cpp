#include "model/calibration.hpp"

#include <Eigen/QR>
#include <cmath>
#include <stdexcept>

namespace cobot_guard {

namespace {

double& dh_parameter(RobotModel& m, std::size_t k) {
  const std::size_t n = m.dof();
  JointModel& j = m.joints[k % n];
  switch (k / n) {
    case 0:
      return j.a_m;
    case 1:
      return j.alpha_rad;
    case 2:
      return j.d_m;
    default:
      return j.theta_rad;
  }
}

Eigen::Isometry3d tool_pose(const RobotModel& m, const std::vector<double>& q) {
  RobotData data;
  forward_kinematics(m, data, q);
  return data.X_BT;
}

struct Residuals {
  double position_rms = 0.0;
  double orientation_rms = 0.0;
};

Residuals residuals(const RobotModel& m, const std::vector<PoseMeasurement>& meas) {
  Residuals r;
  for (const PoseMeasurement& x : meas) {
    const Eigen::Matrix<double, 6, 1> e = pose_error(x.X_BT, tool_pose(m, x.q));
    r.position_rms += e.head<3>().squaredNorm();
    r.orientation_rms += e.tail<3>().squaredNorm();
  }
  r.position_rms = std::sqrt(r.position_rms / static_cast<double>(meas.size()));
  r.orientation_rms = std::sqrt(r.orientation_rms / static_cast<double>(meas.size()));
  return r;
}

}  // namespace

Eigen::Matrix<double, 6, 1> pose_error(const Eigen::Isometry3d& measured,
                                       const Eigen::Isometry3d& nominal) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = measured.translation() - nominal.translation();
  const Eigen::AngleAxisd aa(measured.linear() * nominal.linear().transpose());
  e.tail<3>() = aa.angle() * aa.axis();
  return e;
}

Eigen::MatrixXd calibration_matrix(const RobotModel& model, const std::vector<double>& q) {
  const std::size_t n = model.dof();
  Eigen::MatrixXd Phi(6, static_cast<Eigen::Index>(4 * n));
  RobotModel m = model;
  const Eigen::Isometry3d X0 = tool_pose(m, q);
  const double h = 1e-7;
  for (std::size_t k = 0; k < 4 * n; ++k) {
    double& p = dh_parameter(m, k);
    const double nominal = p;
    p = nominal + h;
    const Eigen::Matrix<double, 6, 1> plus = pose_error(tool_pose(m, q), X0);
    p = nominal - h;
    const Eigen::Matrix<double, 6, 1> minus = pose_error(tool_pose(m, q), X0);
    p = nominal;
    Phi.col(static_cast<Eigen::Index>(k)) = (plus - minus) / (2 * h);
  }
  return Phi;
}

CalibrationResult calibrate(const RobotModel& nominal,
                            const std::vector<PoseMeasurement>& measurements,
                            const CalibrationOptions& options) {
  const std::size_t n = nominal.dof();
  const std::size_t rows_per_pose = options.use_orientation ? 6 : 3;
  const auto P = static_cast<Eigen::Index>(4 * n);
  for (std::size_t l = 0; l < measurements.size(); ++l) {
    if (measurements[l].q.size() != n) {
      throw std::invalid_argument("measurement " + std::to_string(l) + ": expected " +
                                  std::to_string(n) + " joint values");
    }
  }
  if (measurements.size() * rows_per_pose < static_cast<std::size_t>(P)) {
    throw std::invalid_argument("too few measurements: " + std::to_string(measurements.size()) +
                                " poses give " +
                                std::to_string(measurements.size() * rows_per_pose) +
                                " equations for " + std::to_string(P) + " DH parameters");
  }
  CalibrationResult result;
  result.calibrated = nominal;
  static const char* kKind[4] = {"a", "alpha", "d", "theta"};
  for (std::size_t k = 0; k < 4 * n; ++k) {
    result.parameter_names.push_back(std::string(kKind[k / n]) + "_" + std::to_string(k % n + 1));
  }
  const Residuals before = residuals(nominal, measurements);
  result.position_rms_before_m = before.position_rms;
  result.orientation_rms_before_rad = before.orientation_rms;

  const auto rows = static_cast<Eigen::Index>(measurements.size() * rows_per_pose);
  std::vector<Eigen::Index> free;  // identifiable parameters, decided on the first iteration
  for (int it = 0; it < options.max_iterations; ++it) {
    Eigen::MatrixXd Phi(rows, P);
    Eigen::VectorXd dx(rows);
    for (std::size_t l = 0; l < measurements.size(); ++l) {
      const Eigen::MatrixXd Phi_l = calibration_matrix(result.calibrated, measurements[l].q);
      const Eigen::Matrix<double, 6, 1> e =
          pose_error(measurements[l].X_BT, tool_pose(result.calibrated, measurements[l].q));
      const auto r0 = static_cast<Eigen::Index>(l * rows_per_pose);
      const auto nr = static_cast<Eigen::Index>(rows_per_pose);
      Phi.middleRows(r0, nr) = Phi_l.topRows(nr);
      dx.segment(r0, nr) = e.head(nr);
    }
    if (free.empty()) {
      // Rank of the column-scaled stacked Phi; the pivoting keeps the best-conditioned
      // columns, the others cannot be told apart from them by these measurements.
      // A parameter that moves nothing has a column at finite-difference noise (about
      // 1e-9): it is zero, and scaling it up would turn that noise into rank.
      Eigen::MatrixXd S = Phi;
      const double max_norm = S.colwise().norm().maxCoeff();
      for (Eigen::Index k = 0; k < P; ++k) {
        const double norm = S.col(k).norm();
        if (norm <= 1e-6 * max_norm) {
          S.col(k).setZero();
        } else {
          S.col(k) /= norm;
        }
      }
      const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(S);
      const Eigen::MatrixXd R = qr.matrixR().triangularView<Eigen::Upper>();
      const double r00 = std::abs(R(0, 0));
      Eigen::Index rank = 0;
      while (rank < std::min(rows, P) && std::abs(R(rank, rank)) > options.rank_tolerance * r00) {
        ++rank;
      }
      const auto perm = qr.colsPermutation().indices();
      std::vector<bool> kept(static_cast<std::size_t>(P), false);
      for (Eigen::Index b = 0; b < rank; ++b)
        kept[static_cast<std::size_t>(perm[b])] = true;
      for (Eigen::Index k = 0; k < P; ++k) {
        if (kept[static_cast<std::size_t>(k)]) {
          free.push_back(k);
        } else {
          result.unidentifiable.push_back(result.parameter_names[static_cast<std::size_t>(k)]);
        }
      }
    }
    Eigen::MatrixXd Phi_free(rows, static_cast<Eigen::Index>(free.size()));
    for (std::size_t c = 0; c < free.size(); ++c) {
      Phi_free.col(static_cast<Eigen::Index>(c)) = Phi.col(free[c]);
    }
    // Delta zeta = Phi^# Delta x, left pseudoinverse (full column rank after the reduction).
    const Eigen::VectorXd dz = Phi_free.colPivHouseholderQr().solve(dx);
    for (std::size_t c = 0; c < free.size(); ++c) {
      dh_parameter(result.calibrated, static_cast<std::size_t>(free[c])) +=
          dz[static_cast<Eigen::Index>(c)];
    }
    result.iterations = it + 1;
    if (!dz.allFinite())
      break;
    if (dz.norm() < options.threshold) {
      result.converged = true;
      break;
    }
  }
  result.correction.resize(P);
  RobotModel nominal_copy = nominal;
  for (Eigen::Index k = 0; k < P; ++k) {
    result.correction[k] = dh_parameter(result.calibrated, static_cast<std::size_t>(k)) -
                           dh_parameter(nominal_copy, static_cast<std::size_t>(k));
  }
  const Residuals after = residuals(result.calibrated, measurements);
  result.position_rms_after_m = after.position_rms;
  result.orientation_rms_after_rad = after.orientation_rms;
  return result;
}

}  // namespace cobot_guard
