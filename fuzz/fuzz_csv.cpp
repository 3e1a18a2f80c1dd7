// libFuzzer target (issue 17): the CSV inputs of identification and calibration on arbitrary
// files (the CSV reader, the columns each command asks for, uniform sampling and the
// Savitzky-Golay derivatives, the measured poses; app/csv_inputs.hpp), under ASan and UBSan
// (scripts/fuzz.sh). The solvers behind them (least squares on the samples) are not parsers
// and are left out: each input would cost them about a second here. Input: [0] which (bit 0:
// calibration, else identification; bit 1: panda, else ur5e; bits 2..3: the half window, 1 to
// 4), then the file's bytes. Oracle: the reader returns or throws ConfigError (a message
// naming the file, line and column); any other exception escaping it is a finding (abort);
// every sample it returns is finite and of the robot's size.
// Seeds: fuzz/corpus/csv.

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "app/csv_inputs.hpp"
#include "config/config.hpp"
#include "config/config_error.hpp"

namespace cg = cobot_guard;
namespace fs = std::filesystem;

namespace {

const fs::path& work() {
  static const fs::path w = [] {
    const fs::path p = fs::temp_directory_path() /
                       ("cobot_guard_fuzz_csv_" + std::to_string(static_cast<long>(getpid())));
    fs::create_directories(p);
    return p;
  }();
  return w;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* d, std::size_t n) {
  if (n < 1)
    return 0;
  const fs::path file = work() / "input.csv";
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(d + 1), static_cast<std::streamsize>(n - 1));
  }
  static const cg::RobotModel ur5e =
      cg::load_robot_model(COBOT_GUARD_SOURCE_DIR "/config/robots/ur5e.yaml");
  static const cg::RobotModel panda =
      cg::load_robot_model(COBOT_GUARD_SOURCE_DIR "/config/robots/panda.yaml");
  const cg::RobotModel& robot = (d[0] & 2) != 0 ? panda : ur5e;
  const auto finding = [](const char* what) {
    std::fprintf(stderr, "fuzz_csv: %s\n", what);
    std::abort();
  };
  try {
    const cg::CsvTable csv = cg::CsvTable::read(file);
    if ((d[0] & 1) != 0) {
      bool orientation = false;
      for (const cg::PoseMeasurement& m : cg::app::pose_measurements(robot, csv, orientation)) {
        if (m.q.size() != robot.dof() || !m.X_BT.matrix().allFinite())
          finding("a pose measurement of the wrong size or not finite");
      }
    } else {
      std::string rates;
      for (const cg::DynamicsSample& s :
           cg::app::identification_samples(robot, csv, 1 + ((d[0] >> 2) & 3), rates)) {
        const auto ok = [&](const std::vector<double>& x) {
          return x.size() == robot.dof() &&
                 std::all_of(x.begin(), x.end(), [](double v) { return std::isfinite(v); });
        };
        if (!ok(s.q) || !ok(s.qd) || !ok(s.qdd) || !ok(s.tau))
          finding("a dynamics sample of the wrong size or not finite");
      }
    }
  } catch (const cg::ConfigError&) {
    // refused with a message naming the file: the expected outcome for bad input
  } catch (const std::exception& e) {
    finding(e.what());
  }
  return 0;
}
