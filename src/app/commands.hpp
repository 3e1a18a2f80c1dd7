#pragma once
/// Subcommands that live in files of their own.

#include <string>
#include <vector>

namespace cobot_guard::app {

/// `identify --robot R.yaml --log samples.csv [--window H]`; throws ConfigError on bad input.
int cmd_identify(const std::string& robot_file, const std::string& log_file, int half_window);

/// `calibrate --robot R.yaml --measurements poses.csv --output out.yaml`; throws ConfigError on
/// bad input; returns 1 when the iteration does not converge.
/// `run [SCENARIO.yaml...] [--json]`: exit 0 only if every expectation of every scenario holds.
/// `--report FILE` (empty: none) writes the HTML report; `--timeline FILE` (empty: none) a CSV
/// of every robot step (docs/formats.md).
/// `--realtime`: paced on the wall clock instead of lockstep in simulated time; `--direct`: the
/// monitor law called in this process without DDS (lockstep, the same timeline).
int cmd_run(const std::vector<std::string>& scenarios, bool json, int domain,
            const std::string& report_file, const std::string& timeline_file, bool realtime,
            bool direct, const std::string& keystore);

/// `replay SCENARIO.yaml --domain N`: the simulated cell only, against a running `serve`.
int cmd_replay(const std::string& scenario, bool json, int domain, bool realtime,
               const std::string& keystore);

int cmd_calibrate(const std::string& robot_file, const std::string& measurements_file,
                  const std::string& output_file, double threshold);

struct DdsOptions;
/// `teach-background --config CELL --sensor NAME --output FILE.pcd [--frames N] [--timeout S]`:
/// N frames of that sensor from its topic, their per-pixel median checked against the cell's
/// geometry and written as a PCD file; exit 1 when the frames do not come or are refused.
int cmd_teach_background(const DdsOptions& o, const std::string& sensor_name,
                         const std::string& output, int frame_count, double timeout_s);

}  // namespace cobot_guard::app
