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
                     ///< wrong_joint_count, out_of_order_stamps, oversized_points, kill_monitor,
                     ///< nan_wrench, drop_wrench, drop_enable (hand guiding)
  double duration_s = 0.0;
};

/// The hand-guiding operator of a scenario (key `hand_guiding`; the cell must configure it).
struct ScenarioGuiding {
  struct Enable {
    double t_s = 0.0;
    bool pressed = false;
  };
  /// A push on the handle, held until the next entry: force and torque about the tool centre
  /// point, in the cell frame W.
  struct Push {
    double t_s = 0.0;
    Eigen::Vector3d force_n = Eigen::Vector3d::Zero();
    Eigen::Vector3d torque_n_m = Eigen::Vector3d::Zero();
  };
  bool present = false;
  std::string operator_id;  ///< human whose hand holds the handle; empty: nobody drawn
  bool right_hand = true;
  double position_loop_bandwidth_hz = 0.0;
  double force_noise_n = 0.0;  ///< standard deviation of the simulated sensor, per axis
  std::vector<Enable> enable;  ///< increasing t_s; released before the first entry
  std::vector<Push> push;      ///< increasing t_s; no push before the first entry
};

struct ScenarioExpectation {
  std::string kind;  ///< no_contact, no_moving_contact, min_separation_at_least, scale_between,
                     ///< stopped_within, resumes_within, mode_is, contact_speed_at_most,
                     ///< tool_moved, guiding_stops_within, scale_dips_below
  double meters = 0.0;
  double from_s = 0.0, to_s = 0.0;
  double min = 0.0, max = 0.0;
  double after_s = 0.0, within_s = 0.0;
  std::string mode;
  int body_region = 0;
  double speed_m_per_s = 0.0;
  Eigen::Vector3d displacement_m = Eigen::Vector3d::Zero();  ///< tool_moved, in W
  double tolerance_m = 0.0;                                  ///< tool_moved
  int line = 0;                                              ///< where it was written, for reports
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
  ScenarioGuiding guiding;
  std::vector<ScenarioExpectation> expect;
};

/// Loads and checks a scenario and the cell it names. Throws ConfigError.
[[nodiscard]] Scenario load_scenario(const std::filesystem::path& file);

}  // namespace cobot_guard
