// Kinematic calibration (seed Ex.2): the calibration matrix against closed forms, recovery of
// perturbed DH parameters from noisy simulated measurements, detection of unidentifiable
// parameters, and the calibrate command.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "config/config.hpp"
#include "model/calibration.hpp"
#include "support/robot_helpers.hpp"
#include "support/test_support.hpp"

namespace cg = cobot_guard;

namespace {

cg::RobotModel robot(const std::string& name) {
  return cg::load_robot_model(cg::test::source_path("config/robots/" + name + ".yaml"));
}

Eigen::Isometry3d tool(const cg::RobotModel& m, const std::vector<double>& q) {
  cg::RobotData d;
  cg::forward_kinematics(m, d, q);
  return d.X_BT;
}

/// The "real" robot: every DH parameter off by up to 1 mm or 0.1 deg.
cg::RobotModel perturbed(const cg::RobotModel& m, std::mt19937& rng) {
  cg::RobotModel r = m;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (cg::JointModel& j : r.joints) {
    j.a_m += 1e-3 * u(rng);
    j.d_m += 1e-3 * u(rng);
    j.alpha_rad += 1.745e-3 * u(rng);
    j.theta_rad += 1.745e-3 * u(rng);
  }
  return r;
}

/// Measurements of the real robot with 20 um and 20 urad noise.
std::vector<cg::PoseMeasurement> measure(const cg::RobotModel& real, int count, std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, 2e-5);
  std::vector<cg::PoseMeasurement> out;
  for (int k = 0; k < count; ++k) {
    cg::PoseMeasurement m;
    m.q = cg::test::random_q(real, rng, 0.8);
    m.X_BT = tool(real, m.q);
    m.X_BT.translation() += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const Eigen::Vector3d w(noise(rng), noise(rng), noise(rng));
    m.X_BT.linear() =
        Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() * m.X_BT.linear();
    out.push_back(m);
  }
  return out;
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

}  // namespace

// Phi = dk/dzeta. For standard DH the columns of d_1 and theta_1 are closed forms: moving d_1
// translates everything along z_0; turning theta_1 rotates the tool about z_0.
TEST(CalibrationMatrix, FirstJointColumnsAreClosedForms) {
  const cg::RobotModel m = robot("ur5e");
  std::mt19937 rng(cg::test::test_seed());
  for (int k = 0; k < 10; ++k) {
    const std::vector<double> q = cg::test::random_q(m, rng, 0.8);
    const Eigen::MatrixXd Phi = cg::calibration_matrix(m, q);
    ASSERT_EQ(Phi.rows(), 6);
    ASSERT_EQ(Phi.cols(), 24);
    const Eigen::Vector3d p = tool(m, q).translation();
    const Eigen::Vector3d z0 = Eigen::Vector3d::UnitZ();
    const auto col = [&](const char* kind, int joint) {
      const int base = std::string(kind) == "a"       ? 0
                       : std::string(kind) == "alpha" ? 1
                       : std::string(kind) == "d"     ? 2
                                                      : 3;
      return Phi.col(base * 6 + joint - 1);
    };
    EXPECT_NEAR((col("d", 1).head<3>() - z0).norm(), 0.0, 1e-7);
    EXPECT_NEAR(col("d", 1).tail<3>().norm(), 0.0, 1e-7);
    EXPECT_NEAR((col("theta", 1).head<3>() - z0.cross(p)).norm(), 0.0, 1e-7);
    EXPECT_NEAR((col("theta", 1).tail<3>() - z0).norm(), 0.0, 1e-7);
  }
}

class Calibrate : public ::testing::TestWithParam<const char*> {};

TEST_P(Calibrate, RecoversPerturbedDhFromNoisyMeasurements) {
  const cg::RobotModel nominal = robot(GetParam());
  std::mt19937 rng(cg::test::test_seed());
  const cg::RobotModel real = perturbed(nominal, rng);
  const auto meas = measure(real, 60, rng);
  const cg::CalibrationResult r = cg::calibrate(nominal, meas, {});
  ASSERT_TRUE(r.converged) << GetParam();
  EXPECT_GT(r.position_rms_before_m, 1e-3) << GetParam();
  // After: at the noise level (20 um per axis, so about 35 um in 3-D).
  EXPECT_LT(r.position_rms_after_m, 6e-5) << GetParam();
  EXPECT_LT(r.orientation_rms_after_rad, 6e-5) << GetParam();
  // On poses not used for calibrating, the calibrated model predicts the real robot.
  for (int k = 0; k < 20; ++k) {
    const std::vector<double> q = cg::test::random_q(nominal, rng, 0.8);
    const Eigen::Isometry3d real_pose = tool(real, q);
    const auto e = cg::pose_error(real_pose, tool(r.calibrated, q));
    EXPECT_LT(e.head<3>().norm(), 5e-5) << GetParam();
    EXPECT_LT(e.tail<3>().norm(), 5e-5) << GetParam();
  }
  // Identifiable parameters land on the real values (to 0.1 mm / 0.1 mrad).
  const std::size_t n = nominal.dof();
  for (std::size_t i = 0; i < n; ++i) {
    const std::string k = std::to_string(i + 1);
    if (!contains(r.unidentifiable, "a_" + k)) {
      EXPECT_NEAR(r.calibrated.joints[i].a_m, real.joints[i].a_m, 1e-4) << GetParam() << " a_" << k;
    }
    if (!contains(r.unidentifiable, "alpha_" + k)) {
      EXPECT_NEAR(r.calibrated.joints[i].alpha_rad, real.joints[i].alpha_rad, 1e-4)
          << GetParam() << " alpha_" << k;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, Calibrate, ::testing::Values("ur5e", "panda"));

// The UR5e's joints 2, 3 and 4 turn about parallel axes: offsets d_2, d_3, d_4 along them only
// add up, so two of the three cannot be identified; with the tool on the last axis and
// positions only, the last joint's offset theta_6 cannot be seen either.
TEST(Calibrate, ReportsTheUnidentifiableParameters) {
  const cg::RobotModel nominal = robot("ur5e");
  std::mt19937 rng(cg::test::test_seed());
  const auto meas = measure(perturbed(nominal, rng), 60, rng);
  const cg::CalibrationResult full = cg::calibrate(nominal, meas, {});
  int parallel = 0;
  for (const char* p : {"d_2", "d_3", "d_4"})
    parallel += contains(full.unidentifiable, p);
  EXPECT_EQ(parallel, 2);
  cg::CalibrationOptions position_only;
  position_only.use_orientation = false;
  const cg::CalibrationResult pos = cg::calibrate(nominal, meas, position_only);
  EXPECT_TRUE(contains(pos.unidentifiable, "theta_6"));
  EXPECT_TRUE(contains(pos.unidentifiable, "alpha_6"));
  EXPECT_GT(pos.unidentifiable.size(), full.unidentifiable.size());
  // Unidentifiable parameters keep their nominal values: no nonsense.
  for (std::size_t k = 0; k < pos.parameter_names.size(); ++k) {
    if (contains(pos.unidentifiable, pos.parameter_names[k])) {
      EXPECT_EQ(pos.correction[static_cast<Eigen::Index>(k)], 0.0) << pos.parameter_names[k];
    }
  }
}

TEST(Calibrate, TooFewMeasurementsAreRefused) {
  const cg::RobotModel nominal = robot("panda");
  std::mt19937 rng(1);
  EXPECT_THROW((void)cg::calibrate(nominal, measure(nominal, 3, rng), {}), std::invalid_argument);
}

TEST(CalibrateCommand, WritesALoadableCorrectedModel) {
  const cg::RobotModel nominal = robot("ur5e");
  std::mt19937 rng(cg::test::test_seed());
  const cg::RobotModel real = perturbed(nominal, rng);
  const auto meas = measure(real, 40, rng);
  const auto csv = cg::test::write_temp("poses.csv", "");
  {
    std::ofstream out(csv);
    out.precision(17);
    out << "q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,q6_rad,x_m,y_m,z_m,rx_rad,ry_rad,rz_rad\n";
    for (const auto& m : meas) {
      for (double q : m.q)
        out << q << ",";
      const Eigen::AngleAxisd aa(m.X_BT.linear());
      const Eigen::Vector3d rv = aa.angle() * aa.axis();
      out << m.X_BT.translation().x() << "," << m.X_BT.translation().y() << ","
          << m.X_BT.translation().z() << "," << rv.x() << "," << rv.y() << "," << rv.z() << "\n";
    }
  }
  const auto yaml = cg::test::write_temp("ur5e_calibrated.yaml", "");
  const auto r = cg::test::run_command({cg::test::binary_path().string(), "calibrate", "--robot",
                                        cg::test::source_path("config/robots/ur5e.yaml").string(),
                                        "--measurements", csv.string(), "--output", yaml.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["residual_before"]["position_rms_m"].get<double>(), 1e-3);
  EXPECT_LT(j["residual_after"]["position_rms_m"].get<double>(), 6e-5);
  const cg::RobotModel calibrated = cg::load_robot_model(yaml);
  for (int k = 0; k < 10; ++k) {
    const std::vector<double> q = cg::test::random_q(nominal, rng, 0.8);
    EXPECT_LT((tool(calibrated, q).translation() - tool(real, q).translation()).norm(), 5e-5);
  }
  // Everything else of the model survives the round trip.
  EXPECT_EQ(calibrated.links[1].inertia.mass_kg, nominal.links[1].inertia.mass_kg);
  EXPECT_EQ(calibrated.links[1].capsules.size(), nominal.links[1].capsules.size());
  EXPECT_EQ(calibrated.joints[2].position_max, nominal.joints[2].position_max);
}

TEST(CalibrateCommand, BadMeasurementsExitTwo) {
  const auto csv = cg::test::write_temp(
      "bad_poses.csv", "q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,q6_rad,x_m,y_m\n0,0,0,0,0,0,1,2\n");
  const auto r = cg::test::run_command({cg::test::binary_path().string(), "calibrate", "--robot",
                                        cg::test::source_path("config/robots/ur5e.yaml").string(),
                                        "--measurements", csv.string(), "--output",
                                        "/tmp/never_written.yaml"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad_poses.csv:1: missing column 'z_m'"), std::string::npos) << r.err;
}
