// Several hosts (issue 17): the camera and the monitor in separate network namespaces joined by
// a veth link, with a Cyclone configuration for that network (unicast peers, no multicast;
// docs/deployment.md). Root only (ip netns); skipped with that reason otherwise. Domain 49.
//
// Cutting the camera's link stops the robot within the cloud timeout; restoring it does not
// resume motion until a reset (the fault latched).

#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "config/config.hpp"
#include "core/clock.hpp"
#include "support/test_support.hpp"

namespace cg = cobot_guard;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

constexpr int kDomain = 49;
constexpr const char* kIp = "/usr/sbin/ip";
constexpr const char* kCam = "cg_test_cam";
constexpr const char* kMon = "cg_test_mon";

bool ip(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {kIp};
  argv.insert(argv.end(), args.begin(), args.end());
  const auto r = cg::test::run_command(argv);
  EXPECT_EQ(r.exit_code, 0) << "ip " << args.front() << ": " << r.err;
  return r.exit_code == 0;
}

/// Two namespaces, the camera's (10.77.0.1) and the monitor's (10.77.0.2), one veth link.
class TwoHosts : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::getuid() != 0)
      GTEST_SKIP() << "network namespaces (ip netns) need root";
    TearDownNamespaces();
    ASSERT_TRUE(ip({"netns", "add", kCam}) && ip({"netns", "add", kMon}));
    ASSERT_TRUE(ip({"link", "add", "cg_veth_c", "type", "veth", "peer", "name", "cg_veth_m"}));
    ASSERT_TRUE(ip({"link", "set", "cg_veth_c", "netns", kCam}) &&
                ip({"link", "set", "cg_veth_m", "netns", kMon}));
    ASSERT_TRUE(ip({"-n", kCam, "addr", "add", "10.77.0.1/24", "dev", "cg_veth_c"}) &&
                ip({"-n", kMon, "addr", "add", "10.77.0.2/24", "dev", "cg_veth_m"}));
    for (const auto& [ns, dev] : {std::pair{kCam, "cg_veth_c"}, std::pair{kMon, "cg_veth_m"}})
      ASSERT_TRUE(ip({"-n", ns, "link", "set", dev, "up"}) &&
                  ip({"-n", ns, "link", "set", "lo", "up"}));
    xml = cg::test::write_temp("two_hosts.xml", R"(<?xml version="1.0" encoding="UTF-8"?>
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces><NetworkInterface autodetermine="true" /></Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
      <Peers><Peer address="10.77.0.1" /><Peer address="10.77.0.2" /></Peers>
    </Discovery>
    <Internal><SocketReceiveBufferSize min="8MB" /></Internal>
  </Domain>
</CycloneDDS>
)");
    cell = cg::test::edited_cell(
        "single_camera.yaml", "two_hosts",
        {{"joint_state_s: 0.05", "joint_state_s: 0.5"},
         {"background: {tolerance_m: 0.03, max_mismatch_fraction: 0.05}", "background: none"}});
    human_points_s = cg::load_cell(cell).safety.timeouts.human_points_s;
  }
  void TearDown() override {
    children.clear();  // SIGTERM, then SIGKILL
    TearDownNamespaces();
  }
  static void TearDownNamespaces() {
    for (const char* ns : {kCam, kMon})
      (void)cg::test::run_command({kIp, "netns", "del", ns});
  }
  /// `cobot-guard ARGS...` in namespace `ns` on the test's domain and network.
  std::vector<std::string> in(const char* ns, std::vector<std::string> args) const {
    std::vector<std::string> argv = {kIp, "netns", "exec", ns, cg::test::binary_path().string()};
    argv.insert(argv.end(), args.begin(), args.end());
    for (const std::string& a :
         {std::string("--config"), cell.string(), std::string("--domain"), std::to_string(kDomain),
          std::string("--dds-config"), xml.string()})
      argv.push_back(a);
    return argv;
  }
  void start(const char* ns, const std::vector<std::string>& args, const std::string& log) {
    children.push_back(std::make_unique<cg::test::ChildProcess>(
        in(ns, args), (fs::path(::testing::TempDir()) / log).string()));
  }
  /// The statuses `echo` has written so far (one JSON object a line).
  std::vector<nlohmann::json> statuses() const {
    std::vector<nlohmann::json> out;
    std::istringstream lines(cg::test::read_text(status_file));
    std::string line;
    while (std::getline(lines, line)) {
      const auto j = nlohmann::json::parse(line, nullptr, false);
      if (j.is_object() && j.contains("mode"))
        out.push_back(j);
    }
    return out;
  }
  /// The first status after index `from` that satisfies `match`, within `timeout`.
  std::optional<std::pair<std::size_t, nlohmann::json>> wait_status(
      std::size_t from, const std::function<bool(const nlohmann::json&)>& match,
      std::chrono::milliseconds timeout) const {
    std::optional<std::pair<std::size_t, nlohmann::json>> found;
    cg::test::wait_for(
        [&] {
          const auto all = statuses();
          for (std::size_t i = from; i < all.size() && !found; ++i)
            if (match(all[i]))
              found = std::make_pair(i, all[i]);
          return found.has_value();
        },
        timeout);
    return found;
  }

  fs::path xml, cell, status_file;
  double human_points_s = 0.0;
  std::vector<std::unique_ptr<cg::test::ChildProcess>> children;
};

}  // namespace

TEST_F(TwoHosts, CuttingTheCamerasLinkStopsTheRobotWithinTheCloudTimeoutAndItStaysLatched) {
  start(kMon, {"serve", "--no-audit-log"}, "netns_serve.log");
  start(kMon, {"feed", "--duration", "600"}, "netns_joints.log");
  start(kCam, {"feed", "--walk", "--no-joints", "--duration", "600"}, "netns_camera.log");
  status_file = fs::path(::testing::TempDir()) / "netns_status.jsonl";
  fs::remove(status_file);  // not an earlier run's statuses
  // echo's stdout to a file: through a shell that then becomes `ip netns exec ...`.
  std::string echo_cmd = "exec";
  for (const std::string& a :
       in(kMon, {"echo", "/safety/status", "--fields", "mode,fault_reason,stamp_ns,speed_scaling"}))
    echo_cmd += " '" + a + "'";
  echo_cmd += " > '" + status_file.string() + "'";
  children.push_back(std::make_unique<cg::test::ChildProcess>(
      std::vector<std::string>{"/bin/sh", "-c", echo_cmd},
      (fs::path(::testing::TempDir()) / "netns_echo.log").string()));

  // Both hosts' inputs arrive: the monitor leaves its start-up fault and the robot moves (the
  // feed's walker starts 2.6 m from the base and takes minutes to come near).
  const auto moving = [](const nlohmann::json& s) {
    return s["mode"] != "fault_stop" && s["speed_scaling"].get<double>() > 0.0;
  };
  const auto up = wait_status(0, moving, 30s);
  ASSERT_TRUE(up) << "the robot never moved; serve: "
                  << cg::test::read_text(fs::path(::testing::TempDir()) / "netns_serve.log");

  // The camera's link goes down.
  const std::int64_t cut_ns = cg::wall_now_ns();
  ASSERT_TRUE(ip({"-n", kCam, "link", "set", "cg_veth_c", "down"}));
  const auto stopped = wait_status(
      up->first,
      [](const nlohmann::json& s) {
        return s["mode"] == "fault_stop" && s["speed_scaling"] == 0.0;
      },
      10s);
  ASSERT_TRUE(stopped);
  const double after_s =
      static_cast<double>(stopped->second["stamp_ns"].get<std::int64_t>() - cut_ns) * 1e-9;
  EXPECT_NE(stopped->second["fault_reason"].get<std::string>().find("human data"),
            std::string::npos)
      << stopped->second.dump();
  // Within the cloud timeout after the last cloud (sent at most a frame before the cut), plus
  // the monitor's heartbeat and a cycle.
  EXPECT_LE(after_s, human_points_s + 0.1) << stopped->second.dump();

  // Restored: the clouds come back, the fault stays latched until a reset.
  ASSERT_TRUE(ip({"-n", kCam, "link", "set", "cg_veth_c", "up"}));
  const auto latched = wait_status(
      stopped->first,
      [](const nlohmann::json& s) {
        return s["fault_reason"] ==
               "fault latched: send a reset (cobot-guard reset) once inputs are valid";
      },
      20s);
  ASSERT_TRUE(latched) << "the clouds never came back";
  std::this_thread::sleep_for(2s);
  const auto all = statuses();
  for (std::size_t i = latched->first; i < all.size(); ++i)
    ASSERT_EQ(all[i]["speed_scaling"], 0.0) << "moved without a reset: " << all[i].dump();
  const auto r = cg::test::run_command(in(kMon, {"reset", "--timeout", "10"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(wait_status(all.size(), moving, 10s)) << "the reset did not clear the fault";
}
