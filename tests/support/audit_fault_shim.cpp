// A test-only LD_PRELOAD library that makes the audit log's file misbehave on demand, for
// test_serve's ServeAuditFaults: the file system as a safety record meets it (a slow disk, an
// I/O error), without root or a broken disk. It acts only on descriptors whose path ends with
// $COBOT_SHIM_SUFFIX, and only while the file $COBOT_SHIM_TRIGGER exists:
//   COBOT_SHIM_MODE=slow_write  each write(2) waits $COBOT_SHIM_SLEEP_MS (default 300) first;
//   COBOT_SHIM_MODE=eio_sync    fdatasync(2) fails with EIO.
// Built without sanitizers (it is preloaded into sanitized binaries too).

#include <dlfcn.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <cstdio>

namespace {

bool armed(int fd, const char* mode) {
  const char* want = getenv("COBOT_SHIM_MODE");
  const char* suffix = getenv("COBOT_SHIM_SUFFIX");
  const char* trigger = getenv("COBOT_SHIM_TRIGGER");
  if (want == nullptr || suffix == nullptr || trigger == nullptr || strcmp(want, mode) != 0)
    return false;
  struct stat st;
  if (stat(trigger, &st) != 0)
    return false;
  char link[64], path[4096];
  std::snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
  const ssize_t n = readlink(link, path, sizeof path - 1);
  if (n <= 0)
    return false;
  path[n] = '\0';
  const size_t len = strlen(suffix);
  return static_cast<size_t>(n) >= len && strcmp(path + n - len, suffix) == 0;
}

}  // namespace

extern "C" ssize_t write(int fd, const void* buf, size_t count) {
  using Write = ssize_t (*)(int, const void*, size_t);
  static Write real = reinterpret_cast<Write>(dlsym(RTLD_NEXT, "write"));
  if (armed(fd, "slow_write")) {
    const char* ms_text = getenv("COBOT_SHIM_SLEEP_MS");
    const long ms = ms_text != nullptr ? atol(ms_text) : 300;
    const timespec wait{ms / 1000, (ms % 1000) * 1'000'000};
    nanosleep(&wait, nullptr);
  }
  return real(fd, buf, count);
}

extern "C" int fdatasync(int fd) {
  using Sync = int (*)(int);
  static Sync real = reinterpret_cast<Sync>(dlsym(RTLD_NEXT, "fdatasync"));
  if (armed(fd, "eio_sync")) {
    errno = EIO;
    return -1;
  }
  return real(fd);
}
