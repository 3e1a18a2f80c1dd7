#pragma once
/// Helpers shared by the tests: paths, seeded randomness, child processes, waiting on a
/// condition with a timeout (no test sleeps for a result).

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace cobot_guard::test {

/// Absolute path of a file in the source tree ("config/robots/ur5e.yaml").
std::filesystem::path source_path(const std::string& relative);

/// The built cobot-guard command.
std::filesystem::path binary_path();

/// Seed for property tests: COBOT_GUARD_TEST_SEED if set, else a fixed default; printed.
std::uint32_t test_seed();

/// Polls `condition` until it holds or `timeout` passes; true if it held.
bool wait_for(const std::function<bool()>& condition, std::chrono::milliseconds timeout);

/// Result of a finished command.
struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

/// Runs the command to completion, capturing stdout and stderr.
CommandResult run_command(const std::vector<std::string>& argv);

/// A child process that is killed (SIGTERM, then SIGKILL) when the handle goes.
class ChildProcess {
 public:
  explicit ChildProcess(const std::vector<std::string>& argv, const std::string& stderr_file = "");
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  /// Sends SIGTERM and waits; returns the exit code (128 + signal if killed).
  int terminate(std::chrono::milliseconds grace = std::chrono::milliseconds(3000));
  [[nodiscard]] bool running();
  /// SIGKILL at once (no handler runs) and waits.
  void kill_hard();
  [[nodiscard]] int pid() const noexcept { return pid_; }

 private:
  int pid_ = -1;
  int status_ = 0;
  bool reaped_ = false;
};

/// Writes text to a fresh file under the test's temporary folder; returns its path.
std::filesystem::path write_temp(const std::string& name, const std::string& text);

/// A bundled cell (config/cells/BUNDLED) with each `from` text replaced by its `to`, and the
/// robot model and Cyclone XML paths made absolute, written to NAME/cell.yaml under the test's
/// temporary folder; returns its path.
std::filesystem::path edited_cell(const std::string& bundled, const std::string& name,
                                  std::vector<std::pair<std::string, std::string>> edits);

/// The same with the cell's second camera (`opposite`) left out, for tests that feed one.
std::filesystem::path one_camera_cell(const std::string& bundled, const std::string& name,
                                      std::vector<std::pair<std::string, std::string>> edits = {});

/// Reads a whole file.
std::string read_text(const std::filesystem::path& file);

}  // namespace cobot_guard::test
