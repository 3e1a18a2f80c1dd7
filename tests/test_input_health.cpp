// The input-health law: which inputs forbid motion, and the reason written for each.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "config/config.hpp"
#include "core/clock.hpp"
#include "safety/input_health.hpp"
#include "support/test_support.hpp"

namespace cg = cobot_guard;

namespace {

class InputHealth : public ::testing::Test {
 protected:
  void SetUp() override {
    model = cg::load_robot_model(cg::test::source_path("config/robots/ur5e.yaml"));
    sample.name_count = sample.position_count = sample.velocity_count = model.dof();
    for (std::size_t i = 0; i < model.dof(); ++i) {
      sample.name[i] = model.joints[i].name;
      sample.position[i] = 0.1 * static_cast<double>(i);
      sample.velocity[i] = -0.05 * static_cast<double>(i);
    }
    limits.joint_state_timeout_ns = 20'000'000;
    limits.human_points_timeout_ns = 100'000'000;
    in.now_ns = 10 * cg::kNsPerS;
    in.joint_state_taken_ns = in.now_ns - 5'000'000;
    limits.sensors = {{"overhead", "/human/points"}};
    in.human_points[0].taken_ns = in.now_ns - 50'000'000;
    in.human_points[0].valid = true;
  }

  cg::JointStateCheck validate() {
    return cg::validate_joint_state(model, sample, std::span(q.data(), model.dof()),
                                    std::span(qd.data(), model.dof()));
  }

  std::string reason_for() {
    std::string reason;
    healthy = cg::inputs_healthy(model, limits, in, reason);
    return reason;
  }

  cg::RobotModel model;
  cg::JointStateSample sample;
  std::array<double, cg::kMaxJoints> q{}, qd{};
  cg::InputHealthLimits limits;
  cg::InputHealthInputs in;
  bool healthy = false;
};

}  // namespace

TEST_F(InputHealth, FreshValidInputsAreHealthy) {
  in.joint_state = validate();
  EXPECT_EQ(in.joint_state.fault, cg::JointStateFault::kNone);
  EXPECT_EQ(reason_for(), "");
  EXPECT_TRUE(healthy);
}

TEST_F(InputHealth, NamesInAnyOrderMapToModelOrder) {
  // The UR driver publishes joints in its own order: reverse them.
  cg::JointStateSample reversed = sample;
  for (std::size_t i = 0; i < model.dof(); ++i) {
    const std::size_t j = model.dof() - 1 - i;
    reversed.name[i] = sample.name[j];
    reversed.position[i] = sample.position[j];
    reversed.velocity[i] = sample.velocity[j];
  }
  sample = reversed;
  ASSERT_EQ(validate().fault, cg::JointStateFault::kNone);
  for (std::size_t i = 0; i < model.dof(); ++i) {
    EXPECT_DOUBLE_EQ(q[i], 0.1 * static_cast<double>(i));
    EXPECT_DOUBLE_EQ(qd[i], -0.05 * static_cast<double>(i));
  }
}

TEST_F(InputHealth, EachFaultIsReported) {
  struct Case {
    const char* name;
    std::function<void(cg::JointStateSample&)> mutate;
    cg::JointStateFault fault;
    const char* reason;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Case cases[] = {
      {"too few positions", [](auto& s) { s.position_count = 5; }, cg::JointStateFault::kWrongSize,
       "joint state has the wrong size for the robot model"},
      {"too many names", [](auto& s) { s.name_count = 7; }, cg::JointStateFault::kWrongSize,
       "joint state has the wrong size"},
      {"oversized", [](auto& s) { s.position_count = 40; }, cg::JointStateFault::kWrongSize,
       "wrong size"},
      {"unknown name", [](auto& s) { s.name[2] = "elbow"; }, cg::JointStateFault::kUnknownNames,
       "joint state lacks model joint elbow_joint"},
      {"NaN position", [nan](auto& s) { s.position[3] = nan; }, cg::JointStateFault::kNonFinite,
       "joint state not finite at wrist_1_joint"},
      {"infinite velocity", [](auto& s) { s.velocity[0] = INFINITY; },
       cg::JointStateFault::kNonFinite, "joint state not finite at shoulder_pan_joint"},
      {"beyond the elbow limit", [](auto& s) { s.position[2] = 3.2; },
       cg::JointStateFault::kOutOfLimits, "joint state outside position limits at elbow_joint"},
  };
  for (const Case& c : cases) {
    SetUp();
    c.mutate(sample);
    in.joint_state = validate();
    EXPECT_EQ(in.joint_state.fault, c.fault) << c.name;
    const std::string reason = reason_for();
    EXPECT_FALSE(healthy) << c.name;
    EXPECT_NE(reason.find(c.reason), std::string::npos) << c.name << ": " << reason;
  }
}

TEST_F(InputHealth, VelocitiesMayBeOmittedButNotPartial) {
  sample.velocity_count = 0;
  EXPECT_EQ(validate().fault, cg::JointStateFault::kNone);
  EXPECT_FALSE(validate().has_velocity);
  sample.velocity_count = 3;
  EXPECT_EQ(validate().fault, cg::JointStateFault::kWrongSize);
}

TEST_F(InputHealth, LimitToleranceIsOneMilliradian) {
  sample.position[2] = model.joints[2].position_max + 0.9e-3;
  EXPECT_EQ(validate().fault, cg::JointStateFault::kNone);
  sample.position[2] = model.joints[2].position_max + 1.1e-3;
  EXPECT_EQ(validate().fault, cg::JointStateFault::kOutOfLimits);
}

TEST_F(InputHealth, MissingAndStaleInputs) {
  in.joint_state = validate();
  in.joint_state_taken_ns = cg::kNeverTaken;
  in.human_points[0].taken_ns = cg::kNeverTaken;
  EXPECT_EQ(reason_for(),
            "joint states missing (none received on /joint_states); human data missing (none "
            "received on /human/points)");
  EXPECT_FALSE(healthy);

  SetUp();
  in.joint_state = validate();
  in.joint_state_taken_ns = in.now_ns - 21'000'000;  // 21 ms > 20 ms
  EXPECT_EQ(reason_for(), "joint states stale (21 ms old)");
  in.joint_state_taken_ns = in.now_ns - 20'000'000;  // exactly the timeout: still fresh
  EXPECT_EQ(reason_for(), "");

  in.human_points[0].taken_ns = in.now_ns - 100'000'001;
  EXPECT_EQ(reason_for(), "human data stale (100 ms old)");
  EXPECT_FALSE(healthy);
}

TEST_F(InputHealth, MalformedCloudIsReported) {
  in.joint_state = validate();
  in.human_points[0].valid = false;
  in.human_points[0].error = "data size differs from row_step * height";
  EXPECT_EQ(reason_for(), "human data malformed: data size differs from row_step * height");
  EXPECT_FALSE(healthy);
}

// Issue 14: each sensor has its own freshness and validity; any one of them missing, stale or
// malformed forbids motion, and the reason names it, while the others are fine.
TEST_F(InputHealth, EachSensorIsJudgedOnItsOwn) {
  in.joint_state = validate();
  limits.sensors = {{"overhead", "/cameras/overhead/points"}, {"side", "/cameras/side/points"}};
  in.human_points[1] = in.human_points[0];
  EXPECT_EQ(reason_for(), "");
  EXPECT_TRUE(healthy);
  in.human_points[1].taken_ns = cg::kNeverTaken;
  EXPECT_EQ(reason_for(),
            "sensor 'side': human data missing (none received on /cameras/side/points)");
  EXPECT_FALSE(healthy);
  in.human_points[1].taken_ns = in.now_ns - 100'000'001;  // the other stays fresh
  EXPECT_EQ(reason_for(), "sensor 'side': human data stale (100 ms old)");
  in.human_points[0].valid = false;
  in.human_points[0].error = "frame_id names no sensor of the cell";
  EXPECT_EQ(reason_for(),
            "sensor 'overhead': human data malformed: frame_id names no sensor of the cell; "
            "sensor 'side': human data stale (100 ms old)");
  EXPECT_FALSE(healthy);
}

TEST_F(InputHealth, ACellWithoutSensorsHasNoHumanData) {
  in.joint_state = validate();
  limits.sensors.clear();
  EXPECT_EQ(reason_for(), "human data missing (the cell has no sensor)");
  EXPECT_FALSE(healthy);
}
