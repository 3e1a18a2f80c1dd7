#include "service/audit_log.hpp"

#include <fcntl.h>
#include <openssl/evp.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <vector>

namespace cobot_guard {

namespace {

/// "2026-12-25T11:30:00.123456Z" (UTC, microseconds) into `out`; returns its length.
std::size_t format_wall(char* out, std::size_t cap, std::int64_t wall_ns) noexcept {
  const std::time_t secs = static_cast<std::time_t>(wall_ns / 1'000'000'000);
  const long micros = static_cast<long>((wall_ns % 1'000'000'000) / 1000);
  std::tm tm{};
  if (gmtime_r(&secs, &tm) == nullptr)
    return 0;
  const int n = std::snprintf(out, cap, "%04d-%02d-%02dT%02d:%02d:%02d.%06ldZ", tm.tm_year + 1900,
                              tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, micros);
  return n > 0 ? static_cast<std::size_t>(n) : 0;
}

bool sync_directory(const std::filesystem::path& file) noexcept {
  const std::filesystem::path dir = file.has_parent_path() ? file.parent_path() : ".";
  const int d = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (d < 0)
    return false;
  const bool ok = ::fsync(d) == 0;
  ::close(d);
  return ok;
}

/// The last line of the file open at `fd` (size `size` > 0), without its newline; "" when it
/// is cut (no newline at the end, or not a whole object: a line cut before an earlier fix-up).
std::string last_line(int fd, std::uint64_t size) {
  constexpr std::uint64_t kTail = 16384;  // more than a line (8 KiB)
  const std::uint64_t from = size > kTail ? size - kTail : 0;
  std::string tail(static_cast<std::size_t>(size - from), '\0');
  const ssize_t n = ::pread(fd, tail.data(), tail.size(), static_cast<off_t>(from));
  if (n != static_cast<ssize_t>(tail.size()) || tail.size() < 3 || tail.back() != '\n' ||
      tail[tail.size() - 2] != '}')
    return "";
  const std::size_t begin = tail.rfind('\n', tail.size() - 2);
  const std::size_t start = begin == std::string::npos ? 0 : begin + 1;
  const std::string line = tail.substr(start, tail.size() - 1 - start);
  return line.empty() || line.front() != '{' ? "" : line;
}

/// The text after `needle` (`"key":"`) up to the next quote in one of our lines, "" without it.
std::string text_after(const std::string& line, std::string_view needle) {
  const std::size_t at = line.find(needle);
  if (at == std::string::npos)
    return "";
  const std::size_t from = at + needle.size();
  const std::size_t end = line.find('"', from);
  return end == std::string::npos ? std::string() : line.substr(from, end - from);
}

}  // namespace

AuditLine::AuditLine(std::string_view event, std::int64_t mono_ns, std::int64_t wall_ns,
                     std::int64_t sim_ns) noexcept {
  put("{");
  integer("t_mono_ns", mono_ns);
  char wall[48];
  wall[0] = '"';
  const std::size_t n = format_wall(wall + 1, sizeof wall - 2, wall_ns);
  wall[n + 1] = '"';
  field("t_wall", std::string_view(wall, n + 2));
  if (sim_ns >= 0)
    integer("t_sim_ns", sim_ns);
  text("event", event);
}

std::size_t AuditLine::room() const noexcept {
  return truncated_ ? 0 : kCapacity - kReserve - size_;
}

void AuditLine::put(std::string_view s) noexcept {  // the caller made room
  std::memcpy(buf_.data() + size_, s.data(), s.size());
  size_ += s.size();
}

bool AuditLine::begin_field(std::string_view k, std::size_t value_bytes) noexcept {
  const std::size_t need = (size_ > 1 ? 1 : 0) + k.size() + 3 + value_bytes;
  if (need > room()) {
    truncated_ = true;  // this field and every later one are left out
    return false;
  }
  if (size_ > 1)
    put(",");
  put("\"");
  put(k);
  put("\":");
  return true;
}

void AuditLine::field(std::string_view k, std::string_view json_value) noexcept {
  if (begin_field(k, json_value.size()))
    put(json_value);
}

namespace {

/// The length of the valid UTF-8 sequence at s[i] (RFC 3629, table 3-7 of Unicode: no
/// overlong forms, no surrogates, nothing beyond U+10FFFF), 0 when it is not one.
std::size_t utf8_length(std::string_view s, std::size_t i) noexcept {
  const auto at = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = at(i);
  std::size_t len = 0;
  unsigned char lo = 0x80, hi = 0xBF;  // the second byte's range
  if (c >= 0xC2 && c <= 0xDF) {
    len = 2;
  } else if (c >= 0xE0 && c <= 0xEF) {
    len = 3;
    lo = c == 0xE0 ? 0xA0 : 0x80;
    hi = c == 0xED ? 0x9F : 0xBF;
  } else if (c >= 0xF0 && c <= 0xF4) {
    len = 4;
    lo = c == 0xF0 ? 0x90 : 0x80;
    hi = c == 0xF4 ? 0x8F : 0xBF;
  } else {
    return 0;
  }
  if (i + len > s.size() || at(i + 1) < lo || at(i + 1) > hi)
    return 0;
  for (std::size_t k = 2; k < len; ++k)
    if (at(i + k) < 0x80 || at(i + k) > 0xBF)
      return 0;
  return len;
}

}  // namespace

AuditLine& AuditLine::text(std::string_view k, std::string_view value) noexcept {
  constexpr std::string_view kCut = "...\"";
  if (!begin_field(k, 2 + kCut.size()))  // room for at least `"..."`
    return *this;
  put("\"");
  for (std::size_t i = 0; i < value.size();) {
    const char c = value[i];
    char esc[8];
    std::string_view piece;
    std::size_t used = 1;
    if (c == '"' || c == '\\') {
      esc[0] = '\\';
      esc[1] = c;
      piece = std::string_view(esc, 2);
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      const int n = std::snprintf(esc, sizeof esc, "\\u%04x", static_cast<unsigned char>(c));
      piece = std::string_view(esc, static_cast<std::size_t>(n));
    } else if (static_cast<unsigned char>(c) < 0x80) {
      piece = value.substr(i, 1);
    } else if (const std::size_t len = utf8_length(value, i); len > 0) {
      piece = value.substr(i, len);  // whole: a cut never splits a character
      used = len;
    } else {
      piece = "?";  // not UTF-8: JSON text must be
    }
    if (piece.size() + kCut.size() > room()) {
      put(kCut);  // the room checked at the start and kept since holds it
      truncated_ = true;
      return *this;
    }
    put(piece);
    i += used;
  }
  put("\"");
  return *this;
}

AuditLine& AuditLine::number(std::string_view k, double value) noexcept {
  if (!std::isfinite(value)) {
    field(k, "null");
    return *this;
  }
  char num[40];
  const int n = std::snprintf(num, sizeof num, "%.9g", value);
  field(k, std::string_view(num, static_cast<std::size_t>(n)));
  return *this;
}

AuditLine& AuditLine::integer(std::string_view k, std::int64_t value) noexcept {
  char num[32];
  const int n = std::snprintf(num, sizeof num, "%" PRId64, value);
  field(k, std::string_view(num, static_cast<std::size_t>(n)));
  return *this;
}

AuditLine& AuditLine::boolean(std::string_view k, bool value) noexcept {
  field(k, value ? "true" : "false");
  return *this;
}

std::string_view AuditLine::finish() noexcept {
  // The reserve always holds the close.
  const std::string_view close = truncated_ ? std::string_view(",\"truncated\":true}\n") : "}\n";
  std::memcpy(buf_.data() + size_, close.data(), close.size());
  size_ += close.size();
  return {buf_.data(), size_};
}

AuditLog::AuditLog(const AuditOptions& options) : options_(options) {
  path_text_ = options_.path.string();
  const auto refuse = [&](const std::string& what) {
    if (fd_ >= 0)
      ::close(fd_);
    if (lock_fd_ >= 0)
      ::close(lock_fd_);
    throw AuditError("audit log " + path_text_ + ": " + what);
  };
  if (options_.keep < 1)
    refuse("keep must be at least 1");
  // One monitor per log: a second one's lines would interleave and its stop would speak for
  // the other. Held for this object's life.
  lock_fd_ = ::open((path_text_ + ".lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0640);
  if (lock_fd_ < 0)
    refuse(std::string("cannot open its lock file ") + path_text_ +
           ".lock: " + std::strerror(errno));
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(lock_fd_);
    lock_fd_ = -1;
    refuse(err == EWOULDBLOCK ? std::string("in use by another monitor (its lock file ") +
                                    path_text_ + ".lock is held)"
                              : std::string("flock: ") + std::strerror(err));
  }
  // Non-blocking to open: a FIFO must not hang the start (it is refused below). Read and
  // write: the last byte is read back.
  fd_ = ::open(options_.path.c_str(), O_RDWR | O_CREAT | O_APPEND | O_CLOEXEC | O_NONBLOCK, 0640);
  if (fd_ < 0)
    refuse(std::string("cannot open: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0)
    refuse(std::string("fstat: ") + std::strerror(errno));
  if (!S_ISREG(st.st_mode))
    refuse("not a regular file");
  const int flags = ::fcntl(fd_, F_GETFL);
  if (flags < 0 || ::fcntl(fd_, F_SETFL, flags & ~O_NONBLOCK) != 0)
    refuse(std::string("fcntl: ") + std::strerror(errno));
  size_ = static_cast<std::uint64_t>(st.st_size);
  // How the run before ended: this file's last line, or the rotated one's if this is empty.
  bool any = size_ > 0;
  std::string last;
  if (size_ > 0) {
    last = last_line(fd_, size_);
  } else {
    const int older = ::open((path_text_ + ".1").c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
    struct stat ost {};
    if (older >= 0 && ::fstat(older, &ost) == 0 && S_ISREG(ost.st_mode) && ost.st_size > 0) {
      any = true;
      last = last_line(older, static_cast<std::uint64_t>(ost.st_size));
    }
    if (older >= 0)
      ::close(older);
  }
  if (any) {
    previous_cell_sha256_ = text_after(last, "\"cell_sha256\":\"");
    previous_last_event_ = last.empty() ? "a cut line" : text_after(last, "\"event\":\"");
    if (previous_last_event_.empty())
      previous_last_event_ = "an unreadable line";
    // Stopped cleanly: a stop line that says the monitor held no latched fault.
    const bool clean =
        previous_last_event_ == "stop" && last.find("\"latched\":false") != std::string::npos;
    previous_end_ = clean ? PreviousEnd::kStopped : PreviousEnd::kUnclean;
  }
  // A file whose last line was cut (a full disk, a crash in a write) gets its newline first,
  // so this run's lines start lines of their own.
  char last_byte = '\n';
  if (size_ > 0 && ::pread(fd_, &last_byte, 1, static_cast<off_t>(size_ - 1)) == 1 &&
      last_byte != '\n') {
    if (::write(fd_, "\n", 1) != 1)
      refuse(std::string("write: ") + std::strerror(errno));
    ++size_;
  }
  const int sync_fd = ::dup(fd_);
  if (sync_fd < 0)
    refuse(std::string("dup: ") + std::strerror(errno));
  (void)sync_directory(options_.path);
  handed_[handed_count_++] = sync_fd;
  sync_thread_ = std::thread([this] { sync_loop(); });
}

AuditLog::~AuditLog() {
  (void)flush();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  sync_thread_.join();
  if (fd_ >= 0)
    ::close(fd_);
  if (lock_fd_ >= 0)
    ::close(lock_fd_);
}

const char* AuditLog::error() const noexcept {
  return state_.load(std::memory_order_acquire) == 2 ? error_text_.data() : nullptr;
}

void AuditLog::fail(const char* what, int err) noexcept {
  int healthy = 0;
  if (!state_.compare_exchange_strong(healthy, 1, std::memory_order_acq_rel))
    return;
  char reason[128];
  const char* why = strerror_r(err, reason, sizeof reason);  // GNU: returns the text
  std::snprintf(error_text_.data(), error_text_.size(), "audit log %s: %s: %s", path_text_.c_str(),
                what, why);
  state_.store(2, std::memory_order_release);
  {
    std::lock_guard<std::mutex> lock(mutex_);  // flush() waits under it: no lost wake-up
  }
  synced_.notify_all();
}

bool AuditLog::rotate() noexcept {
  try {
    const std::string base = path_text_;
    for (int i = options_.keep - 1; i >= 1; --i) {
      const std::string from = base + "." + std::to_string(i);
      const std::string to = base + "." + std::to_string(i + 1);
      if (::rename(from.c_str(), to.c_str()) != 0 && errno != ENOENT) {
        fail("rotate", errno);
        return false;
      }
    }
    if (::rename(base.c_str(), (base + ".1").c_str()) != 0) {
      fail("rotate", errno);
      return false;
    }
  } catch (...) {  // allocation of a name
    fail("rotate", ENOMEM);
    return false;
  }
  const int fresh = ::open(options_.path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0640);
  if (fresh < 0) {
    fail("open after rotation", errno);
    return false;
  }
  const int for_sync = ::dup(fresh);
  if (for_sync < 0) {
    ::close(fresh);
    fail("dup", errno);
    return false;
  }
  ::close(fd_);
  fd_ = fresh;
  size_ = 0;
  bool queued = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (handed_count_ < handed_.size()) {
      handed_[handed_count_++] = for_sync;
      sync_dir_ = true;
      queued = true;
    }
  }
  if (!queued) {  // the disk syncs slower than the log rotates: the record is not kept
    ::close(for_sync);
    fail("rotate", EAGAIN);
    return false;
  }
  wake_.notify_one();
  return true;
}

bool AuditLog::append(std::string_view line) noexcept {
  if (state_.load(std::memory_order_acquire) != 0)
    return false;
  if (size_ > 0 && size_ + line.size() > options_.max_bytes && !rotate())
    return false;
  std::size_t done = 0;
  while (done < line.size()) {  // a short write means a full file system (or a limit)
    const ssize_t n = ::write(fd_, line.data() + done, line.size() - done);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0) {
      fail(done > 0 ? "write (the line is cut)" : "write", n < 0 ? errno : ENOSPC);
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  size_ += line.size();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++appended_;
  }
  wake_.notify_one();
  return true;
}

bool AuditLog::flush() noexcept {
  std::unique_lock<std::mutex> lock(mutex_);
  const std::uint64_t target = appended_;
  (void)synced_.wait_for(lock, std::chrono::seconds(5), [&] {
    return synced_upto_ >= target || state_.load(std::memory_order_acquire) != 0;
  });
  return synced_upto_ >= target && state_.load(std::memory_order_acquire) == 0;
}

void AuditLog::sync_loop() noexcept {
  int sync_fd = -1;
  for (;;) {
    std::uint64_t target = 0;
    std::array<int, kHanded> handed{};
    std::size_t count = 0;
    bool dir = false;
    bool stop = false;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || appended_ > synced_upto_ || handed_count_ > 0; });
      target = appended_;
      handed = handed_;
      count = handed_count_;
      handed_count_ = 0;
      dir = sync_dir_;
      sync_dir_ = false;
      stop = stopping_ && appended_ == synced_upto_ && count == 0;
    }
    if (stop)
      break;
    // Rotations (oldest first): the files renamed away get their last lines synced, then the
    // newest is the one written now.
    for (std::size_t i = 0; i < count; ++i) {
      if (sync_fd >= 0) {
        if (::fdatasync(sync_fd) != 0)
          fail("fdatasync", errno);
        ::close(sync_fd);
      }
      sync_fd = handed[i];
    }
    if (sync_fd >= 0 && ::fdatasync(sync_fd) != 0)
      fail("fdatasync", errno);
    if (dir && !sync_directory(options_.path))
      fail("fsync of the directory", errno);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      synced_upto_ = target;
    }
    synced_.notify_all();
  }
  if (sync_fd >= 0)
    ::close(sync_fd);
}

std::string file_sha256(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    return {};
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  if (ctx == nullptr || EVP_DigestInit_ex(ctx, EVP_sha256(), nullptr) != 1) {
    EVP_MD_CTX_free(ctx);
    return {};
  }
  std::vector<char> chunk(1 << 16);
  bool ok = true;
  while (in) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    if (in.gcount() > 0 &&
        EVP_DigestUpdate(ctx, chunk.data(), static_cast<std::size_t>(in.gcount())) != 1)
      ok = false;
  }
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  if (!in.eof() || EVP_DigestFinal_ex(ctx, digest, &len) != 1)
    ok = false;
  EVP_MD_CTX_free(ctx);
  if (!ok)
    return {};
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  for (unsigned int i = 0; i < len; ++i) {
    hex += kHex[digest[i] >> 4];
    hex += kHex[digest[i] & 15];
  }
  return hex;
}

}  // namespace cobot_guard
