// `cobot-guard identify`: base-parameter identification from a recorded CSV log.

#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "app/commands.hpp"
#include "app/csv_inputs.hpp"
#include "config/config.hpp"
#include "config/csv.hpp"
#include "model/identification.hpp"

namespace cobot_guard::app {

namespace {

std::string unit(const JointModel& j) {
  return j.type == JointType::kRevolute ? "rad" : "m";
}
std::string torque_unit(const JointModel& j) {
  return j.type == JointType::kRevolute ? "n_m" : "n";
}

}  // namespace

std::vector<DynamicsSample> identification_samples(const RobotModel& model, const CsvTable& csv,
                                                   int half_window, std::string& rates) {
  const std::size_t n = model.dof();
  std::vector<std::size_t> cq(n), cqd(n), cqdd(n), ctau(n);
  bool logged_rates = true;
  for (std::size_t i = 0; i < n; ++i) {
    const std::string k = std::to_string(i + 1), u = unit(model.joints[i]);
    cq[i] = csv.column("q" + k + "_" + u);
    ctau[i] = csv.column("tau" + k + "_" + torque_unit(model.joints[i]));
    logged_rates = logged_rates && csv.has("qd" + k + "_" + u + "_per_s") &&
                   csv.has("qdd" + k + "_" + u + "_per_s2");
  }
  std::vector<DynamicsSample> samples;
  if (logged_rates) {
    rates = "logged";
    for (std::size_t i = 0; i < n; ++i) {
      const std::string k = std::to_string(i + 1), u = unit(model.joints[i]);
      cqd[i] = csv.column("qd" + k + "_" + u + "_per_s");
      cqdd[i] = csv.column("qdd" + k + "_" + u + "_per_s2");
    }
    for (std::size_t r = 0; r < csv.rows(); ++r) {
      DynamicsSample s;
      for (std::size_t i = 0; i < n; ++i) {
        s.q.push_back(csv.at(r, cq[i]));
        s.qd.push_back(csv.at(r, cqd[i]));
        s.qdd.push_back(csv.at(r, cqdd[i]));
        s.tau.push_back(csv.at(r, ctau[i]));
      }
      samples.push_back(std::move(s));
    }
  } else {
    // Only positions and torques: Savitzky-Golay derivatives (quadratic, 2 h + 1 samples).
    const std::size_t ct = csv.column("t_s");
    std::vector<double> t;
    std::vector<std::vector<double>> q;
    for (std::size_t r = 0; r < csv.rows(); ++r) {
      t.push_back(csv.at(r, ct));
      std::vector<double> row;
      for (std::size_t i = 0; i < n; ++i)
        row.push_back(csv.at(r, cq[i]));
      q.push_back(std::move(row));
    }
    for (std::size_t r = 1; r < t.size(); ++r) {
      const double step = t[r] - t[r - 1], first = t[1] - t[0];
      if (!(step > 0.0) || std::abs(step - first) > 0.01 * first) {
        throw ConfigError(csv.file() + ":" + std::to_string(csv.line_of(r)) +
                          ": column 't_s': step " + std::to_string(step) +
                          " s differs from the first step " + std::to_string(first) +
                          " s: differentiation needs uniform sampling; log qd and qdd instead");
      }
    }
    Derivatives d;
    try {
      d = savitzky_golay(t, q, static_cast<std::size_t>(half_window));
    } catch (const std::invalid_argument& e) {
      throw ConfigError(csv.file() + ": " + e.what());
    }
    rates = "Savitzky-Golay, quadratic, window " + std::to_string(2 * half_window + 1) + " samples";
    for (std::size_t k = 0; k < d.d1.size(); ++k) {
      const std::size_t r = d.first + k;
      DynamicsSample s;
      s.q = q[r];
      s.qd = d.d1[k];
      s.qdd = d.d2[k];
      for (std::size_t i = 0; i < n; ++i)
        s.tau.push_back(csv.at(r, ctau[i]));
      samples.push_back(std::move(s));
    }
  }
  return samples;
}

int cmd_identify(const std::string& robot_file, const std::string& log_file, int half_window) {
  const RobotModel model = load_robot_model(robot_file);
  const CsvTable csv = CsvTable::read(log_file);
  const std::size_t n = model.dof();
  std::string rates;
  const std::vector<DynamicsSample> samples =
      identification_samples(model, csv, half_window, rates);
  const BaseParameters base = base_parameters(model);
  IdentificationResult result;
  try {
    result = identify(model, base, samples);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(csv.file() + ": " + e.what());
  }
  nlohmann::json params = nlohmann::json::array();
  for (Eigen::Index b = 0; b < base.rank; ++b) {
    params.push_back({{"expression", base.expressions[static_cast<std::size_t>(b)]},
                      {"estimate", result.beta[b]},
                      {"std", result.beta_std[b]},
                      {"model_value", result.beta_model[b]}});
  }
  nlohmann::json residual = nlohmann::json::object();
  for (std::size_t i = 0; i < n; ++i) {
    residual[model.joints[i].name] = result.residual_rms[static_cast<Eigen::Index>(i)];
  }
  const nlohmann::json out = {
      {"robot", model.name},
      {"samples", result.samples},
      {"rates", rates},
      {"parameter_order",
       "m, mx, my, mz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz per link: first moments "
       "and inertia about the link frame origin"},
      {"base_parameters", params},
      {"unidentifiable", base.unidentifiable},
      {"only_in_combinations", base.only_in_combinations},
      {"identifiable_alone", base.identifiable_alone},
      {"condition_number", result.condition_number},
      {"residual_rms", residual}};
  std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace cobot_guard::app
