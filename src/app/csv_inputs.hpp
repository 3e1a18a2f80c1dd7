#pragma once
/// The CSV inputs of `identify` and `calibrate` (docs/formats.md), read into the model's
/// samples: the columns each robot needs, uniform sampling and the derivatives where rates are
/// not logged. Errors throw ConfigError naming the file, line and column. Apart from the
/// commands so that the fuzz target (fuzz/fuzz_csv.cpp) reaches them without the solvers.

#include <string>
#include <vector>

#include "config/csv.hpp"
#include "model/calibration.hpp"
#include "model/identification.hpp"
#include "model/robot_model.hpp"

namespace cobot_guard::app {

/// One dynamics sample per row (logged qd, qdd) or per row the Savitzky-Golay window of
/// 2 half_window + 1 samples covers (t_s and q only). `rates` says which.
[[nodiscard]] std::vector<DynamicsSample> identification_samples(const RobotModel& model,
                                                                 const CsvTable& csv,
                                                                 int half_window,
                                                                 std::string& rates);

/// One measured tool pose per row; `orientation` whether the rows carry rx, ry, rz.
[[nodiscard]] std::vector<PoseMeasurement> pose_measurements(const RobotModel& model,
                                                             const CsvTable& csv,
                                                             bool& orientation);

}  // namespace cobot_guard::app
