#pragma once
/// Cartesian admittance law for hand guiding (seed Ex.3.2-3.3), one decoupled axis per
/// component of the tool twist [v_x v_y v_z w_x w_y w_z] in the robot base frame B:
///
///   M_d xdd + D_d xd + K_d x = f
///
/// x is the displacement since guiding started, f the force (torque) at the tool centre point.
/// D_d is given directly (a damping ratio would give zero damping at K_d = 0, the manual
/// guidance case, where the robot must stay where the operator leaves it).
///
/// Discretisation: exact zero-order hold. With z = [x, xd] and zd = A z + b f,
/// A = [0 1; -K/M -D/M], b = [0; 1/M], one step of dt is z+ = Ad z + bd f with
/// Ad = exp(A dt) and bd = int_0^dt exp(A s) ds b, both from the matrix exponential of the
/// augmented 3 x 3 matrix [A b; 0 0] dt, computed once at configuration time. For a force held
/// over the step the result is the exact solution of the ODE, whatever dt.

#include <Eigen/Core>
#include <array>

namespace cobot_guard {

using Vector6d = Eigen::Matrix<double, 6, 1>;

/// One axis of the prescribed admittance.
struct AdmittanceAxis {
  double mass = 0.0;       ///< M_d [kg] or [kg m^2]
  double damping = 0.0;    ///< D_d [N s/m] or [N m s/rad]
  double stiffness = 0.0;  ///< K_d [N/m] or [N m/rad]; 0 for manual guidance
  bool enabled = false;    ///< a disabled axis never moves
};

struct AdmittanceParams {
  std::array<AdmittanceAxis, 6> axes{};  ///< v_x v_y v_z w_x w_y w_z
  double dt_s = 0.0;                     ///< step [s]
};

/// The discretised law (constant after configuration).
struct AdmittanceModel {
  std::array<Eigen::Matrix2d, 6> Ad{};
  std::array<Eigen::Vector2d, 6> bd{};
  std::array<bool, 6> enabled{};
  double dt_s = 0.0;
};

/// State: displacement and velocity per axis.
struct AdmittanceData {
  Vector6d x = Vector6d::Zero();
  Vector6d xd = Vector6d::Zero();
};

/// Discretises the law. Throws std::invalid_argument when a mass or dt is not > 0, or a
/// damping or stiffness is negative or non-finite (config checks these first, with file:line).
[[nodiscard]] AdmittanceModel make_admittance(const AdmittanceParams& params);

/// Back to rest at the current pose (x = 0, xd = 0): guiding (re)starts without a jump.
void admittance_reset(AdmittanceData& data) noexcept;

/// One step with the wrench f held over it; returns the new twist (data.xd).
const Vector6d& admittance_step(const AdmittanceModel& model, AdmittanceData& data,
                                const Vector6d& f) noexcept;

}  // namespace cobot_guard
