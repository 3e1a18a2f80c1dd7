#pragma once
/// JSON views of configuration and samples for the command line (nlohmann::json).

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "config/config.hpp"
#include "core/types.hpp"
#include "transport/transport.hpp"

namespace cobot_guard::app {

/// A 4 x 4 homogeneous transform as a list of rows [m].
nlohmann::json matrix_rows(const Eigen::Matrix4d& m);
nlohmann::json to_json(const RobotModel& model);
nlohmann::json to_json(const CellConfig& cell);
nlohmann::json to_json(const SafetyStatusSample& s);
nlohmann::json to_json(const JointStateSample& s);
/// Header, layout and point count of a cloud (not its bytes).
nlohmann::json to_json(const PointCloudSample& s);
nlohmann::json to_json(const WrenchSample& s);

/// NaN and infinities have no JSON form: they are written as null.
nlohmann::json number(double v);

}  // namespace cobot_guard::app
