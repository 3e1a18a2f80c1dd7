#pragma once
/// Subcommands that live in files of their own.

#include <string>

namespace cobot_guard::app {

/// `identify --robot R.yaml --log samples.csv [--window H]`; throws ConfigError on bad input.
int cmd_identify(const std::string& robot_file, const std::string& log_file, int half_window);

}  // namespace cobot_guard::app
