#pragma once
/// A feeder of the monitor's inputs for tests that run `serve` as a process: joint states and
/// one camera's clouds from a thread at 200 Hz (header only: the test support library does not
/// link the transport).

#include <Eigen/Geometry>
#include <atomic>
#include <chrono>
#include <cstring>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include <optional>

#include "config/config.hpp"
#include "core/clock.hpp"
#include "support/test_support.hpp"
#include "transport/topics.hpp"
#include "transport/transport.hpp"

namespace cobot_guard::test {

/// Publishes joint states and clouds from a thread at 200 Hz while told to.
class Feeder {
 public:
  Feeder(const transport::Participant& p, const cobot_guard::CellConfig& cell)
      : joints_(p, cobot_guard::topics::kJointStates.name,
                cobot_guard::topics::kJointStates.writer_qos()),
        points_(p, cobot_guard::topics::kHumanPoints.name,
                cobot_guard::topics::kHumanPoints.writer_qos()),
        X_SW_(cell.sensors.at(0).X_WS.inverse()) {
    const cobot_guard::RobotModel& model = cell.robot;
    sample_.name_count = sample_.position_count = sample_.velocity_count = model.dof();
    for (std::size_t i = 0; i < model.dof(); ++i) {
      sample_.name[i] = model.joints[i].name;
      sample_.position[i] = 0.1;
    }
    cloud_.frame_id = cell.sensors.at(0).name;
    cloud_.height = 1;
    set_person({});
    thread_ = std::thread([this] { loop(); });
  }
  /// The cloud shows these points, given in the cell frame W (empty: nobody); with `labels`
  /// (one per point), the cloud carries a label field.
  void set_person(const std::vector<Eigen::Vector3d>& points_W,
                  const std::vector<std::uint8_t>& labels = {}) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::uint32_t step = labels.empty() ? 12 : 16;
    cloud_.fields = {{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}};
    if (!labels.empty())
      cloud_.fields.push_back({"label", 12, 2, 1});
    cloud_.point_step = step;
    cloud_.width = static_cast<std::uint32_t>(points_W.size());
    cloud_.row_step = cloud_.width * step;
    cloud_.data.assign(cloud_.row_step, 0);
    for (std::size_t i = 0; i < points_W.size(); ++i) {
      const Eigen::Vector3f p_S = (X_SW_ * points_W[i]).cast<float>();
      std::memcpy(cloud_.data.data() + step * i, p_S.data(), 12);
      if (!labels.empty())
        cloud_.data[step * i + 12] = labels.at(i);
    }
  }
  ~Feeder() {
    quit_ = true;
    thread_.join();
  }
  std::atomic<bool> send_joints{false};
  std::atomic<bool> send_points{false};
  /// Replaces the joint-state sample sent from now on.
  void set(const std::function<void(cobot_guard::JointStateSample&)>& edit) {
    std::lock_guard<std::mutex> lock(mutex_);
    edit(sample_);
  }
  /// Breaks the cloud: its data no longer matches row_step * height.
  void truncate_cloud() {
    std::lock_guard<std::mutex> lock(mutex_);
    cloud_.data.push_back(0);
  }
  void set_cloud_frame(const std::string& frame) {
    std::lock_guard<std::mutex> lock(mutex_);
    cloud_.frame_id = frame;
  }

 private:
  void loop() {
    while (!quit_) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (send_joints) {
          sample_.stamp_ns = cobot_guard::wall_now_ns();
          (void)joints_.write(sample_);
        }
        if (send_points) {
          // Like a real sensor, no frame is bit-identical to any of the last few (the monitor
          // treats a repeated frame as a frozen sensor): the first point creeps by 1 um a frame.
          if (cloud_.data.size() >= 4) {
            float x;
            std::memcpy(&x, cloud_.data.data(), 4);
            x += (++frame_ % 2 == 0 ? 1e-6f : 2e-6f);
            std::memcpy(cloud_.data.data(), &x, 4);
          }
          cloud_.stamp_ns = cobot_guard::wall_now_ns();  // its age is read from the stamp too
          (void)points_.write(cloud_);
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  transport::Writer<cobot_guard::JointStateSample> joints_;
  transport::Writer<cobot_guard::PointCloudSample> points_;
  Eigen::Isometry3d X_SW_;
  cobot_guard::JointStateSample sample_;
  cobot_guard::PointCloudSample cloud_;
  std::mutex mutex_;
  std::uint64_t frame_ = 0;
  std::atomic<bool> quit_{false};
  std::thread thread_;
};

/// The newest status from `status` that satisfies `match` within `timeout`; a test failure
/// naming the last status seen otherwise.
inline std::optional<SafetyStatusSample> wait_status(
    transport::Reader<SafetyStatusSample>& status,
    const std::function<bool(const SafetyStatusSample&)>& match,
    std::chrono::milliseconds timeout) {
  SafetyStatusSample s;
  std::optional<SafetyStatusSample> found;
  wait_for(
      [&] {
        if (status.take_latest(s) > 0 && match(s))
          found = s;
        return found.has_value();
      },
      timeout);
  if (!found)
    ADD_FAILURE() << "last status seen: mode " << mode_name(s.mode) << ", '" << s.fault_reason
                  << "'";
  return found;
}

/// The bundled cells' input timeouts widened to 0.5 s and 1 s (edits for edited_cell).
inline std::vector<std::pair<std::string, std::string>> loose_timeouts(
    std::vector<std::pair<std::string, std::string>> more = {}) {
  more.emplace_back("joint_state_s: 0.05", "joint_state_s: 0.5");
  more.emplace_back("human_points_s: 0.15", "human_points_s: 1.0");
  // The feeder sends unorganized clusters, which a reference background cannot check.
  more.emplace_back("background: {tolerance_m: 0.03, max_mismatch_fraction: 0.05}",
                    "background: none");
  return more;
}

}  // namespace cobot_guard::test
