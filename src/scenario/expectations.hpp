#pragma once
/// A scenario's expectations (docs/formats.md, "expect") judged on a finished run: its timeline,
/// contacts and task time, all from the simulated cell's ground truth and the scale the robot
/// received, never from what the monitor reports about itself (except `mode_is`, which checks
/// the reported mode).

#include "scenario/runner.hpp"
#include "scenario/scenario.hpp"

namespace cobot_guard {

/// Fills r.expectations (one result per expectation, in file order) and r.passed.
void evaluate_expectations(const Scenario& sc, RunResult& r);

}  // namespace cobot_guard
