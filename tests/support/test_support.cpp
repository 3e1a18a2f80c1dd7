#include "support/test_support.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

extern char** environ;

namespace cobot_guard::test {

std::filesystem::path source_path(const std::string& relative) {
  return std::filesystem::path(COBOT_GUARD_SOURCE_DIR) / relative;
}

std::filesystem::path binary_path() {
  return COBOT_GUARD_BINARY;
}

std::uint32_t test_seed() {
  static const std::uint32_t seed = [] {
    const char* env = std::getenv("COBOT_GUARD_TEST_SEED");
    const std::uint32_t s =
        env != nullptr ? static_cast<std::uint32_t>(std::stoul(env)) : 20261212u;
    std::cout << "[ seed     ] COBOT_GUARD_TEST_SEED=" << s << "\n";
    return s;
  }();
  return seed;
}

bool wait_for(const std::function<bool()>& condition, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (condition())
      return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return condition();
}

namespace {

std::vector<char*> c_argv(const std::vector<std::string>& argv) {
  std::vector<char*> out;
  for (const std::string& a : argv)
    out.push_back(const_cast<char*>(a.c_str()));
  out.push_back(nullptr);
  return out;
}

std::filesystem::path temp_dir() {
  static const std::filesystem::path dir = [] {
    std::filesystem::path d =
        std::filesystem::temp_directory_path() / ("cobot_guard_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

}  // namespace

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const std::filesystem::path p = temp_dir() / name;
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p) << text;
  return p;
}

CommandResult run_command(const std::vector<std::string>& argv) {
  static int counter = 0;
  const std::filesystem::path out = temp_dir() / ("cmd" + std::to_string(counter) + ".out");
  const std::filesystem::path err = temp_dir() / ("cmd" + std::to_string(counter++) + ".err");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  pid_t pid = -1;
  std::vector<char*> args = c_argv(argv);
  CommandResult r;
  if (posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ) != 0) {
    posix_spawn_file_actions_destroy(&actions);
    r.err = "posix_spawn failed for " + argv[0];
    return r;
  }
  posix_spawn_file_actions_destroy(&actions);
  int status = 0;
  waitpid(pid, &status, 0);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

ChildProcess::ChildProcess(const std::vector<std::string>& argv, const std::string& stderr_file) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  if (!stderr_file.empty()) {
    posix_spawn_file_actions_addopen(&actions, 2, stderr_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
  }
  std::vector<char*> args = c_argv(argv);
  pid_t pid = -1;
  if (posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ) == 0)
    pid_ = pid;
  posix_spawn_file_actions_destroy(&actions);
}

bool ChildProcess::running() {
  if (pid_ < 0 || reaped_)
    return false;
  const pid_t r = waitpid(pid_, &status_, WNOHANG);
  if (r == pid_)
    reaped_ = true;
  return !reaped_;
}

int ChildProcess::terminate(std::chrono::milliseconds grace) {
  if (pid_ < 0)
    return -1;
  if (running()) {
    kill(pid_, SIGTERM);
    if (!wait_for([this] { return !running(); }, grace)) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &status_, 0);
      reaped_ = true;
    }
  }
  return WIFEXITED(status_) ? WEXITSTATUS(status_) : 128 + WTERMSIG(status_);
}

void ChildProcess::kill_hard() {
  if (pid_ < 0 || reaped_)
    return;
  kill(pid_, SIGKILL);
  waitpid(pid_, &status_, 0);
  reaped_ = true;
}

ChildProcess::~ChildProcess() {
  terminate();
}

std::filesystem::path edited_cell(const std::string& bundled, const std::string& name,
                                  std::vector<std::pair<std::string, std::string>> edits) {
  std::string text = read_text(source_path("config/cells/" + bundled));
  edits.emplace_back("model: ../robots/ur5e.yaml",
                     "model: " + source_path("config/robots/ur5e.yaml").string());
  edits.emplace_back("model: ../robots/panda.yaml",
                     "model: " + source_path("config/robots/panda.yaml").string());
  edits.emplace_back("config: ../cyclonedds.xml",
                     "config: " + source_path("config/cyclonedds.xml").string());
  for (const auto& [from, to] : edits) {
    const std::size_t at = text.find(from);
    if (at != std::string::npos)
      text.replace(at, from.size(), to);
    else if (from.rfind("model: ../robots/", 0) != 0)
      ADD_FAILURE() << "edited_cell: '" << from << "' is not in " << bundled;
  }
  return write_temp(name + "/cell.yaml", text);
}

std::filesystem::path one_camera_cell(const std::string& bundled, const std::string& name,
                                      std::vector<std::pair<std::string, std::string>> edits) {
  const std::string text = read_text(source_path("config/cells/" + bundled));
  const std::size_t second = text.find("  - name: opposite");
  if (second == std::string::npos) {
    ADD_FAILURE() << "one_camera_cell: " << bundled << " has no second camera 'opposite'";
    return edited_cell(bundled, name, std::move(edits));
  }
  edits.insert(edits.begin(), {text.substr(second, text.find("scene:") - second), ""});
  return edited_cell(bundled, name, std::move(edits));
}

}  // namespace cobot_guard::test
