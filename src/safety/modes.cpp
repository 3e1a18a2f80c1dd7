#include "safety/modes.hpp"

namespace cobot_guard {

Mode ModeMachine::update(const ModeInputs& in) noexcept {
  if (latched_) {
    if (in.reset_requested && in.inputs_valid && !in.fault) {
      latched_ = false;
      restored_since_ns_ = -1;
    } else {
      return mode_ = Mode::kFaultStop;
    }
  }
  if (in.fault || (!in.inputs_valid && had_valid_inputs_)) {
    latched_ = true;
    return mode_ = Mode::kFaultStop;
  }
  if (!in.inputs_valid)
    return mode_ = Mode::kFaultStop;  // start-up: not latched
  had_valid_inputs_ = true;
  if (in.violated) {
    restored_since_ns_ = -1;
    return mode_ = Mode::kProtectiveStop;
  }
  if (mode_ == Mode::kProtectiveStop || mode_ == Mode::kFaultStop) {
    // Leaving a stop: the separation must be restored with margin, and stay so for the hold.
    if (!in.restored) {
      restored_since_ns_ = -1;
      return mode_ = mode_ == Mode::kFaultStop ? Mode::kProtectiveStop : mode_;
    }
    if (restored_since_ns_ < 0)
      restored_since_ns_ = in.now_ns;
    if (in.now_ns - restored_since_ns_ < params_.resume_hold_ns)
      return mode_ = Mode::kProtectiveStop;
  }
  restored_since_ns_ = -1;
  return mode_ = in.alpha >= 1.0 ? Mode::kNormal : Mode::kReduced;
}

}  // namespace cobot_guard
