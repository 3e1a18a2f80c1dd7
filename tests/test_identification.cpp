// The model linear in its parameters (seed Ex.1.3), base parameters and least-squares
// identification (seed Ex.1.4), and the identify command with its CSV input.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "config/config.hpp"
#include "model/identification.hpp"
#include "support/test_support.hpp"

namespace cg = cobot_guard;
using Eigen::VectorXd;

namespace {

cg::RobotModel robot(const std::string& name) {
  return cg::load_robot_model(cg::test::source_path("config/robots/" + name + ".yaml"));
}

/// Index of a standard parameter by name ("m_1", "Izz_2").
Eigen::Index param(const cg::RobotModel& m, const std::string& name) {
  for (std::size_t k = 0; k < cg::kParamsPerLink * m.dof(); ++k) {
    if (cg::parameter_name(k / cg::kParamsPerLink + 1, k % cg::kParamsPerLink) == name) {
      return static_cast<Eigen::Index>(k);
    }
  }
  ADD_FAILURE() << "no parameter " << name;
  return 0;
}

/// An exciting trajectory: per joint a 3-harmonic Fourier series around mid-range, amplitude
/// 30 % of the half range, analytic velocity and acceleration.
struct Trajectory {
  std::vector<double> q, qd, qdd;
};
Trajectory fourier(const cg::RobotModel& m, double t, std::uint32_t seed) {
  std::mt19937 rng(seed);
  Trajectory x;
  for (std::size_t i = 0; i < m.dof(); ++i) {
    const cg::JointModel& j = m.joints[i];
    const double mid = 0.5 * (j.position_min + j.position_max);
    const double half = 0.5 * (j.position_max - j.position_min);
    double q = mid, qd = 0, qdd = 0;
    for (int h = 1; h <= 3; ++h) {
      const double a = std::uniform_real_distribution<double>(-0.1, 0.1)(rng) * half;
      const double w = 0.6 * h + 0.17 * static_cast<double>(i);
      const double ph = std::uniform_real_distribution<double>(0, 6.28)(rng);
      q += a * std::sin(w * t + ph);
      qd += a * w * std::cos(w * t + ph);
      qdd += -a * w * w * std::sin(w * t + ph);
    }
    x.q.push_back(q);
    x.qd.push_back(qd);
    x.qdd.push_back(qdd);
  }
  return x;
}

std::vector<double> torques(const cg::RobotModel& m, const Trajectory& x) {
  cg::RobotData data;
  cg::DynamicsData dyn;
  std::array<cg::LinkParams, cg::kMaxJoints> p{};
  cg::link_params(m, std::span(p.data(), m.dof()));
  cg::forward_kinematics(m, data, x.q);
  cg::inverse_dynamics(m, data, dyn, std::span<const cg::LinkParams>(p.data(), m.dof()), x.qd,
                       x.qdd, m.g_B);
  return {dyn.tau.data(), dyn.tau.data() + dyn.tau.size()};
}

}  // namespace

// seed Ex.1.3/1.4: the identifiable combinations are m1 + m2, m2 l2 and m2 l2^2 + I2; m1 alone
// is not identifiable. In the project's parameters (about frame 2's origin, a2 = 0.6 m from
// joint 2): m2 l2 = mx_2 + a2 m_2 and m2 l2^2 + I2 = Izz_2 + 2 a2 mx_2 + a2^2 m_2. The seed
// assumes the centre of mass on the link axis; the general model has one more, my_2.
TEST(BaseParameters, SeedPrReproducesTheSeed) {
  const cg::RobotModel m = robot("seed_pr");
  const cg::BaseParameters base = cg::base_parameters(m);
  EXPECT_EQ(base.rank, 4);
  const auto N = static_cast<Eigen::Index>(cg::kParamsPerLink * m.dof());
  const double a2 = 0.6;
  const auto e = [&](std::initializer_list<std::pair<const char*, double>> terms) {
    VectorXd w = VectorXd::Zero(N);
    for (const auto& [name, c] : terms)
      w[param(m, name)] += c;
    return w;
  };
  EXPECT_TRUE(cg::identifiable(base, e({{"m_1", 1}, {"m_2", 1}})));
  EXPECT_TRUE(cg::identifiable(base, e({{"mx_2", 1}, {"m_2", a2}})));
  EXPECT_TRUE(cg::identifiable(base, e({{"Izz_2", 1}, {"mx_2", 2 * a2}, {"m_2", a2 * a2}})));
  EXPECT_TRUE(cg::identifiable(base, e({{"my_2", 1}})));
  EXPECT_FALSE(cg::identifiable(base, e({{"m_1", 1}})));  // seed Ex.1.4
  EXPECT_FALSE(cg::identifiable(base, e({{"m_2", 1}})));
  EXPECT_FALSE(cg::identifiable(base, e({{"Izz_1", 1}})));
  // The values of the seed's combinations from the model file's physical numbers.
  const VectorXd Pi = cg::standard_parameters(m);
  EXPECT_NEAR(e({{"m_1", 1}, {"m_2", 1}}).dot(Pi), 8.0 + 3.0, 1e-12);
  EXPECT_NEAR(e({{"mx_2", 1}, {"m_2", a2}}).dot(Pi), 3.0 * 0.35, 1e-12);
  EXPECT_NEAR(e({{"Izz_2", 1}, {"mx_2", 2 * a2}, {"m_2", a2 * a2}}).dot(Pi),
              3.0 * 0.35 * 0.35 + 0.12, 1e-12);
  EXPECT_EQ(base.expressions.at(0), "m_1 + m_2");
  // The report says so: m_1 appears only in combinations; my_2 alone is identifiable.
  const auto has = [](const std::vector<std::string>& v, const char* s) {
    return std::find(v.begin(), v.end(), s) != v.end();
  };
  EXPECT_TRUE(has(base.only_in_combinations, "m_1"));
  EXPECT_TRUE(has(base.only_in_combinations, "m_2"));
  EXPECT_TRUE(has(base.identifiable_alone, "my_2"));
  EXPECT_TRUE(has(base.unidentifiable, "Izz_1"));
  EXPECT_EQ(base.identifiable_alone.size(), 1u);
}

// Known base-parameter counts without friction: 36 for a 6R arm of the UR/PUMA family
// (Khalil and Dombre), 43 for the Panda (Gaz et al., RA-L 2019).
TEST(BaseParameters, CountsOfTheBundledArms) {
  EXPECT_EQ(cg::base_parameters(robot("ur5e")).rank, 36);
  EXPECT_EQ(cg::base_parameters(robot("panda")).rank, 43);
}

class Regressor : public ::testing::TestWithParam<const char*> {};

TEST_P(Regressor, YPiEqualsTheFullModelAndTheBaseReductionIsExact) {
  const cg::RobotModel m = robot(GetParam());
  const cg::BaseParameters base = cg::base_parameters(m);
  const VectorXd Pi = cg::standard_parameters(m);
  const VectorXd beta = base.K * Pi;
  cg::RobotData data;
  cg::DynamicsData dyn;
  Eigen::MatrixXd Y;
  for (int k = 0; k < 20; ++k) {
    const Trajectory x = fourier(m, 0.37 * k, cg::test::test_seed() + static_cast<unsigned>(k));
    const std::vector<double> tau = torques(m, x);
    cg::forward_kinematics(m, data, x.q);
    cg::regressor(m, data, dyn, x.qd, x.qdd, Y);
    const VectorXd tau_y = Y * Pi;
    Eigen::MatrixXd Yb(Y.rows(), base.rank);
    for (Eigen::Index b = 0; b < base.rank; ++b) {
      Yb.col(b) = Y.col(base.independent[static_cast<std::size_t>(b)]);
    }
    for (std::size_t i = 0; i < m.dof(); ++i) {
      const auto r = static_cast<Eigen::Index>(i);
      EXPECT_NEAR(tau_y[r], tau[i], 1e-9 * std::max(1.0, std::abs(tau[i]))) << GetParam();
      EXPECT_NEAR((Yb * beta)[r], tau[i], 1e-7 * std::max(1.0, std::abs(tau[i]))) << GetParam();
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, Regressor, ::testing::Values("seed_pr", "ur5e", "panda"));

class Identify : public ::testing::TestWithParam<const char*> {};

// Torque noise of 0.05 N m (0.05 N) at 500 samples: every estimate lies within 5 of its own
// standard deviations of the true value, and without noise it is exact.
TEST_P(Identify, RecoversTheBaseParametersFromNoisyData) {
  const cg::RobotModel m = robot(GetParam());
  const cg::BaseParameters base = cg::base_parameters(m);
  const VectorXd truth = base.K * cg::standard_parameters(m);
  std::mt19937 rng(cg::test::test_seed());
  std::normal_distribution<double> noise(0.0, 0.05);
  std::vector<cg::DynamicsSample> clean, noisy;
  for (int k = 0; k < 500; ++k) {
    const Trajectory x = fourier(m, 0.02 * k, 99);
    cg::DynamicsSample s{x.q, x.qd, x.qdd, torques(m, x)};
    clean.push_back(s);
    for (double& t : s.tau)
      t += noise(rng);
    noisy.push_back(s);
  }
  const cg::IdentificationResult exact = cg::identify(m, base, clean);
  EXPECT_LT((exact.beta - truth).norm(), 1e-6 * std::max(1.0, truth.norm())) << GetParam();
  const cg::IdentificationResult r = cg::identify(m, base, noisy);
  ASSERT_EQ(r.beta.size(), truth.size());
  for (Eigen::Index b = 0; b < truth.size(); ++b) {
    EXPECT_LE(std::abs(r.beta[b] - truth[b]), 5.0 * r.beta_std[b] + 1e-9)
        << GetParam() << " " << base.expressions[static_cast<std::size_t>(b)];
  }
  for (Eigen::Index i = 0; i < r.residual_rms.size(); ++i) {
    EXPECT_NEAR(r.residual_rms[i], 0.05, 0.01) << GetParam() << " joint " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, Identify, ::testing::Values("seed_pr", "ur5e", "panda"));

TEST(Identify, ATrajectoryThatExcitesNothingIsRefused) {
  const cg::RobotModel m = robot("ur5e");
  const cg::BaseParameters base = cg::base_parameters(m);
  std::vector<cg::DynamicsSample> still;
  for (int k = 0; k < 200; ++k) {
    cg::DynamicsSample s{std::vector<double>(6, 0.1), std::vector<double>(6, 0.0),
                         std::vector<double>(6, 0.0), std::vector<double>(6, 0.0)};
    still.push_back(s);
  }
  EXPECT_THROW((void)cg::identify(m, base, still), std::invalid_argument);
}

TEST(SavitzkyGolay, ExactOnQuadratics) {
  // q = 1 + 2 t - 3 t^2: qd = 2 - 6 t, qdd = -6 exactly for a quadratic fit.
  std::vector<double> t;
  std::vector<std::vector<double>> q;
  for (int k = 0; k < 50; ++k) {
    const double tk = 0.01 * k;
    t.push_back(tk);
    q.push_back({1 + 2 * tk - 3 * tk * tk});
  }
  const cg::Derivatives d = cg::savitzky_golay(t, q, 3);
  ASSERT_EQ(d.d1.size(), 44u);
  for (std::size_t k = 0; k < d.d1.size(); ++k) {
    const double tk = t[d.first + k];
    EXPECT_NEAR(d.d1[k][0], 2 - 6 * tk, 1e-9);
    EXPECT_NEAR(d.d2[k][0], -6.0, 1e-6);
  }
  t[10] += 0.002;  // non-uniform
  EXPECT_THROW((void)cg::savitzky_golay(t, q, 3), std::invalid_argument);
}

// ---------------------------------------------------------------- the command
namespace {

/// Writes a seed_pr log at 1 kHz with positions and torques only (the differentiated path).
std::filesystem::path write_seed_log(const std::string& name, double dt) {
  const cg::RobotModel m = robot("seed_pr");
  const std::filesystem::path file = cg::test::write_temp(name, "");
  std::ofstream out(file);
  out << "# seed_pr excitation, positions and torques only\n";
  out << "t_s,q1_m,q2_rad,tau1_n,tau2_n_m\n";
  out.precision(17);
  for (int k = 0; k < 4000; ++k) {
    const double t = dt * k;
    const Trajectory x = fourier(m, t, 5);
    const std::vector<double> tau = torques(m, x);
    out << t << "," << x.q[0] << "," << x.q[1] << "," << tau[0] << "," << tau[1] << "\n";
  }
  return file;
}

}  // namespace

TEST(IdentifyCommand, DifferentiatedLogOfSeedPr) {
  const auto file = write_seed_log("seed_log.csv", 0.001);
  const auto r = cg::test::run_command(
      {cg::test::binary_path().string(), "identify", "--robot",
       cg::test::source_path("config/robots/seed_pr.yaml").string(), "--log", file.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["base_parameters"].size(), 4u);
  EXPECT_EQ(j["base_parameters"][0]["expression"], "m_1 + m_2");
  EXPECT_EQ(j["only_in_combinations"][0], "m_1");
  // Derivatives from a 11-sample quadratic fit at 1 kHz: within 0.5 % of the truth.
  for (const auto& p : j["base_parameters"]) {
    const double truth = p["model_value"].get<double>();
    EXPECT_NEAR(p["estimate"].get<double>(), truth, 0.005 * std::max(1.0, std::abs(truth)))
        << p["expression"];
  }
  EXPECT_NE(j["rates"].get<std::string>().find("Savitzky-Golay"), std::string::npos);
}

TEST(IdentifyCommand, BadCsvGetsAClearErrorAndExitTwo) {
  const std::string robot_file = cg::test::source_path("config/robots/seed_pr.yaml").string();
  struct Case {
    const char* name;
    const char* text;
    const char* expected;
  };
  const Case cases[] = {
      {"not a number", "t_s,q1_m,q2_rad,tau1_n,tau2_n_m\n0,0.5,0.1,1,2\n0.001,0.5,abc,1,2\n",
       "bad.csv:3: column 'q2_rad': 'abc' is not a finite number"},
      {"missing column", "t_s,q1_m,q2_rad,tau1_n\n0,0.5,0.1,1\n",
       "bad.csv:1: missing column 'tau2_n_m'"},
      {"short row", "t_s,q1_m,q2_rad,tau1_n,tau2_n_m\n0,0.5,0.1,1\n",
       "bad.csv:2: 4 values, the header has 5"},
      {"nan", "t_s,q1_m,q2_rad,tau1_n,tau2_n_m\n0,0.5,nan,1,2\n", "'nan' is not a finite number"},
      {"non-uniform time",
       "t_s,q1_m,q2_rad,tau1_n,tau2_n_m\n0,0.5,0.1,1,2\n0.001,0.5,0.1,1,2\n0.003,0.5,0.1,1,2\n"
       "0.004,0.5,0.1,1,2\n0.005,0.5,0.1,1,2\n0.006,0.5,0.1,1,2\n0.007,0.5,0.1,1,2\n"
       "0.008,0.5,0.1,1,2\n0.009,0.5,0.1,1,2\n0.010,0.5,0.1,1,2\n0.011,0.5,0.1,1,2\n",
       "bad.csv:4: column 't_s': step 0.002000 s differs from the first step 0.001000 s"},
      {"empty", "", "bad.csv:1: empty file"},
  };
  for (const Case& c : cases) {
    const auto file = cg::test::write_temp("bad.csv", c.text);
    const auto r = cg::test::run_command({cg::test::binary_path().string(), "identify", "--robot",
                                          robot_file, "--log", file.string()});
    EXPECT_EQ(r.exit_code, 2) << c.name;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << c.name << ": " << r.err;
  }
}
