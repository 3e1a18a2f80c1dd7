// `cobot-guard calibrate`: kinematic calibration from measured tool poses (seed Ex.2).

#include <iostream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "app/commands.hpp"
#include "app/csv_inputs.hpp"
#include "config/config.hpp"
#include "config/csv.hpp"
#include "model/calibration.hpp"

namespace cobot_guard::app {

std::vector<PoseMeasurement> pose_measurements(const RobotModel& model, const CsvTable& csv,
                                               bool& orientation) {
  const std::size_t n = model.dof();
  std::vector<std::size_t> cq(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::string u = model.joints[i].type == JointType::kRevolute ? "rad" : "m";
    cq[i] = csv.column("q" + std::to_string(i + 1) + "_" + u);
  }
  const std::size_t cx = csv.column("x_m"), cy = csv.column("y_m"), cz = csv.column("z_m");
  orientation = csv.has("rx_rad") || csv.has("ry_rad") || csv.has("rz_rad");
  std::size_t crx = 0, cry = 0, crz = 0;
  if (orientation) {
    crx = csv.column("rx_rad");
    cry = csv.column("ry_rad");
    crz = csv.column("rz_rad");
  }
  std::vector<PoseMeasurement> meas;
  for (std::size_t r = 0; r < csv.rows(); ++r) {
    PoseMeasurement m;
    for (std::size_t i = 0; i < n; ++i)
      m.q.push_back(csv.at(r, cq[i]));
    m.X_BT.translation() = Eigen::Vector3d(csv.at(r, cx), csv.at(r, cy), csv.at(r, cz));
    if (orientation) {
      const Eigen::Vector3d rv(csv.at(r, crx), csv.at(r, cry), csv.at(r, crz));
      const double angle = rv.norm();
      m.X_BT.linear() = angle > 0 ? Eigen::AngleAxisd(angle, rv / angle).toRotationMatrix()
                                  : Eigen::Matrix3d::Identity();
    }
    meas.push_back(std::move(m));
  }
  return meas;
}

int cmd_calibrate(const std::string& robot_file, const std::string& measurements_file,
                  const std::string& output_file, double threshold) {
  const RobotModel model = load_robot_model(robot_file);
  const CsvTable csv = CsvTable::read(measurements_file);
  bool orientation = false;
  const std::vector<PoseMeasurement> meas = pose_measurements(model, csv, orientation);
  CalibrationOptions options;
  options.use_orientation = orientation;
  options.threshold = threshold;
  CalibrationResult result;
  try {
    result = calibrate(model, meas, options);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(csv.file() + ": " + e.what());
  }
  if (!result.converged) {
    std::cerr << "error: calibration did not converge below " << threshold << " in "
              << result.iterations << " iterations; the corrected model was not written\n";
    return 1;
  }
  save_robot_model(
      result.calibrated, output_file,
      "Calibrated by cobot-guard calibrate from " + robot_file + " and " + measurements_file +
          ".\nUnidentifiable (kept nominal): " + [&] {
            std::string s;
            for (const auto& u : result.unidentifiable)
              s += (s.empty() ? "" : ", ") + u;
            return s.empty() ? std::string("none") : s;
          }());
  nlohmann::json corrections = nlohmann::json::object();
  for (std::size_t k = 0; k < result.parameter_names.size(); ++k) {
    const double c = result.correction[static_cast<Eigen::Index>(k)];
    if (c != 0.0)
      corrections[result.parameter_names[k]] = c;
  }
  const nlohmann::json out = {{"robot", model.name},
                              {"measurements", meas.size()},
                              {"uses_orientation", orientation},
                              {"iterations", result.iterations},
                              {"residual_before",
                               {{"position_rms_m", result.position_rms_before_m},
                                {"orientation_rms_rad", result.orientation_rms_before_rad}}},
                              {"residual_after",
                               {{"position_rms_m", result.position_rms_after_m},
                                {"orientation_rms_rad", result.orientation_rms_after_rad}}},
                              {"corrections_m_or_rad", corrections},
                              {"unidentifiable", result.unidentifiable},
                              {"output", output_file}};
  std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace cobot_guard::app
