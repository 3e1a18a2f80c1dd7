#pragma once
#include <stdexcept>
#include <string>

namespace cobot_guard {

/// A configuration file that cannot be used. The message names the file, the line, the key,
/// the value found and what was expected: "cell.yaml:41: safety.timeouts.joint_state_s: -1
/// must be > 0". Commands turn it into exit code 2.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace cobot_guard
