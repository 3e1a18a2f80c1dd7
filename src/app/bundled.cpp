#include "app/bundled.hpp"

#include <cstdlib>
#include <system_error>

namespace cobot_guard::app {

namespace {

bool holds_bundle(const std::filesystem::path& dir) {
  std::error_code ec;
  return std::filesystem::is_regular_file(dir / "config" / "cyclonedds.xml", ec) &&
         std::filesystem::is_regular_file(dir / "scenarios" / "demo.yaml", ec);
}

}  // namespace

std::filesystem::path bundled_dir() {
  if (const char* env = std::getenv("COBOT_GUARD_DATA_DIR"); env != nullptr && env[0] != '\0')
    return holds_bundle(env) ? std::filesystem::path(env) : std::filesystem::path();
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec)
    return {};
  const std::filesystem::path bin = exe.parent_path();
  const std::filesystem::path installed = bin.parent_path() / "share" / "cobot-guard";
  if (holds_bundle(installed))
    return installed;
  for (std::filesystem::path dir = bin; !dir.empty(); dir = dir.parent_path()) {
    if (holds_bundle(dir))
      return dir;
    if (dir == dir.parent_path())
      break;
  }
  return {};
}

std::filesystem::path bundled_file(std::string_view relative) {
  const std::filesystem::path dir = bundled_dir();
  if (dir.empty())
    return {};
  std::filesystem::path file = dir / relative;
  std::error_code ec;
  return std::filesystem::exists(file, ec) ? file : std::filesystem::path();
}

}  // namespace cobot_guard::app
