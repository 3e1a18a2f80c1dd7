#pragma once
/// Scenario files (docs/formats.md): a cell, a robot trajectory, people, sensor settings,
/// faults on schedule and the expectations a run must meet. Loading throws ConfigError naming
/// file, line and key.

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "config/config.hpp"

namespace cobot_guard {

struct ScenarioKeyframe {
  double t_s = 0.0;
  Eigen::Vector2d xy_m = Eigen::Vector2d::Zero();
  double yaw_deg = 0.0;
};

struct ScenarioReach {
  double t_s = 0.0;
  std::optional<Eigen::Vector3d> target_m;  ///< empty: arm down again
  bool right_hand = true;
};

struct ScenarioHuman {
  std::string id;
  double height_m = 1.75;
  std::vector<ScenarioKeyframe> keyframes;  ///< increasing t_s
  std::vector<ScenarioReach> reach;         ///< increasing t_s
};

struct ScenarioFault {
  double t_s = 0.0;
  std::string kind;  ///< drop_joint_states, drop_points, freeze_points, nan_joint_state,
                     ///< wrong_joint_count, out_of_order_stamps, oversized_points, kill_monitor
  double duration_s = 0.0;
};

struct ScenarioExpectation {
  std::string kind;  ///< no_contact, min_separation_at_least, scale_between, stopped_within,
                     ///< resumes_within, mode_is, contact_speed_at_most
  double meters = 0.0;
  double from_s = 0.0, to_s = 0.0;
  double min = 0.0, max = 0.0;
  double after_s = 0.0, within_s = 0.0;
  std::string mode;
  int body_region = 0;
  double speed_m_per_s = 0.0;
  int line = 0;  ///< where it was written, for reports
};

struct Scenario {
  std::string name;
  std::string description;
  std::filesystem::path file;
  CellConfig cell;
  double duration_s = 0.0;
  std::uint32_t seed = 0;
  std::vector<double> trajectory_t_s;
  std::vector<std::vector<double>> trajectory_q;
  bool loop = false;
  std::vector<ScenarioHuman> humans;
  std::optional<bool> labels;  ///< sensor override
  std::vector<ScenarioFault> faults;
  std::vector<ScenarioExpectation> expect;
};

/// Loads and checks a scenario and the cell it names. Throws ConfigError.
[[nodiscard]] Scenario load_scenario(const std::filesystem::path& file);

}  // namespace cobot_guard
