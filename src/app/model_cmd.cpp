// `check-config` and `model`.

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/cli.hpp"
#include "app/json_out.hpp"
#include "model/dynamics.hpp"
#include "perception/unseen_space.hpp"
#include "transport/security.hpp"

namespace cobot_guard::app {

namespace cg = cobot_guard;
using nlohmann::json;

int cmd_check_config(const std::string& file) {
  if (cg::detect_config_kind(file) == cg::ConfigKind::kRobot) {
    std::cout << cg::app::to_json(cg::load_robot_model(file)).dump(2) << "\n";
  } else {
    cg::CellConfig cell = cg::load_cell(file);
    if (cell.security.keystore.empty())
      cell.warnings.push_back(cg::security_off_warning(cell.dds_domain));
    // How much of the monitored volume the cameras see (of the static cell; issue 15): what no
    // camera sees counts as free unless occluded_space is possibly_occupied.
    const cg::UnseenSpace space(cg::unseen_params(cell), cg::unseen_cameras(cell), cell.X_WB);
    const cg::UnseenSpace::Coverage c = space.coverage();
    const auto percent = [&](std::size_t k) {
      return c.space == 0
                 ? 0.0
                 : std::round(1000.0 * static_cast<double>(k) / static_cast<double>(c.space)) /
                       10.0;
    };
    json out = cg::app::to_json(cell);
    out["coverage"] = {{"voxels", c.space},
                       {"seen_percent", percent(c.seen)},
                       {"seen_by_two_percent", percent(c.seen_twice)}};
    // The monitor's enclave, checked as serve will (a keystore made on first use is not yet).
    if (!cell.security.keystore.empty() && !cell.security.create_if_missing) {
      const std::filesystem::path enclave =
          cg::transport::enclave_of(cell.security.keystore, "monitor");
      cg::transport::check_enclave(enclave, "monitor", cell.dds_domain,
                                   std::chrono::system_clock::now());
      out["security"]["monitor_enclave_checked"] = enclave.string();
    }
    std::cout << out.dump(2) << "\n";
    for (const std::string& w : cell.warnings)
      std::cerr << file << ": warning: " << w << "\n";
    if (c.seen < c.space) {
      std::cerr << file << ": warning: " << percent(c.space - c.seen)
                << " % of the monitored volume is in no camera's view"
                << (cell.perception.unseen_possibly_occupied
                        ? " (possibly occupied: the robot keeps its distance from it)"
                        : " (counted free: a person there is not seen)")
                << "\n";
    }
  }
  return 0;
}

json rows(const Eigen::Ref<const Eigen::MatrixXd>& m) {
  json out = json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c)
      row.push_back(m(r, c));
    out.push_back(row);
  }
  return out;
}

json list(const Eigen::Ref<const Eigen::VectorXd>& v) {
  return json(std::vector<double>(v.data(), v.data() + v.size()));
}

std::vector<double> joint_values(const std::string& text, const char* option,
                                 const cg::RobotModel& model) {
  if (text.empty())
    return std::vector<double>(model.dof(), 0.0);
  std::vector<double> v = parse_list(text, option);
  if (v.size() != model.dof()) {
    throw CLI::ValidationError(option, "expected " + std::to_string(model.dof()) +
                                           " joint values for " + model.name + ", got " +
                                           std::to_string(v.size()));
  }
  return v;
}

int cmd_model(const std::string& file, const std::string& q_text, const std::string& qd_text,
              const std::string& qdd_text) {
  const cg::RobotModel model = cg::load_robot_model(file);
  const std::vector<double> q = joint_values(q_text, "--q", model);
  const std::vector<double> qd = joint_values(qd_text, "--qd", model);
  const std::vector<double> qdd = joint_values(qdd_text, "--qdd", model);
  const std::size_t n = model.dof();
  cg::RobotData data;
  cg::DynamicsData dyn;
  cg::forward_kinematics(model, data, q);
  json frames = json::array();
  for (std::size_t i = 1; i <= n; ++i) {
    frames.push_back(cg::app::matrix_rows(data.X_BL[i].matrix()));
  }
  cg::point_jacobian(model, data, n, data.X_BL[n].translation(), dyn.J);
  const Eigen::MatrixXd J = dyn.J;
  cg::inertia_matrix(model, data, dyn);
  cg::gravity_torques(model, data, dyn);
  cg::coriolis_torques(model, data, dyn, qd);
  std::array<cg::LinkParams, cg::kMaxJoints> params{};
  cg::link_params(model, std::span(params.data(), n));
  const Eigen::MatrixXd B = dyn.B;
  const Eigen::VectorXd g = dyn.g, c = dyn.c;
  const double T = cg::kinetic_energy(model, data, dyn, qd);
  cg::inverse_dynamics(model, data, dyn, std::span<const cg::LinkParams>(params.data(), n), qd, qdd,
                       model.g_B);
  const json out = {{"robot", model.name},
                    {"q", q},
                    {"qd", qd},
                    {"qdd", qdd},
                    {"T_base_flange", cg::app::matrix_rows(data.X_BL[n].matrix())},
                    {"T_base_tool", cg::app::matrix_rows(data.X_BT.matrix())},
                    {"link_frames", frames},
                    {"jacobian_flange", rows(J)},
                    {"inertia_matrix", rows(B)},
                    {"gravity_torques", list(g)},
                    {"coriolis_torques", list(c)},
                    {"torques", list(dyn.tau)},
                    {"kinetic_energy_J", T},
                    {"potential_energy_J", cg::potential_energy(model, data)}};
  std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace cobot_guard::app
