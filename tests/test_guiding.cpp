// Hand guiding (issue 7) against closed forms: the admittance step response, the seed's
// explicit impedance law (Ex.3.1) on a simulated mass and on a simulated two-joint robot,
// admittance around a fast and a slow position loop (Ex.3.2), tool gravity compensation,
// the wrench transforms, speed limits, faults, and no allocation in the guiding cycle.

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <random>
#include <vector>

#include "config/config.hpp"
#include "guiding/hand_guiding.hpp"
#include "guiding/impedance.hpp"
#include "sim/velocity_plant.hpp"
#include "support/allocation_counter.hpp"
#include "support/test_support.hpp"

namespace cg = cobot_guard;

namespace {

constexpr double kDt = 0.002;

/// xd(t) = f / D (1 - exp(-t D / M)): the step response of M xdd + D xd = f from rest.
double step_velocity(double M, double D, double f, double t) {
  return f / D * (1.0 - std::exp(-t * D / M));
}

cg::AdmittanceParams translational(double M, double D, double K = 0.0) {
  cg::AdmittanceParams p;
  p.dt_s = kDt;
  for (std::size_t i = 0; i < 6; ++i)
    p.axes[i] = {i < 3 ? M : 0.5, i < 3 ? D : 5.0, i < 3 ? K : 0.0, true};
  return p;
}

TEST(Admittance, StepForceVelocityFollowsTheClosedForm) {
  const double M = 5.0, D = 50.0, f = 10.0;
  const cg::AdmittanceModel model = cg::make_admittance(translational(M, D));
  cg::AdmittanceData data;
  cg::Vector6d w = cg::Vector6d::Zero();
  w[1] = f;
  w[5] = 2.0;  // a torque about z on the rotational axis (M 0.5, D 5)
  for (int k = 1; k <= 1000; ++k) {
    const cg::Vector6d& v = cg::admittance_step(model, data, w);
    const double t = k * kDt;
    const double expected = step_velocity(M, D, f, t);
    // The issue asks for 2 %; the exact discretisation gives rounding error only.
    ASSERT_NEAR(v[1], expected, 0.02 * expected) << "t = " << t;
    ASSERT_NEAR(v[1], expected, 1e-12) << "t = " << t;
    ASSERT_NEAR(v[5], step_velocity(0.5, 5.0, 2.0, t), 1e-12);
    ASSERT_EQ(v[0], 0.0);
    ASSERT_EQ(v[2], 0.0);
  }
}

TEST(Admittance, ZeroForceStaysAtRestAndDisabledAxesNeverMove) {
  cg::AdmittanceParams p = translational(5.0, 50.0);
  p.axes[2].enabled = false;
  const cg::AdmittanceModel model = cg::make_admittance(p);
  cg::AdmittanceData data;
  for (int k = 0; k < 1000; ++k)
    (void)cg::admittance_step(model, data, cg::Vector6d::Zero());
  EXPECT_EQ(data.x.norm(), 0.0);
  EXPECT_EQ(data.xd.norm(), 0.0);
  cg::Vector6d w = cg::Vector6d::Zero();
  w[2] = 100.0;
  for (int k = 0; k < 100; ++k)
    (void)cg::admittance_step(model, data, w);
  EXPECT_EQ(data.xd[2], 0.0);
}

TEST(Admittance, WithoutSpringTheRobotStaysWhereTheOperatorLeavesIt) {
  // Push f for T, then let go. With K_d = 0 the final displacement is the impulse over the
  // damping, f T / D_d (integrate M xdd + D xd = f over all time), and it stays there.
  const double M = 4.0, D = 40.0, f = 20.0, T = 1.0;
  const cg::AdmittanceModel free_model = cg::make_admittance(translational(M, D));
  const cg::AdmittanceModel spring_model = cg::make_admittance(translational(M, D, 100.0));
  cg::AdmittanceData free_data, spring_data;
  cg::Vector6d push = cg::Vector6d::Zero();
  push[0] = f;
  for (int k = 0; k < 5000; ++k) {  // 10 s
    const cg::Vector6d w = k * kDt < T ? push : cg::Vector6d::Zero();
    (void)cg::admittance_step(free_model, free_data, w);
    (void)cg::admittance_step(spring_model, spring_data, w);
  }
  EXPECT_NEAR(free_data.x[0], f * T / D, 1e-9);
  EXPECT_NEAR(free_data.xd[0], 0.0, 1e-12);
  // With a spring (K_d = 100 N/m, zeta = 40 / (2 sqrt(400)) = 1) it returns to the start.
  EXPECT_NEAR(spring_data.x[0], 0.0, 1e-6);
}

TEST(Admittance, RejectsImpossibleParameters) {
  cg::AdmittanceParams p = translational(5.0, 50.0);
  p.axes[3].mass = 0.0;
  EXPECT_THROW((void)cg::make_admittance(p), std::invalid_argument);
  p = translational(5.0, -1.0);
  EXPECT_THROW((void)cg::make_admittance(p), std::invalid_argument);
  p = translational(5.0, 50.0);
  p.dt_s = 0.0;
  EXPECT_THROW((void)cg::make_admittance(p), std::invalid_argument);
}

// ---- seed Ex.3.1: explicit impedance ----

/// p(t) of M_d a + k2 v + k1 p = f from rest, underdamped (closed form).
double impedance_step_position(const cg::Impedance1Dof& law, double f, double t) {
  const double w = std::sqrt(law.k1 / law.M_d);
  const double zeta = law.k2 / (2.0 * std::sqrt(law.k1 * law.M_d));
  const double wd = w * std::sqrt(1.0 - zeta * zeta);
  return f / law.k1 *
         (1.0 - std::exp(-zeta * w * t) *
                    (std::cos(wd * t) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * t)));
}

TEST(ExplicitImpedance, OneDofMassFollowsThePrescribedImpedance) {
  // Plant: M a = u + f. RK4 with the law evaluated at every stage (a continuous controller).
  const double M = 10.0, f = 5.0;
  const cg::Impedance1Dof law{2.0, 200.0, 20.0};  // w = 10 rad/s, zeta = 0.5
  const auto accel = [&](double p, double v, bool controlled) {
    const double u = controlled ? cg::explicit_impedance_1dof(law, M, p, v, f) : 0.0;
    return (u + f) / M;
  };
  for (const bool controlled : {true, false}) {
    double p = 0.0, v = 0.0, worst = 0.0;
    const double h = 1e-4;
    for (int k = 1; k <= 20000; ++k) {  // 2 s
      const double k1p = v, k1v = accel(p, v, controlled);
      const double k2p = v + 0.5 * h * k1v, k2v = accel(p + 0.5 * h * k1p, k2p, controlled);
      const double k3p = v + 0.5 * h * k2v, k3v = accel(p + 0.5 * h * k2p, k3p, controlled);
      const double k4p = v + h * k3v, k4v = accel(p + h * k3p, k4p, controlled);
      p += h / 6.0 * (k1p + 2 * k2p + 2 * k3p + k4p);
      v += h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
      worst = std::max(worst, std::abs(p - impedance_step_position(law, f, k * h)));
    }
    if (controlled) {
      EXPECT_LT(worst, 1e-9) << "closed loop differs from M_d a + k2 v + k1 p = f";
      EXPECT_NEAR(p, f / law.k1, 1e-4);  // settles at f / k1
    } else {
      EXPECT_GT(worst, 0.5) << "the bare mass must not look like the prescribed impedance";
    }
  }
}

TEST(ExplicitImpedance, SeedRobotJointSpaceClosedLoopMatchesThePrescribedImpedance) {
  // Plant: seed_pr (prismatic + revolute, with gravity), B qdd + C qd + g = tau + tau_ext,
  // simulated with RK4 from Newton-Euler alone (B column by column from inverse dynamics):
  // an independent formulation of the dynamics the law compensates with B(q) from Jacobians.
  const cg::RobotModel robot =
      cg::load_robot_model(cg::test::source_path("config/robots/seed_pr.yaml"));
  cg::RobotData data;
  cg::DynamicsData dyn;
  std::vector<cg::LinkParams> params(robot.dof());
  cg::link_params(robot, params);
  const std::vector<double> M_d{4.0, 0.5}, D{40.0, 4.0}, K{400.0, 20.0}, q_0{0.8, 0.3};
  const std::vector<double> tau_ext{6.0, 0.8};
  const cg::JointImpedance law{M_d, D, K, q_0};
  const auto forward_dynamics = [&](const std::vector<double>& q, const std::vector<double>& qd,
                                    const std::vector<double>& tau) {
    cg::forward_kinematics(robot, data, q);
    Eigen::Matrix2d B;
    const std::vector<double> zero{0.0, 0.0};
    for (int j = 0; j < 2; ++j) {
      std::vector<double> e{0.0, 0.0};
      e[static_cast<std::size_t>(j)] = 1.0;
      cg::inverse_dynamics(robot, data, dyn, params, zero, e, Eigen::Vector3d::Zero());
      B.col(j) = dyn.tau.head<2>();
    }
    cg::inverse_dynamics(robot, data, dyn, params, qd, zero, robot.g_B);
    const Eigen::Vector2d n = dyn.tau.head<2>();
    const Eigen::Vector2d rhs(tau[0] + tau_ext[0] - n[0], tau[1] + tau_ext[1] - n[1]);
    const Eigen::Vector2d qdd = B.ldlt().solve(rhs);
    return std::vector<double>{qdd[0], qdd[1]};
  };
  const auto accel = [&](const std::vector<double>& q, const std::vector<double>& qd) {
    cg::forward_kinematics(robot, data, q);
    std::vector<double> tau(2);
    cg::explicit_impedance_joint(robot, data, dyn, law, q, qd, tau_ext, tau);
    return forward_dynamics(q, qd, tau);
  };
  // The prescribed impedance per joint, integrated the same way (decoupled, constant tau_ext).
  const auto target_accel = [&](const std::vector<double>& q, const std::vector<double>& qd) {
    return std::vector<double>{(tau_ext[0] - D[0] * qd[0] - K[0] * (q[0] - q_0[0])) / M_d[0],
                               (tau_ext[1] - D[1] * qd[1] - K[1] * (q[1] - q_0[1])) / M_d[1]};
  };
  const auto rk4 = [](auto&& f, std::vector<double>& q, std::vector<double>& qd, double h) {
    const auto add = [](const std::vector<double>& a, const std::vector<double>& b, double s) {
      return std::vector<double>{a[0] + s * b[0], a[1] + s * b[1]};
    };
    const auto a1 = f(q, qd);
    const auto q2 = add(q, qd, 0.5 * h), v2 = add(qd, a1, 0.5 * h);
    const auto a2 = f(q2, v2);
    const auto q3 = add(q, v2, 0.5 * h), v3 = add(qd, a2, 0.5 * h);
    const auto a3 = f(q3, v3);
    const auto q4 = add(q, v3, h), v4 = add(qd, a3, h);
    const auto a4 = f(q4, v4);
    for (std::size_t i = 0; i < 2; ++i) {
      q[i] += h / 6.0 * (qd[i] + 2 * v2[i] + 2 * v3[i] + v4[i]);
      qd[i] += h / 6.0 * (a1[i] + 2 * a2[i] + 2 * a3[i] + a4[i]);
    }
  };
  std::vector<double> q{0.7, -0.2}, qd{0.0, 0.0}, qt = q, qdt = qd;
  double worst = 0.0;
  for (int k = 0; k < 8000; ++k) {  // 4 s at 0.5 ms
    rk4(accel, q, qd, 5e-4);
    rk4(target_accel, qt, qdt, 5e-4);
    worst = std::max({worst, std::abs(q[0] - qt[0]), std::abs(q[1] - qt[1])});
  }
  EXPECT_LT(worst, 1e-8);
  // Rest point of the prescribed impedance: q_0 + tau_ext / K.
  EXPECT_NEAR(q[0], q_0[0] + tau_ext[0] / K[0], 2e-4);
  EXPECT_NEAR(q[1], q_0[1] + tau_ext[1] / K[1], 2e-4);
  // Without the law's dynamics compensation (tau = 0) the robot falls under gravity instead.
  std::vector<double> qf{0.7, -0.2}, qdf{0.0, 0.0};
  const auto passive = [&](const std::vector<double>& a, const std::vector<double>& b) {
    return forward_dynamics(a, b, {0.0, 0.0});
  };
  for (int k = 0; k < 400; ++k)
    rk4(passive, qf, qdf, 5e-4);
  EXPECT_GT(std::abs(qf[0] - qt[0]) + std::abs(qf[1] - qt[1]), 0.05);
}

// ---- seed Ex.3.2: admittance around a position loop ----

TEST(AdmittanceAroundPositionLoop, FastLoopAchievesThePrescribedImpedanceSlowLoopDoesNot) {
  // The admittance turns the force into a velocity reference; a joint position loop of
  // bandwidth f_b tracks it (sim::VelocityPlant, one joint). The achieved velocity meets the
  // prescribed step response only when the loop is much faster than D_d / M_d (here 10 1/s).
  const double M = 5.0, D = 50.0, f = 10.0;
  const cg::AdmittanceModel model = cg::make_admittance(translational(M, D));
  cg::Vector6d w = cg::Vector6d::Zero();
  w[0] = f;
  const auto worst_error = [&](double bandwidth_hz) {
    cg::AdmittanceData data;
    cobot_guard::sim::VelocityPlant plant({0.0}, {bandwidth_hz, 0.1});
    double worst = 0.0;
    for (int k = 0; k < 1000; ++k) {
      const double t = k * kDt;
      plant.on_command(t, {cg::admittance_step(model, data, w)[0]});
      plant.step(t + kDt, kDt);
      // Compare the achieved velocity with the prescribed one at the end of the step.
      worst = std::max(worst, std::abs(plant.qd()[0] - step_velocity(M, D, f, t + kDt)));
    }
    return worst / (f / D);
  };
  EXPECT_LT(worst_error(100.0), 0.02);  // 100 Hz loop: within 2 % of f / D_d
  EXPECT_GT(worst_error(0.5), 0.2);     // 0.5 Hz loop: measurably another impedance
}

// ---- the whole law on panda ----

class PandaGuiding : public ::testing::Test {
 protected:
  void SetUp() override {
    robot = cg::load_robot_model(cg::test::source_path("config/robots/panda.yaml"));
    params.admittance = translational(5.0, 50.0);
    params.wrench.X_NS = Eigen::Isometry3d::Identity();
    params.wrench.X_NS.translation() = Eigen::Vector3d(0.0, 0.0, 0.01);
    params.wrench.tool_mass_kg = 1.5;
    params.wrench.p_SC = Eigen::Vector3d(0.01, -0.02, 0.06);
    params.wrench.max_force_n = 1000.0;
    params.wrench.max_torque_n_m = 100.0;
    params.wrench.tare_max_force_n = 10.0;  // the fixture's bias: 3.7 N, 0.23 N m
    params.wrench.tare_max_torque_n_m = 1.0;
    params.wrench.dt_s = kDt;
    params.max_linear_speed_m_per_s = 0.25;
    params.max_angular_speed_rad_per_s = 1.0;
    params.ik.dt_s = kDt;
    q = {0.1, -0.4, 0.2, -2.0, 0.1, 1.8, 0.6};
  }
  /// What the sensor reads for a push f_B with torque tau_T_B about the tool centre point,
  /// written in B (the library works in S): R_SB (f + m g), R_SB ((p_T - p_S) x f + tau_T +
  /// (p_C - p_S) x m g), plus the bias.
  cg::Wrench sensor_reading(const Eigen::Vector3d& f_B, const Eigen::Vector3d& tau_T_B,
                            double true_tool_mass_kg) {
    cg::forward_kinematics(robot, data, q);
    const Eigen::Isometry3d X_BS = data.X_BL[7] * params.wrench.X_NS;
    const Eigen::Vector3d weight_B = true_tool_mass_kg * robot.g_B;
    const Eigen::Vector3d p_BC = X_BS * params.wrench.p_SC;
    const Eigen::Vector3d p_BT = data.X_BT.translation();
    cg::Wrench w;
    w.force = X_BS.linear().transpose() * (f_B + weight_B) + bias.force;
    w.torque = X_BS.linear().transpose() * ((p_BT - X_BS.translation()).cross(f_B) + tau_T_B +
                                            (p_BC - X_BS.translation()).cross(weight_B)) +
               bias.torque;
    return w;
  }
  void start() {
    model = cg::make_hand_guiding(params);
    cg::forward_kinematics(robot, data, q);
    ASSERT_TRUE(
        cg::hand_guiding_start(model, gd, robot, data, sensor_reading({0, 0, 0}, {0, 0, 0}, 1.5)));
  }
  /// One cycle; integrates q with the command (a perfect position loop). Returns the tool twist
  /// J qd actually produced.
  cg::Vector6d cycle(const cg::Wrench& raw, double alpha = 1.0) {
    cg::forward_kinematics(robot, data, q);
    last = cg::hand_guiding_step(model, gd, robot, data, dyn, q, raw, alpha);
    cg::point_jacobian(robot, data, 7, data.X_BT.translation(), dyn.J);
    cg::VectorXn qd(7);
    for (std::size_t i = 0; i < 7; ++i) {
      qd[static_cast<Eigen::Index>(i)] = gd.qd_cmd[i];
      q[i] += gd.qd_cmd[i] * kDt;
    }
    return dyn.J * qd;
  }

  cg::RobotModel robot;
  cg::RobotData data;
  cg::DynamicsData dyn;
  cg::HandGuidingParams params;
  cg::HandGuidingModel model;
  cg::HandGuidingData gd;
  cg::HandGuidingStep last;
  cg::Wrench bias{Eigen::Vector3d(3.0, -2.0, 1.0), Eigen::Vector3d(0.1, 0.2, -0.05)};
  std::vector<double> q;
};

TEST_F(PandaGuiding, StepPushMovesTheToolAsThePrescribedAdmittance) {
  start();
  const Eigen::Vector3d f_B(0.0, 8.0, 0.0);
  for (int k = 1; k <= 500; ++k) {
    const cg::Vector6d twist = cycle(sensor_reading(f_B, Eigen::Vector3d::Zero(), 1.5));
    ASSERT_TRUE(last.ok);
    const double expected = step_velocity(5.0, 50.0, 8.0, k * kDt);
    ASSERT_NEAR(twist[1], expected, 0.02 * expected) << "k = " << k;
    ASSERT_NEAR(twist[0], 0.0, 1e-3 * expected);
    ASSERT_NEAR(twist.tail<3>().norm(), 0.0, 1e-3 * expected);
  }
}

TEST_F(PandaGuiding, RotatingTheToolWithNoPushGivesNoMotion) {
  params.admittance.axes = translational(2.0, 20.0).axes;
  start();
  // Wrist joints swing through 1 rad while the operator does not touch the handle; the
  // sensor sees only the tool's weight turning with the flange (and its bias).
  double worst = 0.0;
  for (int k = 0; k < 500; ++k) {
    q[4] = 0.1 + 0.6 * std::sin(k * 0.01);
    q[5] = 1.8 - 0.5 * std::sin(k * 0.013);
    q[6] = 0.6 + 1.0 * std::sin(k * 0.008);
    const cg::Wrench raw = sensor_reading(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 1.5);
    cg::forward_kinematics(robot, data, q);
    (void)cg::hand_guiding_step(model, gd, robot, data, dyn, q, raw, 1.0);
    ASSERT_TRUE(gd.ik.ok);
    for (std::size_t i = 0; i < 7; ++i)
      worst = std::max(worst, std::abs(gd.qd_cmd[i]));
  }
  EXPECT_LT(worst, 1e-9);
  // The same rotation with the tool's mass left out of the model does move the robot (the
  // tare then takes the tool's 14.7 N weight for the sensor's offset: allowed here).
  params.wrench.tool_mass_kg = 0.0;
  params.wrench.tare_max_force_n = 50.0;
  params.wrench.tare_max_torque_n_m = 10.0;
  start();
  worst = 0.0;
  for (int k = 0; k < 500; ++k) {
    q[6] = 0.6 + 1.0 * std::sin(k * 0.008);
    q[5] = 1.8 - 0.5 * std::sin(k * 0.013);
    const cg::Wrench raw = sensor_reading(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 1.5);
    cg::forward_kinematics(robot, data, q);
    (void)cg::hand_guiding_step(model, gd, robot, data, dyn, q, raw, 1.0);
    for (std::size_t i = 0; i < 7; ++i)
      worst = std::max(worst, std::abs(gd.qd_cmd[i]));
  }
  EXPECT_GT(worst, 1e-3);
}

TEST_F(PandaGuiding, ZeroForceLeavesTheRobotAtRest) {
  start();
  const std::vector<double> q_start = q;
  for (int k = 0; k < 1000; ++k)
    (void)cycle(sensor_reading(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 1.5));
  for (std::size_t i = 0; i < 7; ++i)
    EXPECT_NEAR(q[i], q_start[i], 1e-12) << "joint " << i + 1;
}

TEST_F(PandaGuiding, WrenchIsMovedToTheToolCentrePoint) {
  // A push whose line of action passes through the tool centre point gives no torque there;
  // the same push 0.1 m off gives r x f. Checked on random flange poses.
  params.admittance.axes = translational(1.0, 10.0).axes;
  std::mt19937 rng(cg::test::test_seed());
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    for (std::size_t i = 0; i < 7; ++i)
      q[i] = 0.5 * (robot.joints[i].position_min + robot.joints[i].position_max) + 0.5 * u(rng);
    start();
    const Eigen::Vector3d f_B(u(rng) * 20, u(rng) * 20, u(rng) * 20);
    const Eigen::Vector3d r_B(0.1, 0.0, 0.0);  // push point relative to T
    cg::forward_kinematics(robot, data, q);
    const Eigen::Isometry3d X_BS = data.X_BL[7] * params.wrench.X_NS;
    const cg::Vector6d& out =
        cg::process_wrench(params.wrench, gd.wrench, sensor_reading(f_B, r_B.cross(f_B), 1.5), X_BS,
                           data.X_BT.translation(), robot.g_B);
    EXPECT_NEAR((out.head<3>() - f_B).norm(), 0.0, 1e-9);
    EXPECT_NEAR((out.tail<3>() - r_B.cross(f_B)).norm(), 0.0, 1e-9);
  }
}

TEST_F(PandaGuiding, CartesianSpeedLimitAndScaling) {
  start();
  const Eigen::Vector3d f_B(300.0, 0.0, 0.0);  // would settle at 6 m/s
  cg::Vector6d twist;
  for (int k = 0; k < 100; ++k)
    twist = cycle(sensor_reading(f_B, Eigen::Vector3d::Zero(), 1.5));
  EXPECT_TRUE(last.speed_limited);
  EXPECT_EQ(gd.ik.scale, 1.0) << "a joint limit, not the Cartesian limit, was binding";
  EXPECT_NEAR(twist.head<3>().norm(), 0.25, 1e-6);
  EXPECT_LE(gd.admittance.xd.head<3>().norm(), 0.25 + 1e-12);  // no wind-up
  // The monitor's scaling multiplies the guided motion.
  twist = cycle(sensor_reading(f_B, Eigen::Vector3d::Zero(), 1.5), 0.4);
  EXPECT_NEAR(twist.head<3>().norm(), 0.1, 1e-3);
  twist = cycle(sensor_reading(f_B, Eigen::Vector3d::Zero(), 1.5), 0.0);
  EXPECT_NEAR(twist.norm(), 0.0, 1e-12);
}

TEST_F(PandaGuiding, NonFiniteOrImplausibleWrenchStopsAtOnce) {
  start();
  for (int k = 0; k < 100; ++k)
    (void)cycle(sensor_reading({10, 0, 0}, Eigen::Vector3d::Zero(), 1.5));
  ASSERT_GT(gd.twist_B.norm(), 0.01);
  cg::Wrench bad = sensor_reading({10, 0, 0}, Eigen::Vector3d::Zero(), 1.5);
  bad.torque.y() = std::numeric_limits<double>::quiet_NaN();
  (void)cycle(bad);
  EXPECT_FALSE(last.ok);
  EXPECT_EQ(last.wrench, cg::WrenchFault::kNonFinite);
  for (std::size_t i = 0; i < 7; ++i)
    EXPECT_EQ(gd.qd_cmd[i], 0.0);
  EXPECT_EQ(gd.admittance.xd.norm(), 0.0);
  (void)cycle(sensor_reading({1500, 0, 0}, Eigen::Vector3d::Zero(), 1.5));
  EXPECT_EQ(last.wrench, cg::WrenchFault::kImplausible);
  EXPECT_EQ(gd.twist_B.norm(), 0.0);
}

TEST_F(PandaGuiding, FilterAndDeadbandClosedForms) {
  params.wrench.cutoff_hz = 5.0;
  params.wrench.deadband_force_n = 2.0;
  start();
  const Eigen::Vector3d f_B(0.0, 0.0, 10.0);
  cg::forward_kinematics(robot, data, q);
  const Eigen::Isometry3d X_BS = data.X_BL[7] * params.wrench.X_NS;
  const cg::Wrench raw = sensor_reading(f_B, Eigen::Vector3d::Zero(), 1.5);
  for (int k = 1; k <= 200; ++k) {
    const cg::Vector6d& out =
        cg::process_wrench(params.wrench, gd.wrench, raw, X_BS, data.X_BT.translation(), robot.g_B);
    // First-order low-pass of a step from the tared zero: 10 (1 - exp(-2 pi 5 k dt)); then
    // the deadband takes 2 N off the norm.
    const double filtered = 10.0 * (1.0 - std::exp(-2.0 * M_PI * 5.0 * k * kDt));
    ASSERT_NEAR(out[2], std::max(0.0, filtered - 2.0), 1e-9) << "k = " << k;
    ASSERT_NEAR(out.head<2>().norm(), 0.0, 1e-9);
  }
}

TEST_F(PandaGuiding, GuidingCycleAllocatesNothing) {
  start();
  const cg::Wrench raw = sensor_reading({5, 5, 0}, {0, 0, 0.2}, 1.5);
  (void)cycle(raw);
  const long before = cg::test::allocation_count();
  for (int k = 0; k < 100; ++k) {
    cg::forward_kinematics(robot, data, q);
    (void)cg::hand_guiding_step(model, gd, robot, data, dyn, q, raw, 0.7);
  }
  EXPECT_EQ(cg::test::allocation_count(), before);
}

}  // namespace

// Issue 13 item 14: the tare takes the reading less the tool's weight as the sensor's offset,
// so it is refused when that is beyond the offset a sensor at rest has: someone pushing 20 N at
// the enable (beyond the 10 N), a tool heavier than configured by 2 kg (19.6 N), a torque of 2 N m
// (beyond 1 N m). On the code before each was tared away, and letting go then pushed the robot
// the other way. The fixture's bias alone (3.7 N) is taken.
TEST_F(PandaGuiding, TareOnlyTheToolAtRest) {
  model = cg::make_hand_guiding(params);
  cg::forward_kinematics(robot, data, q);
  EXPECT_FALSE(
      cg::hand_guiding_start(model, gd, robot, data, sensor_reading({0, 20, 0}, {0, 0, 0}, 1.5)));
  EXPECT_FALSE(
      cg::hand_guiding_start(model, gd, robot, data, sensor_reading({0, 0, 0}, {0, 0, 0}, 3.5)));
  EXPECT_FALSE(
      cg::hand_guiding_start(model, gd, robot, data, sensor_reading({0, 0, 0}, {2, 0, 0}, 1.5)));
  EXPECT_TRUE(
      cg::hand_guiding_start(model, gd, robot, data, sensor_reading({0, 0, 0}, {0, 0, 0}, 1.5)));
  // Tared on the tool at rest: the same reading then drives nothing.
  const cg::Vector6d twist = cycle(sensor_reading({0, 0, 0}, {0, 0, 0}, 1.5));
  EXPECT_LT(twist.norm(), 1e-9);
}
