// libFuzzer target (issue 17): the robot, cell and scenario YAML loaders on arbitrary files,
// under ASan and UBSan (scripts/fuzz.sh). Input: [0] the kind (mod 3: robot, cell, scenario),
// then the file's bytes. The file is written into a private copy of the repository's config/
// and scenarios/ folders (their files as symbolic links), so that the relative paths of the
// bundled files resolve as they do in the repository. Oracle:
//  - a loader either returns or throws ConfigError (a clear error naming where and what);
//    any other exception escaping it is a finding (abort);
//  - a cell the loader accepts builds the monitor's model (MonitorModel) without throwing: a
//    cell it would refuse must be refused at load, with its file and key.
// Seeds: fuzz/corpus/config (the bundled files, each with its kind byte; scripts/fuzz.sh).

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "config/config.hpp"
#include "config/config_error.hpp"
#include "monitor/monitor.hpp"
#include "scenario/scenario.hpp"

namespace cg = cobot_guard;
namespace fs = std::filesystem;

namespace {

/// A folder holding config/{robots,cells,standards}/ and scenarios/ as links to the
/// repository's files, made once per process.
const fs::path& work() {
  static const fs::path root = [] {
    const fs::path src = COBOT_GUARD_SOURCE_DIR;
    const fs::path w = fs::temp_directory_path() /
                       ("cobot_guard_fuzz_config_" + std::to_string(static_cast<long>(getpid())));
    fs::remove_all(w);
    for (const char* dir :
         {"config", "config/robots", "config/cells", "config/standards", "scenarios"}) {
      fs::create_directories(w / dir);
      for (const fs::directory_entry& e : fs::directory_iterator(src / dir)) {
        if (e.is_regular_file())
          fs::create_symlink(e.path(), w / dir / e.path().filename());
      }
    }
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(fs::temp_directory_path() /
                         ("cobot_guard_fuzz_config_" + std::to_string(static_cast<long>(getpid()))),
                     ec);
    });
    return w;
  }();
  return root;
}

[[noreturn]] void fail(const char* kind, const char* what) {
  std::fprintf(stderr, "fuzz_config: %s: %s\n", kind, what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* d, std::size_t n) {
  if (n < 1)
    return 0;
  static const char* const kDir[] = {"config/robots", "config/cells", "scenarios"};
  static const char* const kKind[] = {"robot", "cell", "scenario"};
  const int kind = d[0] % 3;
  const fs::path file = work() / kDir[kind] / "fuzz_input.yaml";
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(d + 1), static_cast<std::streamsize>(n - 1));
  }
  try {
    if (kind == 0) {
      (void)cg::load_robot_model(file);
    } else if (kind == 1) {
      cg::CellConfig cell = cg::load_cell(file);
      try {
        const cg::MonitorModel model(std::move(cell));
      } catch (const std::exception& e) {
        fail("a cell the loader accepted is refused by the monitor", e.what());
      }
    } else {
      (void)cg::load_scenario(file);
    }
  } catch (const cg::ConfigError&) {
    // refused with a message naming the file: the expected outcome for bad input
  } catch (const std::exception& e) {
    fail(kKind[kind], e.what());
  }
  return 0;
}
