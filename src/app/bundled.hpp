#pragma once
/// Where the command finds its bundled files (config/, scenarios/) without any source-tree path
/// compiled in: $COBOT_GUARD_DATA_DIR if set; else, installed, <prefix>/share/cobot-guard beside
/// <prefix>/bin/cobot-guard; else, run from a build tree inside the repository, the nearest
/// folder above the executable that holds config/cyclonedds.xml and scenarios/demo.yaml.

#include <filesystem>
#include <string_view>

namespace cobot_guard::app {

/// The folder holding config/ and scenarios/, or empty when none is found.
[[nodiscard]] std::filesystem::path bundled_dir();

/// `relative` (e.g. "scenarios/demo.yaml") under bundled_dir(), or empty when it is not there.
[[nodiscard]] std::filesystem::path bundled_file(std::string_view relative);

}  // namespace cobot_guard::app
