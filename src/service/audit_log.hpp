#pragma once
/// The audit log: the monitor's safety record (docs/formats.md, "The audit log"). One JSON
/// object per line: every start and stop, mode change, fault (with its reason) and reset (with
/// its sender), with CLOCK_MONOTONIC and wall-clock stamps, the program's version and the
/// configuration's hashes. Each line is one write(2) from the safety cycle, so it is in the
/// kernel (and survives the process's death, SIGKILL included) before the status that shows the
/// event is published; a thread of its own syncs it to the disk (fdatasync) right after, so the
/// cycle never waits for the disk. Rotated by size: FILE becomes FILE.1, FILE.1 FILE.2, and so
/// on up to FILE.keep. A write or sync that fails (a full disk, an I/O error) makes the log
/// failed for good: error() says why, and the service stops the robot (a record that cannot be
/// kept is a fault).

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>

#include "config/config.hpp"

namespace cobot_guard {

using AuditOptions = AuditConfig;  ///< the cell's `audit` (config/config.hpp)

/// The log cannot be opened or its first line written; the message names the file.
class AuditError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One line being composed: a fixed buffer (no allocation in the cycle), always valid JSON: a
/// string is cut (ending in "...", never inside a UTF-8 character) when it does not fit, the
/// fields after it are left out and the line says "truncated": true; bytes that are not UTF-8
/// are written as '?'.
class AuditLine {
 public:
  /// Starts {"t_mono_ns":..., "t_wall":"...Z", "event":"kind"; `sim_ns` >= 0 adds "t_sim_ns".
  AuditLine(std::string_view event, std::int64_t mono_ns, std::int64_t wall_ns,
            std::int64_t sim_ns) noexcept;
  AuditLine& text(std::string_view key, std::string_view value) noexcept;
  AuditLine& number(std::string_view key, double value) noexcept;  ///< null when not finite
  AuditLine& integer(std::string_view key, std::int64_t value) noexcept;
  AuditLine& boolean(std::string_view key, bool value) noexcept;
  /// Closes the object with "\n"; the view stays valid while this line lives.
  [[nodiscard]] std::string_view finish() noexcept;

 private:
  [[nodiscard]] std::size_t room() const noexcept;
  void put(std::string_view s) noexcept;
  /// Writes `,"key":` if the key and `value_bytes` more fit; else marks the line truncated.
  bool begin_field(std::string_view k, std::size_t value_bytes) noexcept;
  void field(std::string_view k, std::string_view json_value) noexcept;
  static constexpr std::size_t kCapacity = 8192;
  static constexpr std::size_t kReserve = 32;  ///< for ',"truncated":true}\n'
  std::array<char, kCapacity> buf_{};
  std::size_t size_ = 0;
  bool truncated_ = false;
};

class AuditLog {
 public:
  /// Opens (creates, mode 0640, or appends to) the file and locks FILE.lock; throws AuditError
  /// naming it (also when another monitor holds the lock).
  explicit AuditLog(const AuditOptions& options);
  /// Syncs what was written and stops the sync thread.
  ~AuditLog();
  AuditLog(const AuditLog&) = delete;
  AuditLog& operator=(const AuditLog&) = delete;

  /// Appends one line (one write(2)), rotating first when it would take the file beyond
  /// max_bytes, and wakes the sync thread. False once the log has failed (error() says why).
  bool append(std::string_view line) noexcept;
  /// Null while the log is healthy; else why it failed ("audit log FILE: write: ..."), for
  /// the life of this object.
  [[nodiscard]] const char* error() const noexcept;
  /// Blocks until every line appended so far is synced (or the log failed); for tests and
  /// the stop.
  bool flush() noexcept;
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return options_.path; }

  /// How the run before this one ended, by the file's last line when it was opened (FILE.1's
  /// if FILE was empty): no record at all; a `stop` line saying it held no latched fault
  /// (SIGINT or SIGTERM); or anything else: a stop while latched, another event, a cut or
  /// unreadable line (killed, crashed, a watchdog's abort, a full disk).
  enum class PreviousEnd { kNone, kStopped, kUnclean };
  [[nodiscard]] PreviousEnd previous_end() const noexcept { return previous_end_; }
  /// The previous run's last event ("mode", "fault", ...; "a cut line", "an unreadable
  /// line"), empty without one.
  [[nodiscard]] const std::string& previous_last_event() const noexcept {
    return previous_last_event_;
  }
  /// The cell file's SHA-256 that last line names (a stop line's), empty without one.
  [[nodiscard]] const std::string& previous_cell_sha256() const noexcept {
    return previous_cell_sha256_;
  }

 private:
  void fail(const char* what, int err) noexcept;
  bool rotate() noexcept;
  void sync_loop() noexcept;

  AuditOptions options_;
  std::string path_text_;
  PreviousEnd previous_end_ = PreviousEnd::kNone;
  std::string previous_last_event_, previous_cell_sha256_;
  int fd_ = -1;
  int lock_fd_ = -1;  ///< FILE.lock, flock'ed: one monitor per log
  std::uint64_t size_ = 0;
  std::array<char, 512> error_text_{};
  std::atomic<int> state_{0};  ///< 0 healthy, 1 failing (error_text_ being written), 2 failed
  std::mutex mutex_;           ///< guards what the sync thread is handed (never held over a sync)
  std::condition_variable wake_, synced_;
  std::uint64_t appended_ = 0, synced_upto_ = 0;  ///< lines
  /// Dups of the files written since the sync thread last looked (a rotation each, the first
  /// the constructor's), for it to sync, oldest first; full: the log fails.
  static constexpr std::size_t kHanded = 8;
  std::array<int, kHanded> handed_{};
  std::size_t handed_count_ = 0;
  bool sync_dir_ = false, stopping_ = false;
  std::thread sync_thread_;
};

/// SHA-256 of a file's bytes as 64 hex digits; "" when it cannot be read.
[[nodiscard]] std::string file_sha256(const std::filesystem::path& file);

}  // namespace cobot_guard
