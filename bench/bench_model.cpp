// Robot-model benchmarks for panda: Jacobian at a point, B(q), g(q), inverse dynamics, with
// Orocos KDL's solvers as the baseline run side by side. Each benchmark also times every call
// on CLOCK_MONOTONIC and reports the per-call median and p99 (counters median_ns, p99_ns;
// they include about 20 ns of clock reading).

#include <benchmark/benchmark.h>

#include "call_timer.hpp"
#include "support/kdl_chain.hpp"

#include <algorithm>
#include <chrono>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <random>

#include "config/config.hpp"
#include "guiding/hand_guiding.hpp"
#include "model/dynamics.hpp"
#include "model/inverse_kinematics.hpp"

#include <Eigen/SVD>

namespace cg = cobot_guard;

namespace {

const cg::RobotModel& panda() {
  static const cg::RobotModel m =
      cg::load_robot_model(std::string(COBOT_GUARD_SOURCE_DIR) + "/config/robots/panda.yaml");
  return m;
}

std::vector<std::array<double, cg::kMaxJoints>> configurations() {
  std::mt19937 rng(7);
  std::vector<std::array<double, cg::kMaxJoints>> qs(256);
  for (auto& q : qs) {
    for (std::size_t i = 0; i < panda().dof(); ++i) {
      q[i] = std::uniform_real_distribution<double>(panda().joints[i].position_min,
                                                    panda().joints[i].position_max)(rng);
    }
  }
  return qs;
}

using cobot_guard::bench::CallTimer;

/// Times `call(q, data, dyn)` per call over the 256 configurations; `prepare` runs untimed
/// before each call (forward kinematics where the timed call needs it).
template <class Prepare, class Call>
void over_configurations(benchmark::State& state, Prepare prepare, Call call) {
  const auto qs = configurations();
  cg::RobotData data;
  cg::DynamicsData dyn;
  CallTimer timer;
  std::size_t k = 0;
  for (auto _ : state) {
    const std::span<const double> q(qs[k++ % qs.size()].data(), 7);
    prepare(q, data, dyn);
    timer.time([&] { call(q, data, dyn); });
    benchmark::ClobberMemory();
  }
  timer.report(state);
}

void nothing(std::span<const double>, cg::RobotData&, cg::DynamicsData&) {}
void fk(std::span<const double> q, cg::RobotData& data, cg::DynamicsData&) {
  cg::forward_kinematics(panda(), data, q);
}

void BM_ForwardKinematics(benchmark::State& state) {
  over_configurations(state, nothing, [](auto q, auto& data, auto& dyn) {
    fk(q, data, dyn);
    benchmark::DoNotOptimize(data.X_BT);
  });
}

void BM_PointJacobian(benchmark::State& state) {
  over_configurations(state, fk, [](auto, auto& data, auto& dyn) {
    cg::point_jacobian(panda(), data, 7, data.X_BT.translation(), dyn.J);
    benchmark::DoNotOptimize(dyn.J.data());
  });
}

void BM_InertiaMatrix(benchmark::State& state) {
  over_configurations(state, fk, [](auto, auto& data, auto& dyn) {
    cg::inertia_matrix(panda(), data, dyn);
    benchmark::DoNotOptimize(dyn.B.data());
  });
}

void BM_GravityTorques(benchmark::State& state) {
  over_configurations(state, fk, [](auto, auto& data, auto& dyn) {
    cg::gravity_torques(panda(), data, dyn);
    benchmark::DoNotOptimize(dyn.g.data());
  });
}

void BM_InverseDynamics(benchmark::State& state) {
  std::array<cg::LinkParams, cg::kMaxJoints> p{};
  cg::link_params(panda(), std::span(p.data(), 7));
  const std::array<double, 7> qd{0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7};
  over_configurations(state, fk, [&](auto, auto& data, auto& dyn) {
    cg::inverse_dynamics(panda(), data, dyn, std::span<const cg::LinkParams>(p.data(), 7), qd, qd,
                         panda().g_B);
    benchmark::DoNotOptimize(dyn.tau.data());
  });
}

void BM_RedundantIk(benchmark::State& state) {
  const cg::Vector6 xd = (cg::Vector6() << 0.05, -0.02, 0.03, 0.1, 0.0, -0.1).finished();
  std::array<double, 7> qd{};
  over_configurations(state, nothing, [&](auto q, auto& data, auto& dyn) {
    fk(q, data, dyn);
    const cg::IkResult r = cg::redundant_ik(panda(), data, dyn, q, xd, {}, qd);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(qd.data());
  });
}

// ---- hand guiding (issue 7): one cycle of the law, with the hand_guiding cell's parameters
const cg::CellConfig& guiding_cell() {
  static const cg::CellConfig c =
      cg::load_cell(std::string(COBOT_GUARD_SOURCE_DIR) + "/config/cells/hand_guiding.yaml");
  return c;
}

/// A wrench in S: a 15 N push with some torque plus the tool's weight (no bias).
cg::Wrench guiding_wrench(const cg::RobotData& data) {
  const cg::WrenchParams& wp = guiding_cell().hand_guiding.params.wrench;
  const Eigen::Isometry3d X_BS = data.X_BL[7] * wp.X_NS;
  cg::Wrench w;
  w.force = X_BS.linear().transpose() *
            (Eigen::Vector3d(10.0, -8.0, 6.0) + wp.tool_mass_kg * panda().g_B);
  w.torque = Eigen::Vector3d(0.3, -0.2, 0.1);
  return w;
}

/// FK, wrench processing (gravity, bias, transform, filter, deadband), admittance step,
/// speed limits and the redundant IK with null space: all the service does per guided cycle.
void BM_HandGuidingCycle(benchmark::State& state) {
  const cg::HandGuidingModel model = cg::make_hand_guiding(guiding_cell().hand_guiding.params);
  cg::HandGuidingData gd;
  over_configurations(state, nothing, [&](auto q, auto& data, auto& dyn) {
    fk(q, data, dyn);
    const cg::HandGuidingStep s =
        cg::hand_guiding_step(model, gd, panda(), data, dyn, q, guiding_wrench(data), 1.0);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(gd.qd_cmd.data());
  });
}

/// Baseline: the same admittance and speed limit, with the IK written the way a first attempt
/// would be: a dynamic-size SVD pseudoinverse every cycle (allocates), no null space.
void BM_HandGuidingNaive(benchmark::State& state) {
  const cg::HandGuidingModel model = cg::make_hand_guiding(guiding_cell().hand_guiding.params);
  cg::HandGuidingData gd;
  std::array<double, 7> qd{};
  over_configurations(state, nothing, [&](auto q, auto& data, auto& dyn) {
    fk(q, data, dyn);
    const cg::Vector6d& f = cg::process_wrench(model.params.wrench, gd.wrench, guiding_wrench(data),
                                               data.X_BL[7] * model.params.wrench.X_NS,
                                               data.X_BT.translation(), panda().g_B);
    cg::Vector6d twist = cg::admittance_step(model.admittance, gd.admittance, f);
    const double v = twist.head<3>().norm();
    if (v > 0.25)
      twist.head<3>() *= 0.25 / v;
    cg::point_jacobian(panda(), data, 7, data.X_BT.translation(), dyn.J);
    const Eigen::MatrixXd J = dyn.J;
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd x = svd.solve(Eigen::VectorXd(twist));
    for (std::size_t i = 0; i < 7; ++i)
      qd[i] = x[static_cast<Eigen::Index>(i)];
    gd.admittance.xd = twist;
    benchmark::DoNotOptimize(qd.data());
  });
}

// ---- the same with forward kinematics inside the timed call, as KDL's solvers do
void BM_FkAndJacobian(benchmark::State& state) {
  over_configurations(state, nothing, [](auto q, auto& data, auto& dyn) {
    fk(q, data, dyn);
    cg::point_jacobian(panda(), data, 7, data.X_BL[7].translation(), dyn.J);
    benchmark::DoNotOptimize(dyn.J.data());
  });
}

void BM_FkAndInertiaMatrix(benchmark::State& state) {
  over_configurations(state, nothing, [](auto q, auto& data, auto& dyn) {
    fk(q, data, dyn);
    cg::inertia_matrix(panda(), data, dyn);
    benchmark::DoNotOptimize(dyn.B.data());
  });
}

void BM_FkAndGravityTorques(benchmark::State& state) {
  over_configurations(state, nothing, [](auto q, auto& data, auto& dyn) {
    fk(q, data, dyn);
    cg::gravity_torques(panda(), data, dyn);
    benchmark::DoNotOptimize(dyn.g.data());
  });
}

// ---- baseline: Orocos KDL 1.5 on the same chain (its solvers include forward kinematics)
KDL::JntArray kdl_q(std::span<const double> q) {
  KDL::JntArray out(7);
  for (unsigned i = 0; i < 7; ++i)
    out(i) = q[i];
  return out;
}

void BM_Kdl_Jacobian(benchmark::State& state) {
  const KDL::Chain chain = cg::test::kdl_chain(panda());
  KDL::ChainJntToJacSolver solver(chain);
  KDL::JntArray q(7);
  KDL::Jacobian J(7);
  over_configurations(
      state, [&](auto qq, auto&, auto&) { q = kdl_q(qq); },
      [&](auto, auto&, auto&) {
        solver.JntToJac(q, J);
        benchmark::DoNotOptimize(J.data.data());
      });
}

void BM_Kdl_InertiaMatrix(benchmark::State& state) {
  const KDL::Chain chain = cg::test::kdl_chain(panda());
  KDL::ChainDynParam solver(chain, KDL::Vector(0, 0, -9.81));
  KDL::JntArray q(7);
  KDL::JntSpaceInertiaMatrix B(7);
  over_configurations(
      state, [&](auto qq, auto&, auto&) { q = kdl_q(qq); },
      [&](auto, auto&, auto&) {
        solver.JntToMass(q, B);
        benchmark::DoNotOptimize(B.data.data());
      });
}

void BM_Kdl_GravityTorques(benchmark::State& state) {
  const KDL::Chain chain = cg::test::kdl_chain(panda());
  KDL::ChainDynParam solver(chain, KDL::Vector(0, 0, -9.81));
  KDL::JntArray q(7), g(7);
  over_configurations(
      state, [&](auto qq, auto&, auto&) { q = kdl_q(qq); },
      [&](auto, auto&, auto&) {
        solver.JntToGravity(q, g);
        benchmark::DoNotOptimize(g.data.data());
      });
}

}  // namespace

BENCHMARK(BM_ForwardKinematics);
BENCHMARK(BM_PointJacobian);
BENCHMARK(BM_InertiaMatrix);
BENCHMARK(BM_GravityTorques);
BENCHMARK(BM_InverseDynamics);
BENCHMARK(BM_RedundantIk);
BENCHMARK(BM_HandGuidingCycle);
BENCHMARK(BM_HandGuidingNaive);
BENCHMARK(BM_FkAndJacobian);
BENCHMARK(BM_FkAndInertiaMatrix);
BENCHMARK(BM_FkAndGravityTorques);
BENCHMARK(BM_Kdl_Jacobian);
BENCHMARK(BM_Kdl_InertiaMatrix);
BENCHMARK(BM_Kdl_GravityTorques);

BENCHMARK_MAIN();
