// `cobot-guard serve` as a real process over real DDS: the fail-safe stops.
// Domain 42 (each test file has its own).

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>

#include "config/config.hpp"
#include "support/test_support.hpp"
#include "transport/transport.hpp"

namespace cg = cobot_guard;
namespace t = cobot_guard::transport;
using namespace std::chrono_literals;

namespace {

constexpr int kDomain = 42;
constexpr const char* kNoLaw =
    "no separation-monitoring law in this build: inputs are healthy, robot held at zero";

/// Publishes joint states and clouds from a thread at 200 Hz while told to.
class Feeder {
 public:
  explicit Feeder(const t::Participant& p, const cg::RobotModel& model)
      : joints_(p, "/joint_states", t::qos::command_input()),
        points_(p, "/human/points", t::qos::command_input()) {
    sample_.name_count = sample_.position_count = sample_.velocity_count = model.dof();
    for (std::size_t i = 0; i < model.dof(); ++i) {
      sample_.name[i] = model.joints[i].name;
      sample_.position[i] = 0.1;
    }
    cloud_.width = 10;
    cloud_.height = 1;
    cloud_.point_step = 12;
    cloud_.row_step = 120;
    cloud_.fields = {{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}};
    cloud_.data.assign(120, 0);
    thread_ = std::thread([this] { loop(); });
  }
  ~Feeder() {
    quit_ = true;
    thread_.join();
  }
  std::atomic<bool> send_joints{false};
  std::atomic<bool> send_points{false};
  /// Replaces the joint-state sample sent from now on.
  void set(const std::function<void(cg::JointStateSample&)>& edit) {
    std::lock_guard<std::mutex> lock(mutex_);
    edit(sample_);
  }
  std::chrono::steady_clock::time_point last_joint_send() {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_joint_send_;
  }

 private:
  void loop() {
    while (!quit_) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (send_joints) {
          (void)joints_.write(sample_);
          last_joint_send_ = std::chrono::steady_clock::now();
        }
        if (send_points)
          (void)points_.write(cloud_);
      }
      std::this_thread::sleep_for(5ms);
    }
  }
  t::Writer<cg::JointStateSample> joints_;
  t::Writer<cg::PointCloudSample> points_;
  cg::JointStateSample sample_;
  cg::PointCloudSample cloud_;
  std::mutex mutex_;
  std::chrono::steady_clock::time_point last_joint_send_{};
  std::atomic<bool> quit_{false};
  std::thread thread_;
};

class Serve : public ::testing::Test {
 protected:
  void SetUp() override {
    cell_file = cg::test::source_path("config/cells/default.yaml");
    model = cg::load_cell(cell_file).robot;
    participant =
        std::make_unique<t::Participant>(kDomain, cg::test::source_path("config/cyclonedds.xml"));
    status = std::make_unique<t::Reader<cg::SafetyStatusSample>>(*participant, "/safety/status",
                                                                 t::qos::safety_watch(0, 0));
    scaling = std::make_unique<t::Reader<t::Float64Sample>>(*participant, "/safety/speed_scaling",
                                                            t::qos::safety_watch(0, 0));
    feeder = std::make_unique<Feeder>(*participant, model);
    service = std::make_unique<cg::test::ChildProcess>(
        std::vector<std::string>{cg::test::binary_path().string(), "serve", "--config",
                                 cell_file.string(), "--domain", std::to_string(kDomain)},
        ::testing::TempDir() + "serve.log");
    ASSERT_TRUE(cg::test::wait_for([&] { return status->publishers().matched > 0; }, 15s))
        << "serve never matched; log: " << cg::test::read_text(::testing::TempDir() + "serve.log");
  }
  void TearDown() override {
    feeder.reset();
    if (service) {
      EXPECT_EQ(service->terminate(), 0) << "serve must exit 0 on SIGTERM";
    }
  }

  /// Waits for a status whose reason satisfies `match`; returns it.
  std::optional<cg::SafetyStatusSample> wait_status(
      const std::function<bool(const cg::SafetyStatusSample&)>& match,
      std::chrono::milliseconds timeout = 10s) {
    cg::SafetyStatusSample s;
    std::optional<cg::SafetyStatusSample> found;
    cg::test::wait_for(
        [&] {
          if (status->take_latest(s) > 0 && match(s))
            found = s;
          return found.has_value();
        },
        timeout);
    if (!found)
      ADD_FAILURE() << "last status seen: mode " << cg::mode_name(s.mode) << ", '" << s.fault_reason
                    << "'";
    return found;
  }

  std::filesystem::path cell_file;
  cg::RobotModel model;
  std::unique_ptr<t::Participant> participant;
  std::unique_ptr<t::Reader<cg::SafetyStatusSample>> status;
  std::unique_ptr<t::Reader<t::Float64Sample>> scaling;
  std::unique_ptr<Feeder> feeder;
  std::unique_ptr<cg::test::ChildProcess> service;
};

bool reason_is(const cg::SafetyStatusSample& s, const std::string& r) {
  return s.fault_reason == r;
}

}  // namespace

TEST_F(Serve, NoInputsAtAllStopsWithBothReasons) {
  const auto s = wait_status([](const auto& st) {
    return reason_is(st,
                     "joint states missing (none received on /joint_states); human data missing "
                     "(none received on /human/points)");
  });
  ASSERT_TRUE(s);
  EXPECT_EQ(s->speed_scaling, 0.0);
  EXPECT_EQ(s->mode, cg::Mode::kFaultStop);
  EXPECT_TRUE(std::isnan(s->min_distance_m));
}

TEST_F(Serve, NoHumanDataGivesScaleZero) {
  feeder->send_joints = true;
  const auto s = wait_status([](const auto& st) {
    return reason_is(st, "human data missing (none received on /human/points)");
  });
  ASSERT_TRUE(s);
  EXPECT_EQ(s->speed_scaling, 0.0);
  EXPECT_EQ(s->mode, cg::Mode::kFaultStop);
  EXPECT_EQ(s->limiting_rule, "input_health");
  // The scaling topic says the same, and keeps saying it (heartbeat).
  t::Float64Sample scale{1.0};
  for (int i = 0; i < 3; ++i) {
    scale.data = 1.0;
    ASSERT_TRUE(cg::test::wait_for([&] { return scaling->take_latest(scale) > 0; }, 2s));
    EXPECT_EQ(scale.data, 0.0);
  }
}

TEST_F(Serve, StaleJointStatesGiveScaleZero) {
  feeder->send_joints = true;
  feeder->send_points = true;
  ASSERT_TRUE(wait_status([](const auto& st) { return reason_is(st, kNoLaw); }));
  feeder->send_joints = false;
  const auto stopped = feeder->last_joint_send();
  const auto s = wait_status([](const auto& st) {
    return st.fault_reason.rfind("joint states stale (last received ", 0) == 0;
  });
  ASSERT_TRUE(s);
  const auto detected = std::chrono::steady_clock::now() - stopped;
  EXPECT_EQ(s->speed_scaling, 0.0);
  EXPECT_EQ(s->mode, cg::Mode::kFaultStop);
  // Timeout 20 ms + heartbeat 20 ms + delivery and polling slack.
  EXPECT_LT(detected, 500ms);
}

TEST_F(Serve, StaleHumanDataGivesScaleZero) {
  feeder->send_joints = true;
  feeder->send_points = true;
  ASSERT_TRUE(wait_status([](const auto& st) { return reason_is(st, kNoLaw); }));
  feeder->send_points = false;
  const auto s = wait_status([](const auto& st) {
    return st.fault_reason.rfind("human data stale (last received ", 0) == 0;
  });
  ASSERT_TRUE(s);
  EXPECT_EQ(s->speed_scaling, 0.0);
}

TEST_F(Serve, WrongSizeAndNonFiniteJointStates) {
  feeder->send_points = true;
  feeder->send_joints = true;
  ASSERT_TRUE(wait_status([](const auto& st) { return reason_is(st, kNoLaw); }));
  feeder->set([](auto& js) { js.position_count = 5; });
  auto s = wait_status([](const auto& st) {
    return reason_is(st, "joint state has the wrong size for the robot model");
  });
  ASSERT_TRUE(s);
  EXPECT_EQ(s->speed_scaling, 0.0);
  feeder->set([](auto& js) {
    js.position_count = 6;
    js.position[4] = std::numeric_limits<double>::quiet_NaN();
  });
  s = wait_status(
      [](const auto& st) { return reason_is(st, "joint state not finite at wrist_2_joint"); });
  ASSERT_TRUE(s);
  EXPECT_EQ(s->speed_scaling, 0.0);
}
