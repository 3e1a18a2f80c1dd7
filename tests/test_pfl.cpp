// Power-and-force limiting (ISO/TS 15066 Annex A): v_rel,max against hand-computed values and
// the reference's worked check, the reflected mass against the seed robot's closed form.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "config/config.hpp"
#include "model/dynamics.hpp"
#include "safety/pfl.hpp"
#include "support/test_support.hpp"

namespace cg = cobot_guard;

namespace {

const cg::BodyRegion& region(const cg::CellConfig& cell, int id) {
  for (const cg::BodyRegion& r : cell.safety.body_regions) {
    if (r.id == id)
      return r;
  }
  throw std::runtime_error("no region");
}

}  // namespace

// ../shared/reference/iso_ts_15066.md: M = 20 kg, m_L = 2 kg gives about 1.35 m/s for the hand
// and 0.58 m/s for the chest.
TEST(Pfl, WorkedCheckOfTheReference) {
  const cg::CellConfig cell = cg::load_cell(cg::test::source_path("config/cells/default.yaml"));
  const double m_R = cg::iso_effective_mass(20.0, 2.0);
  EXPECT_DOUBLE_EQ(m_R, 12.0);
  const double hand = cg::max_relative_speed(region(cell, 10), m_R);
  const double chest = cg::max_relative_speed(region(cell, 5), m_R);
  EXPECT_NEAR(hand, 1.35, 0.005);
  EXPECT_NEAR(chest, 0.58, 0.005);
  // Exactly: hand mu = (1/0.6 + 1/12)^-1 = 0.571428..., 280 / sqrt(mu 75000).
  EXPECT_NEAR(hand, 280.0 / std::sqrt((1.0 / (1.0 / 0.6 + 1.0 / 12.0)) * 75000.0), 1e-12);
}

TEST(Pfl, HandComputedRegionsAndMasses) {
  const cg::CellConfig cell = cg::load_cell(cg::test::source_path("config/cells/default.yaml"));
  struct Case {
    int id;
    double m_R;
    double F, m_H, k_n_per_mm;
  };
  // Back 420 N / 40 kg / 35 N/mm; lower arm 320 N / 2 kg / 40 N/mm; thigh 440 N / 75 kg / 50.
  const Case cases[] = {{4, 12.0, 420, 40, 35},
                        {9, 5.0, 320, 2, 40},
                        {11, 30.0, 440, 75, 50},
                        {10, 3.0, 280, 0.6, 75}};
  for (const Case& c : cases) {
    const double mu = c.m_H * c.m_R / (c.m_H + c.m_R);
    const double expected = c.F / std::sqrt(mu * c.k_n_per_mm * 1000.0);
    EXPECT_NEAR(cg::max_relative_speed(region(cell, c.id), c.m_R), expected, 1e-12) << c.id;
  }
  // Back, m_R = 12 kg: mu = 9.2308 kg, sqrt(mu k) = 568.4, v = 0.739 m/s.
  EXPECT_NEAR(cg::max_relative_speed(region(cell, 4), 12.0), 0.739, 0.001);
  // The head: no transient contact at all.
  EXPECT_EQ(cg::max_relative_speed(region(cell, 1), 12.0), 0.0);
  EXPECT_EQ(cg::max_relative_speed(region(cell, 2), 12.0), 0.0);
  // A heavier robot is never allowed to be faster.
  double last = 1e9;
  for (double m = 1; m < 100; m *= 1.5) {
    const double v = cg::max_relative_speed(region(cell, 10), m);
    EXPECT_LT(v, last);
    last = v;
  }
  // Nonsense masses give 0 (stop), never a large speed.
  EXPECT_EQ(cg::max_relative_speed(region(cell, 10), 0.0), 0.0);
  EXPECT_EQ(cg::max_relative_speed(region(cell, 10), NAN), 0.0);
}

TEST(Pfl, PressureForm) {
  const cg::CellConfig cell = cg::load_cell(cg::test::source_path("config/cells/default.yaml"));
  // p A / sqrt(mu k): 2e6 N/m^2 over 1 cm^2 = 200 N, on the chest with m_R = 12 kg.
  const double mu = 40.0 * 12.0 / 52.0;
  EXPECT_NEAR(cg::max_relative_speed_pressure(region(cell, 5), 12.0, 2e6, 1e-4),
              200.0 / std::sqrt(mu * 25000.0), 1e-12);
}

// The cell's v_rel,max: the force form, or with a region pressure limit and a tool contact area
// the smaller of the two. Hand (280 N, 0.6 kg, 75 N/mm) against m_R = 20 kg:
// mu = (1/0.6 + 1/20)^-1 = 0.58252..., sqrt(mu k) = 209.02; force form 280 / 209.02 = 1.3396.
// 190 N/cm^2 over 1 cm^2 = 190 N: 0.9090 m/s, the binding one; over 2 cm^2, 380 N: the force
// form binds again.
TEST(Pfl, PermittedContactSpeedTakesTheSmallerForm) {
  cg::BodyRegion hand;
  hand.id = 10;
  hand.transient_force_n = 280.0;
  hand.effective_mass_kg = 0.6;
  hand.spring_constant_n_per_m = 75e3;
  const double root = std::sqrt(1.0 / (1.0 / 0.6 + 1.0 / 20.0) * 75e3);
  EXPECT_NEAR(cg::permitted_contact_speed(hand, 20.0, std::nullopt), 280.0 / root, 1e-12);
  EXPECT_NEAR(cg::permitted_contact_speed(hand, 20.0, 1e-4), 280.0 / root, 1e-12)
      << "no pressure limit: the area alone changes nothing";
  hand.transient_pressure_n_per_m2 = 190e4;
  EXPECT_NEAR(cg::permitted_contact_speed(hand, 20.0, std::nullopt), 280.0 / root, 1e-12);
  EXPECT_NEAR(cg::permitted_contact_speed(hand, 20.0, 1e-4), 190.0 / root, 1e-12);
  EXPECT_NEAR(190.0 / root, 0.9090, 1e-4);
  EXPECT_NEAR(cg::permitted_contact_speed(hand, 20.0, 2e-4), 280.0 / root, 1e-12);
  cg::BodyRegion head = hand;
  head.transient_force_n.reset();
  EXPECT_EQ(cg::permitted_contact_speed(head, 20.0, 1e-4), 0.0);
}

// A robot point that cannot move along the approach (infinite reflected mass, e.g. on the axis
// of the base joint) is an immovable body to the person: mu = m_H, v_rel,max = F / sqrt(m_H k)
// (hand: 280 / sqrt(0.6 * 75000) = 1.320 m/s), not zero.
TEST(Pfl, ImmovableRobotPointGivesTheHumanMassAlone) {
  EXPECT_DOUBLE_EQ(cg::reduced_mass(0.6, std::numeric_limits<double>::infinity()), 0.6);
  EXPECT_EQ(cg::reduced_mass(0.6, std::nan("")), 0.0);
  EXPECT_EQ(cg::reduced_mass(0.6, 0.0), 0.0);
  cg::BodyRegion hand;
  hand.transient_force_n = 280.0;
  hand.effective_mass_kg = 0.6;
  hand.spring_constant_n_per_m = 75e3;
  EXPECT_NEAR(cg::max_relative_speed(hand, std::numeric_limits<double>::infinity()),
              280.0 / std::sqrt(0.6 * 75e3), 1e-12);
}

// Lucci et al.: the robot may bring v_rel,max less the human's approach speed. A person
// moving away earns nothing; an unknown (NaN) speed permits no contact (it gave v_rel,max).
TEST(Pfl, AllowedRobotSpeedSubtractsTheHumanSpeed) {
  EXPECT_DOUBLE_EQ(cg::allowed_robot_speed(1.34, 0.5), 0.84);
  EXPECT_DOUBLE_EQ(cg::allowed_robot_speed(1.34, 2.0), 0.0);  // never negative
  EXPECT_DOUBLE_EQ(cg::allowed_robot_speed(1.34, -1.0), 1.34);
  EXPECT_DOUBLE_EQ(cg::allowed_robot_speed(1.34, std::nan("")), 0.0);
  EXPECT_DOUBLE_EQ(cg::allowed_robot_speed(0.0, 0.3), 0.0);  // the head stays at zero
}

// seed_pr: B = [[m1 + m2, -m2 l2 c2], [-m2 l2 c2, I2 + m2 l2^2]], flange Jacobian J_P =
// [[0, -0.6 s2], [0, 0], [1, -0.6 c2]]; m_u = 1 / (x^T B^-1 x) with x = J_P^T u.
TEST(ReflectedMass, SeedPrClosedForm) {
  const cg::RobotModel m =
      cg::load_robot_model(cg::test::source_path("config/robots/seed_pr.yaml"));
  const double m1 = 8, m2 = 3, l2 = 0.35, I2 = 0.12, a = 0.6;
  cg::RobotData data;
  cg::DynamicsData dyn;
  std::mt19937 rng(cg::test::test_seed());
  std::uniform_real_distribution<double> th(-3.0, 3.0), ang(0, 2 * M_PI);
  for (int k = 0; k < 50; ++k) {
    const std::array<double, 2> q{0.7, th(rng)};
    cg::forward_kinematics(m, data, q);
    const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
    const double b11 = m1 + m2, b12 = -m2 * l2 * c2, b22 = I2 + m2 * l2 * l2;
    const double det = b11 * b22 - b12 * b12;
    const double phi = ang(rng);
    const Eigen::Vector3d u(std::cos(phi), 0.0, std::sin(phi));  // in the arm's plane
    const double x1 = u.z(), x2 = -a * s2 * u.x() - a * c2 * u.z();
    const double inv = (b22 * x1 * x1 - 2 * b12 * x1 * x2 + b11 * x2 * x2) / det;
    const double m_u = cg::reflected_mass(m, data, dyn, 2, data.X_BL[2].translation(), u);
    EXPECT_NEAR(m_u, 1.0 / inv, 1e-9 * (1.0 / inv)) << "q2 " << q[1];
    // The direction's sign does not matter.
    EXPECT_NEAR(cg::reflected_mass(m, data, dyn, 2, data.X_BL[2].translation(), -u), m_u, 1e-9);
  }
  // Invariant to the base pose: the same robot mounted anywhere (its gravity in B follows the
  // mounting) with the contact direction given in the cell and taken into B gives the same mass.
  for (int k = 0; k < 20; ++k) {
    Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
    X_WB.rotate(
        Eigen::AngleAxisd(ang(rng), Eigen::Vector3d(th(rng), th(rng), th(rng)).normalized()));
    X_WB.translation() = Eigen::Vector3d(th(rng), th(rng), th(rng));
    cg::RobotModel mounted = m;
    mounted.g_B = X_WB.linear().transpose() * Eigen::Vector3d(0.0, 0.0, -9.81);
    const std::array<double, 2> q{0.9, th(rng)};
    const double phi = ang(rng);
    const Eigen::Vector3d u_B(std::cos(phi), 0.0, std::sin(phi));
    const Eigen::Vector3d u_W = X_WB.linear() * u_B;
    cg::forward_kinematics(m, data, q);
    const double here = cg::reflected_mass(m, data, dyn, 2, data.X_BL[2].translation(), u_B);
    cg::RobotData mounted_data;
    cg::forward_kinematics(mounted, mounted_data, q);
    const double there =
        cg::reflected_mass(mounted, mounted_data, dyn, 2, mounted_data.X_BL[2].translation(),
                           X_WB.linear().transpose() * u_W);
    EXPECT_NEAR(there, here, 1e-9 * here);
  }
  // Across the arm's plane (y) the flange cannot move: infinite reflected mass.
  cg::forward_kinematics(m, data, std::array<double, 2>{0.7, 0.3});
  EXPECT_TRUE(std::isinf(
      cg::reflected_mass(m, data, dyn, 2, data.X_BL[2].translation(), Eigen::Vector3d::UnitY())));
}

TEST(UnlabelledRegion, MostRestrictiveByDefaultOrByHeightBands) {
  cg::UnlabelledRegionRule rule;
  EXPECT_EQ(cg::unlabelled_region(rule, 1.0), 0);  // unknown: treated as the head
  rule.bands = {{0.5, 12}, {0.9, 11}, {1.3, 7}};
  EXPECT_EQ(cg::unlabelled_region(rule, 0.2), 12);
  EXPECT_EQ(cg::unlabelled_region(rule, 0.5), 11);  // below_m is exclusive
  EXPECT_EQ(cg::unlabelled_region(rule, 1.0), 7);
  EXPECT_EQ(cg::unlabelled_region(rule, 1.6), 0);  // above every band
  EXPECT_EQ(cg::unlabelled_region(rule, NAN), 0);
}

// A voxel spans heights: it takes a band's region only if every band it touches names that
// region; across a boundary between different regions, or above the bands, it is unknown.
TEST(UnlabelledRegion, AVoxelAcrossABandBoundaryIsUnknown) {
  cg::UnlabelledRegionRule rule;
  EXPECT_EQ(cg::unlabelled_region(rule, 0.2, 0.24), 0);
  rule.bands = {{0.5, 12}, {0.9, 11}, {1.1, 11}, {1.3, 7}};
  EXPECT_EQ(cg::unlabelled_region(rule, 0.2, 0.24), 12);
  EXPECT_EQ(cg::unlabelled_region(rule, 0.48, 0.52), 0);   // 12 below, 11 above
  EXPECT_EQ(cg::unlabelled_region(rule, 0.88, 0.92), 11);  // two bands, both 11
  EXPECT_EQ(cg::unlabelled_region(rule, 0.4, 1.0), 0);     // from 12 into 11
  EXPECT_EQ(cg::unlabelled_region(rule, 1.28, 1.32), 0);   // 7 into the unknown above
  EXPECT_EQ(cg::unlabelled_region(rule, 1.2, 1.25), 7);
  EXPECT_EQ(cg::unlabelled_region(rule, 0.3, 0.2), 0);  // an empty interval
  EXPECT_EQ(cg::unlabelled_region(rule, NAN, 0.2), 0);
}
