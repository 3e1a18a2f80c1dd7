#pragma once
/// The hand-guiding law (issue 7): raw wrench -> compensated wrench at the tool centre point
/// (wrench.hpp) -> admittance (admittance.hpp) -> Cartesian speed limits -> redundant velocity
/// IK with joint-limit null space and joint velocity limits (model/inverse_kinematics.hpp) ->
/// scaled by the monitor's speed scaling alpha. Pure (no DDS, no YAML), no allocation.
///
/// Anti-windup: the admittance velocity state is set to the twist actually commanded (after
/// the speed limits, the IK's limit scaling and alpha), so a limited or scaled-down motion does
/// not store velocity that would surge out when the limit lifts.

#include <array>
#include <span>

#include "guiding/admittance.hpp"
#include "guiding/wrench.hpp"
#include "model/inverse_kinematics.hpp"

namespace cobot_guard {

struct HandGuidingParams {
  AdmittanceParams admittance;
  WrenchParams wrench;
  double max_linear_speed_m_per_s = 0.0;     ///< at the tool centre point (ISO 10218-1: 0.25)
  double max_angular_speed_rad_per_s = 0.0;  ///< of the tool
  IkParams ik;
};

/// Constant after configuration.
struct HandGuidingModel {
  HandGuidingParams params;
  AdmittanceModel admittance;
};

/// Throws std::invalid_argument on parameters make_admittance rejects.
[[nodiscard]] HandGuidingModel make_hand_guiding(const HandGuidingParams& params);

struct HandGuidingData {
  AdmittanceData admittance;
  WrenchData wrench;
  Vector6d twist_B = Vector6d::Zero();  ///< commanded tool twist [v; w] in B
  std::array<double, kMaxJoints> qd_cmd{};
  IkResult ik;
};

/// Result of one guiding cycle.
struct HandGuidingStep {
  bool ok = false;  ///< false: command zero (wrench fault or IK failure)
  WrenchFault wrench = WrenchFault::kNone;
  bool speed_limited = false;  ///< a Cartesian speed limit was active
};

/// Sensor pose in B from the flange pose (needs forward_kinematics).
[[nodiscard]] Eigen::Isometry3d sensor_pose_B(const HandGuidingModel& model,
                                              const RobotModel& robot,
                                              const RobotData& data) noexcept;

/// Guiding begins (enable rising edge): tares the sensor on `raw_S`, admittance at rest.
/// Returns false, taring nothing, when `raw_S` is not plausible for the tool at rest
/// (tare_plausible): guiding must not start.
[[nodiscard]] bool hand_guiding_start(const HandGuidingModel& model, HandGuidingData& data,
                                      const RobotModel& robot, const RobotData& robot_data,
                                      const Wrench& raw_S) noexcept;

/// Guiding ends or must halt: zero command, admittance at rest.
void hand_guiding_stop(HandGuidingData& data) noexcept;

/// One cycle at joint positions q (forward_kinematics already done): writes data.qd_cmd
/// (robot.dof() entries) and data.twist_B. alpha in [0, 1] scales the whole motion.
HandGuidingStep hand_guiding_step(const HandGuidingModel& model, HandGuidingData& data,
                                  const RobotModel& robot, const RobotData& robot_data,
                                  DynamicsData& dyn, std::span<const double> q, const Wrench& raw_S,
                                  double alpha) noexcept;

}  // namespace cobot_guard
