#pragma once
/// Force/torque sensor processing for hand guiding (issue 7, step 1). Pure, no allocation.
///
/// Frames: S the sensor, N the flange (last DH frame), T the tool centre point (the handle),
/// B the robot base. The sensor measures the wrench the tool exerts on it, expressed in S with
/// the torque about the origin of S:
///
///   w_S = w_push_S + w_tool_S + bias,
///   w_tool_S = [R_SB m g_B ; p_SC x R_SB m g_B]     (tool weight, rotated with the flange)
///
/// Gravity compensation subtracts w_tool_S from the model; taring subtracts the bias measured
/// when guiding is enabled (no push then). The rest is moved to the tool centre point and
/// expressed in B (force f_B = R_BS f_S; torque about T: tau_T_B = R_BS tau_S + p_TS_B x f_B),
/// low-pass filtered (first order, exact: y += (1 - exp(-2 pi f_c dt)) (u - y)) and passed
/// through a deadband that subtracts its width from the norm, continuous and direction
/// preserving: f' = f max(0, |f| - d) / |f|.

#include <Eigen/Geometry>

#include "guiding/admittance.hpp"

namespace cobot_guard {

struct WrenchParams {
  Eigen::Isometry3d X_NS = Eigen::Isometry3d::Identity();  ///< sensor in the flange frame
  double tool_mass_kg = 0.0;                               ///< everything beyond the sensor
  Eigen::Vector3d p_SC = Eigen::Vector3d::Zero();          ///< tool centre of mass in S [m]
  double deadband_force_n = 0.0;
  double deadband_torque_n_m = 0.0;
  double cutoff_hz = 0.0;       ///< low-pass cut-off; 0: no filter
  double max_force_n = 0.0;     ///< a larger raw force is implausible: stop
  double max_torque_n_m = 0.0;  ///< a larger raw torque is implausible: stop
  /// A tare takes the reading less the tool's weight as the sensor's offset: it must be the
  /// tool at rest, so an offset beyond these (someone already pushing) refuses to start.
  double tare_max_force_n = 0.0;
  double tare_max_torque_n_m = 0.0;
  double dt_s = 0.0;  ///< filter step [s]
};

/// A wrench: force [N] and torque [N m].
struct Wrench {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
};

enum class WrenchFault { kNone, kNonFinite, kImplausible };

/// Filter and bias state.
struct WrenchData {
  Wrench bias_S;                           ///< tared offset in S
  Vector6d filtered_B = Vector6d::Zero();  ///< [f; tau about T] in B, after the low-pass
  Vector6d output_B = Vector6d::Zero();    ///< after the deadband: what drives the admittance
  bool primed = false;                     ///< the filter holds a value
};

/// Weight of the tool as the sensor sees it (w_tool_S above). R_BS: sensor orientation in B.
[[nodiscard]] Wrench tool_gravity_S(const WrenchParams& params, const Eigen::Matrix3d& R_BS,
                                    const Eigen::Vector3d& g_B) noexcept;

/// Checks a raw sample: non-finite or beyond max_force_n / max_torque_n_m.
[[nodiscard]] WrenchFault check_wrench(const WrenchParams& params, const Wrench& raw_S) noexcept;

/// Whether `raw_S` is plausible for the tool at rest: less the tool's weight, within
/// tare_max_force_n and tare_max_torque_n_m (and finite).
[[nodiscard]] bool tare_plausible(const WrenchParams& params, const Wrench& raw_S,
                                  const Eigen::Isometry3d& X_BS,
                                  const Eigen::Vector3d& g_B) noexcept;

/// Takes the current raw sample as the bias (after gravity compensation) and clears the filter.
void tare(const WrenchParams& params, WrenchData& data, const Wrench& raw_S,
          const Eigen::Isometry3d& X_BS, const Eigen::Vector3d& g_B) noexcept;

/// Processes one raw sample: compensation, bias, transform to T in B, filter, deadband.
/// Returns data.output_B. X_BS: sensor pose in B; p_BT: tool centre point in B.
const Vector6d& process_wrench(const WrenchParams& params, WrenchData& data, const Wrench& raw_S,
                               const Eigen::Isometry3d& X_BS, const Eigen::Vector3d& p_BT,
                               const Eigen::Vector3d& g_B) noexcept;

}  // namespace cobot_guard
