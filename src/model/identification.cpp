#include "model/identification.hpp"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace cobot_guard {

void regressor(const RobotModel& model, const RobotData& data, DynamicsData& dyn,
               std::span<const double> qd, std::span<const double> qdd, Eigen::MatrixXd& Y) {
  const std::size_t n = model.dof();
  const std::size_t N = kParamsPerLink * n;
  Y.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(N));
  std::vector<double> Pi(N, 0.0);
  std::array<LinkParams, kMaxJoints> params{};
  for (std::size_t k = 0; k < N; ++k) {
    Pi[k] = 1.0;
    params_from_vector(Pi, std::span(params.data(), n));
    inverse_dynamics(model, data, dyn, std::span<const LinkParams>(params.data(), n), qd, qdd,
                     model.g_B);
    Y.col(static_cast<Eigen::Index>(k)) = dyn.tau;
    Pi[k] = 0.0;
  }
}

Eigen::VectorXd standard_parameters(const RobotModel& model) {
  const std::size_t n = model.dof();
  std::array<LinkParams, kMaxJoints> params{};
  link_params(model, std::span(params.data(), n));
  Eigen::VectorXd Pi(static_cast<Eigen::Index>(kParamsPerLink * n));
  params_to_vector(std::span<const LinkParams>(params.data(), n),
                   std::span(Pi.data(), static_cast<std::size_t>(Pi.size())));
  return Pi;
}

namespace {

std::string format_coefficient(double c) {
  std::ostringstream s;
  s.precision(6);
  s << c;
  return s.str();
}

}  // namespace

BaseParameters base_parameters(const RobotModel& model, int samples, std::uint32_t seed) {
  const std::size_t n = model.dof();
  const auto N = static_cast<Eigen::Index>(kParamsPerLink * n);
  std::mt19937 rng(seed);
  Eigen::MatrixXd W(static_cast<Eigen::Index>(n) * samples, N);
  RobotData data;
  DynamicsData dyn;
  Eigen::MatrixXd Y;
  std::vector<double> q(n), qd(n), qdd(n);
  for (int s = 0; s < samples; ++s) {
    for (std::size_t i = 0; i < n; ++i) {
      const JointModel& j = model.joints[i];
      q[i] = std::uniform_real_distribution<double>(j.position_min, j.position_max)(rng);
      qd[i] = std::uniform_real_distribution<double>(-j.velocity_max, j.velocity_max)(rng);
      qdd[i] = std::uniform_real_distribution<double>(-j.acceleration_max, j.acceleration_max)(rng);
    }
    forward_kinematics(model, data, q);
    regressor(model, data, dyn, qd, qdd, Y);
    W.middleRows(static_cast<Eigen::Index>(n) * s, static_cast<Eigen::Index>(n)) = Y;
  }
  // Scale columns to unit norm so the rank test does not depend on parameter units.
  // Columns at rounding level (a parameter with no effect, like a first moment along a joint
  // axis) are exactly zero: scaling them up would turn rounding noise into rank.
  Eigen::VectorXd scale(N);
  const double max_norm = W.colwise().norm().maxCoeff();
  for (Eigen::Index k = 0; k < N; ++k) {
    const double norm = W.col(k).norm();
    if (norm <= 1e-10 * max_norm) {
      W.col(k).setZero();
      scale[k] = 1.0;
    } else {
      scale[k] = norm;
      W.col(k) /= norm;
    }
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(W);
  BaseParameters base;
  base.tolerance = 1e-8;
  const Eigen::MatrixXd R = qr.matrixR().triangularView<Eigen::Upper>();
  const double r00 = std::abs(R(0, 0));
  Eigen::Index r = 0;
  while (r < std::min(W.rows(), N) && std::abs(R(r, r)) > base.tolerance * r00)
    ++r;
  base.rank = r;
  const auto perm = qr.colsPermutation().indices();
  // W P = Q [R11 R12]: dependent columns W2 = W1 X with X = R11^-1 R12.
  const Eigen::MatrixXd X =
      R.topLeftCorner(r, r).triangularView<Eigen::Upper>().solve(R.topRightCorner(r, N - r));
  base.K = Eigen::MatrixXd::Zero(r, N);
  for (Eigen::Index b = 0; b < r; ++b) {
    const Eigen::Index col = perm[b];
    base.independent.push_back(col);
    base.K(b, col) = 1.0;
    for (Eigen::Index d = 0; d < N - r; ++d) {
      // Undo the column scaling: beta_b = Pi_col + sum X_bd (s_dep / s_col) Pi_dep.
      const Eigen::Index dep = perm[r + d];
      double x = X(b, d) * scale[dep] / scale[col];
      if (std::abs(x) < 1e-9)
        x = 0.0;
      base.K(b, dep) = x;
    }
  }
  for (Eigen::Index b = 0; b < r; ++b) {
    std::string e;
    for (Eigen::Index k = 0; k < N; ++k) {
      const double c = base.K(b, k);
      if (c == 0.0)
        continue;
      const std::string name = parameter_name(static_cast<std::size_t>(k) / kParamsPerLink + 1,
                                              static_cast<std::size_t>(k) % kParamsPerLink);
      if (!e.empty())
        e += c < 0 ? " - " : " + ";
      else if (c < 0)
        e += "-";
      if (std::abs(std::abs(c) - 1.0) > 1e-12)
        e += format_coefficient(std::abs(c)) + " ";
      e += name;
    }
    base.expressions.push_back(e);
  }
  for (Eigen::Index k = 0; k < N; ++k) {
    const std::string name = parameter_name(static_cast<std::size_t>(k) / kParamsPerLink + 1,
                                            static_cast<std::size_t>(k) % kParamsPerLink);
    if (base.K.col(k).cwiseAbs().maxCoeff() == 0.0) {
      base.unidentifiable.push_back(name);
    } else if (identifiable(base, Eigen::VectorXd::Unit(N, k))) {
      base.identifiable_alone.push_back(name);
    } else {
      base.only_in_combinations.push_back(name);
    }
  }
  return base;
}

bool identifiable(const BaseParameters& base, const Eigen::VectorXd& w) {
  // Project w on the row space of K; identifiable iff nothing is left over.
  const Eigen::MatrixXd Kt = base.K.transpose();
  const Eigen::VectorXd coeff = Kt.colPivHouseholderQr().solve(w);
  return (Kt * coeff - w).norm() <= 1e-9 * std::max(1.0, w.norm());
}

IdentificationResult identify(const RobotModel& model, const BaseParameters& base,
                              const std::vector<DynamicsSample>& samples) {
  const std::size_t n = model.dof();
  const auto rows = static_cast<Eigen::Index>(n * samples.size());
  if (samples.size() * n < static_cast<std::size_t>(base.rank) * 2) {
    throw std::invalid_argument("too few samples: " + std::to_string(samples.size()) + " for " +
                                std::to_string(base.rank) + " base parameters");
  }
  Eigen::MatrixXd Wb(rows, base.rank);
  Eigen::VectorXd tau(rows);
  RobotData data;
  DynamicsData dyn;
  Eigen::MatrixXd Y;
  for (std::size_t s = 0; s < samples.size(); ++s) {
    const DynamicsSample& x = samples[s];
    if (x.q.size() != n || x.qd.size() != n || x.qdd.size() != n || x.tau.size() != n) {
      throw std::invalid_argument("sample " + std::to_string(s) + ": expected " +
                                  std::to_string(n) + " values of q, qd, qdd and tau");
    }
    forward_kinematics(model, data, x.q);
    regressor(model, data, dyn, x.qd, x.qdd, Y);
    const auto r0 = static_cast<Eigen::Index>(n * s);
    for (Eigen::Index b = 0; b < base.rank; ++b) {
      Wb.block(r0, b, static_cast<Eigen::Index>(n), 1) =
          Y.col(base.independent[static_cast<std::size_t>(b)]);
    }
    for (std::size_t i = 0; i < n; ++i)
      tau[r0 + static_cast<Eigen::Index>(i)] = x.tau[i];
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Wb, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd sv = svd.singularValues();
  IdentificationResult r;
  r.samples = samples.size();
  r.condition_number = sv[sv.size() - 1] > 0 ? sv[0] / sv[sv.size() - 1] : INFINITY;
  if (!std::isfinite(r.condition_number) || r.condition_number > 1e12) {
    throw std::invalid_argument(
        "the recorded motion does not excite every base parameter (condition number " +
        format_coefficient(r.condition_number) + "): record a richer trajectory");
  }
  r.beta = svd.solve(tau);
  const Eigen::VectorXd e = tau - Wb * r.beta;
  r.residual_rms = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  for (Eigen::Index k = 0; k < rows; ++k)
    r.residual_rms[k % static_cast<Eigen::Index>(n)] += e[k] * e[k];
  r.residual_rms = (r.residual_rms / static_cast<double>(samples.size())).cwiseSqrt();
  // Covariance sigma^2 (W^T W)^-1 = sigma^2 V S^-2 V^T.
  const double dof = static_cast<double>(rows - base.rank);
  const double sigma2 = dof > 0 ? e.squaredNorm() / dof : 0.0;
  const Eigen::MatrixXd V = svd.matrixV();
  r.beta_std = (V * sv.cwiseInverse().cwiseAbs2().asDiagonal() * V.transpose())
                   .diagonal()
                   .cwiseMax(0.0)
                   .cwiseSqrt() *
               std::sqrt(sigma2);
  r.beta_model = base.K * standard_parameters(model);
  return r;
}

Derivatives savitzky_golay(const std::vector<double>& t_s,
                           const std::vector<std::vector<double>>& q, std::size_t half) {
  const std::size_t m = t_s.size();
  if (half < 1)
    throw std::invalid_argument("derivative window half-width must be >= 1");
  if (m < 2 * half + 1) {
    throw std::invalid_argument("too few samples (" + std::to_string(m) +
                                ") for the derivative window of " + std::to_string(2 * half + 1));
  }
  const double dt = (t_s.back() - t_s.front()) / static_cast<double>(m - 1);
  if (!(dt > 0.0))
    throw std::invalid_argument("time must increase");
  for (std::size_t k = 1; k < m; ++k) {
    const double step = t_s[k] - t_s[k - 1];
    if (std::abs(step - dt) > 0.01 * dt) {
      throw std::invalid_argument("sampling is not uniform at sample " + std::to_string(k) +
                                  " (step " + format_coefficient(step) + " s, mean " +
                                  format_coefficient(dt) +
                                  " s): differentiation needs uniform "
                                  "sampling; log qd and qdd instead");
    }
  }
  // Quadratic least-squares fit over i = -h..h: derivative weights
  // d1: i / (dt sum i^2), d2: 2 (i^2 - S2/W) / (dt^2 (sum i^4 - S2^2 / W)).
  const double h = static_cast<double>(half);
  const double W = 2 * h + 1;
  double S2 = 0, S4 = 0;
  for (double i = -h; i <= h; ++i) {
    S2 += i * i;
    S4 += i * i * i * i;
  }
  Derivatives d;
  d.first = half;
  const std::size_t n = q.empty() ? 0 : q[0].size();
  for (std::size_t k = half; k + half < m; ++k) {
    std::vector<double> v1(n, 0.0), v2(n, 0.0);
    for (std::size_t j = 0; j < n; ++j) {
      for (std::size_t o = 0; o <= 2 * half; ++o) {
        const double i = static_cast<double>(o) - h;
        const double y = q[k + o - half][j];
        v1[j] += i * y / (dt * S2);
        v2[j] += 2.0 * (i * i - S2 / W) * y / (dt * dt * (S4 - S2 * S2 / W));
      }
    }
    d.d1.push_back(std::move(v1));
    d.d2.push_back(std::move(v2));
  }
  return d;
}

}  // namespace cobot_guard
