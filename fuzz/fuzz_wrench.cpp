// libFuzzer target (issue 17): the wrench check, the tare's plausibility and the wrench
// filter on arbitrary raw samples (any bits: NaN, infinities, huge values), under ASan and UBSan
// (scripts/fuzz.sh), with the bundled hand-guiding cell's parameters. Oracle:
//  - a sample check_wrench accepts is finite and no component exceeds max_force_n or
//    max_torque_n_m (the check bounds the norms);
//  - a sample tare_plausible accepts is finite, and the tare it gives is finite;
//  - process_wrench on accepted samples (after a tare on an accepted one) gives a finite output.
// Input: records of 1 + 6 values: [0] form (bit 0: raw doubles of 8 bytes, else 2 bytes mapped
// to [-300, 300]; bit 1: tare on this sample; bits 2..3: the sensor's tilt, 0 to 135 degrees).

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "config/config.hpp"
#include "fuzz_input.hpp"
#include "guiding/wrench.hpp"
#include "monitor/monitor.hpp"

namespace cg = cobot_guard;

namespace {

const cg::WrenchParams& params() {
  static const cg::WrenchParams p = [] {
    const cg::MonitorModel m(
        cg::load_cell(COBOT_GUARD_SOURCE_DIR "/config/cells/hand_guiding.yaml"));
    return m.guiding.params.wrench;
  }();
  return p;
}

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "fuzz_wrench: %s\n", what);
  std::abort();
}

bool finite(const cg::Wrench& w) {
  return w.force.allFinite() && w.torque.allFinite();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* d, std::size_t n) {
  const cg::WrenchParams& p = params();
  cg::WrenchData data;
  bool tared = false;
  std::size_t at = 0;
  for (int record = 0; record < 64 && at < n; ++record) {
    const std::uint8_t form = d[at++];
    double v[6] = {};
    for (double& x : v) {
      if (!cg::fuzz::take_value(d, n, at, (form & 1) != 0, -300.0, 300.0, x))
        break;
    }
    const cg::Wrench raw{Eigen::Vector3d(v[0], v[1], v[2]), Eigen::Vector3d(v[3], v[4], v[5])};
    Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity();
    X_BS.linear() =
        Eigen::AngleAxisd(0.25 * M_PI * ((form >> 2) & 3), Eigen::Vector3d::UnitX()).matrix();
    X_BS.translation() = Eigen::Vector3d(0.4, 0.0, 0.6);
    const Eigen::Vector3d g_B(0.0, 0.0, -9.81), p_BT(0.4, 0.0, 0.5);

    const cg::WrenchFault fault = cg::check_wrench(p, raw);
    if (fault == cg::WrenchFault::kNone) {
      if (!finite(raw))
        fail("a non-finite wrench passed the check");
      if (raw.force.cwiseAbs().maxCoeff() > p.max_force_n ||
          raw.torque.cwiseAbs().maxCoeff() > p.max_torque_n_m)
        fail("a wrench beyond the plausible bounds passed the check");
    }
    const bool plausible = cg::tare_plausible(p, raw, X_BS, g_B);
    if (plausible && !finite(raw))
      fail("a non-finite wrench is a plausible tare");
    if ((form & 2) != 0 && plausible && fault == cg::WrenchFault::kNone) {
      cg::tare(p, data, raw, X_BS, g_B);
      if (!finite(data.bias_S))
        fail("a plausible tare gave a non-finite bias");
      tared = true;
    }
    if (tared && fault == cg::WrenchFault::kNone) {
      const cg::Vector6d& out = cg::process_wrench(p, data, raw, X_BS, p_BT, g_B);
      if (!out.allFinite())
        fail("the filter gave a non-finite output on an accepted wrench");
    }
  }
  return 0;
}
