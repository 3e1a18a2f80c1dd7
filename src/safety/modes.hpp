#pragma once
/// The monitor's mode logic. Pure, no allocation.
///
/// - fault_stop: inputs missing, stale or invalid, disagreeing distance channels, internal
///   error. Latched once the monitor has had valid inputs: it stays until a reset request
///   arrives while the inputs are valid again. Before the first valid inputs (start-up) it is
///   not latched, so a monitor that starts before its sensors does not need a reset.
/// - protective_stop: the separation is violated even at standstill (D < S_p(0)). It resumes
///   by itself once D >= S_p(0) + resume_margin (hysteresis) has held for resume_hold.
/// - reduced: alpha < 1; normal: alpha = 1.

#include <cstdint>

#include "core/types.hpp"

namespace cobot_guard {

struct ModeParams {
  std::int64_t resume_hold_ns = 0;
  double resume_margin_m = 0.0;
};

struct ModeInputs {
  std::int64_t now_ns = 0;       ///< CLOCK_MONOTONIC
  bool inputs_valid = false;     ///< input-health law passed
  bool fault = false;            ///< a latching fault this cycle (channels disagree, error)
  bool violated = false;         ///< D < S_p at standstill
  bool restored = false;         ///< D >= S_p(0) + resume_margin
  bool reset_requested = false;  ///< a reset request arrived since the last cycle
  double alpha = 0.0;            ///< SSM scale when allowed to move
};

class ModeMachine {
 public:
  explicit ModeMachine(const ModeParams& params) : params_(params) {}

  /// Advances one cycle; returns the mode. The allowed scale is 0 in either stop.
  Mode update(const ModeInputs& in) noexcept;

  [[nodiscard]] bool latched() const noexcept { return latched_; }
  /// Latched from the start (a monitor restarted after its predecessor ended without a stop):
  /// fault_stop until a reset while the inputs are valid.
  void latch() noexcept {
    latched_ = true;
    had_valid_inputs_ = true;
  }
  [[nodiscard]] Mode mode() const noexcept { return mode_; }

 private:
  ModeParams params_;
  Mode mode_ = Mode::kFaultStop;
  bool latched_ = false;
  bool had_valid_inputs_ = false;
  std::int64_t restored_since_ns_ = -1;
};

}  // namespace cobot_guard
