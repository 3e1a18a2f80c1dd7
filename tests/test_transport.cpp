// IDL round trip through real Cyclone DDS: two participants, every supported type, and a
// 1 MB PointCloud2. Domain 41 (tests run in parallel; each file has its own domain).

#include <gtest/gtest.h>

#include <numeric>

#include "support/test_support.hpp"
#include "transport/transport.hpp"

namespace cg = cobot_guard;
namespace t = cobot_guard::transport;
using namespace std::chrono_literals;

namespace {

constexpr int kDomain = 41;

std::filesystem::path dds_xml() {
  return cg::test::source_path("config/cyclonedds.xml");
}

/// Publishes `sample` until the reader has taken one (best effort may drop the first), then
/// returns what arrived.
template <class T>
T round_trip(const std::string& topic, const T& sample, const t::Qos& wq, const t::Qos& rq) {
  t::Participant a(kDomain, dds_xml());
  t::Participant b(kDomain, dds_xml());
  t::Writer<T> writer(a, topic, wq);
  t::Reader<T> reader(b, topic, rq);
  EXPECT_TRUE(cg::test::wait_for([&] { return writer.matched_subscribers() > 0; }, 10s))
      << "no match on " << topic;
  T out{};
  const bool got = cg::test::wait_for(
      [&] {
        EXPECT_TRUE(writer.write(sample));
        return cg::test::wait_for([&] { return reader.take_latest(out) > 0; }, 100ms);
      },
      10s);
  EXPECT_TRUE(got) << "nothing arrived on " << topic;
  return out;
}

}  // namespace

TEST(WireNames, FollowRos2) {
  EXPECT_EQ(t::wire_topic_name("/joint_states"), "rt/joint_states");
  EXPECT_EQ(t::wire_topic_name("/safety/speed_scaling"), "rt/safety/speed_scaling");
  EXPECT_THROW((void)t::wire_topic_name("joint_states"), std::invalid_argument);
  EXPECT_THROW((void)t::wire_topic_name("/"), std::invalid_argument);
}

// What a ROS 2 node (rmw_cyclonedds) expects on the wire for each topic.
TEST(WireNames, TopicsAndTypesAreThoseOfRos2) {
  t::Participant p(kDomain, dds_xml());
  const t::Qos q = t::qos::command_input();
  const auto expect = [](const auto& endpoint, const char* topic, const char* type) {
    EXPECT_EQ(endpoint.wire_topic(), topic);
    EXPECT_EQ(endpoint.wire_type(), type);
  };
  expect(t::Reader<cg::JointStateSample>(p, "/joint_states", q), "rt/joint_states",
         "sensor_msgs::msg::dds_::JointState_");
  expect(t::Reader<cg::PointCloudSample>(p, "/human/points", q), "rt/human/points",
         "sensor_msgs::msg::dds_::PointCloud2_");
  expect(t::Reader<cg::WrenchSample>(p, "/ft_sensor/wrench", q), "rt/ft_sensor/wrench",
         "geometry_msgs::msg::dds_::WrenchStamped_");
  expect(t::Reader<t::BoolSample>(p, "/hand_guiding/enable", q), "rt/hand_guiding/enable",
         "std_msgs::msg::dds_::Bool_");
  expect(t::Reader<t::ClockSample>(p, "/clock", q), "rt/clock", "rosgraph_msgs::msg::dds_::Clock_");
  expect(t::Writer<t::Float64Sample>(p, "/safety/speed_scaling", q), "rt/safety/speed_scaling",
         "std_msgs::msg::dds_::Float64_");
  expect(t::Writer<cg::SafetyStatusSample>(p, "/safety/status", q), "rt/safety/status",
         "cobot_guard::msg::dds_::SafetyStatus_");
  expect(t::Writer<t::Float64ArraySample>(p, "/hand_guiding/joint_velocity_cmd", q),
         "rt/hand_guiding/joint_velocity_cmd", "std_msgs::msg::dds_::Float64MultiArray_");
}

TEST(RoundTrip, JointState) {
  cg::JointStateSample s;
  s.stamp_ns = 1'700'000'000'123'456'789;
  s.name_count = s.position_count = s.velocity_count = s.effort_count = 7;
  for (std::size_t i = 0; i < 7; ++i) {
    s.name[i] = "panda_joint" + std::to_string(i + 1);
    s.position[i] = 0.1 * static_cast<double>(i) - 0.3;
    s.velocity[i] = -0.01 * static_cast<double>(i);
    s.effort[i] = 1.5 * static_cast<double>(i);
  }
  const auto r = round_trip("/joint_states", s, t::qos::command_input(), t::qos::sensor_input());
  EXPECT_EQ(r.stamp_ns, s.stamp_ns);
  ASSERT_EQ(r.name_count, 7u);
  ASSERT_EQ(r.position_count, 7u);
  ASSERT_EQ(r.effort_count, 7u);
  for (std::size_t i = 0; i < 7; ++i) {
    EXPECT_EQ(r.name[i], s.name[i]);
    EXPECT_EQ(r.position[i], s.position[i]);
    EXPECT_EQ(r.velocity[i], s.velocity[i]);
    EXPECT_EQ(r.effort[i], s.effort[i]);
  }
}

TEST(RoundTrip, NegativeStampKeepsRosTimeNormalization) {
  // builtin_interfaces/Time keeps nanosec in [0, 1e9): -1.5 s is {sec -2, nanosec 5e8}.
  cg::JointStateSample s;
  s.stamp_ns = -1'500'000'000;
  const auto r = round_trip("/joint_states", s, t::qos::command_input(), t::qos::command_input());
  EXPECT_EQ(r.stamp_ns, s.stamp_ns);
  EXPECT_EQ(r.position_count, 0u);
}

TEST(RoundTrip, OneMegabytePointCloud) {
  cg::PointCloudSample s;
  s.stamp_ns = 42;
  s.frame_id = "overhead";
  s.width = 256;
  s.height = 256;
  s.point_step = 16;
  s.row_step = s.width * s.point_step;
  s.fields = {{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}, {"label", 12, 2, 1}};
  s.data.resize(std::size_t{s.row_step} * s.height);  // 1 MiB
  for (std::size_t i = 0; i < s.data.size(); ++i) {
    s.data[i] = static_cast<std::uint8_t>((i * 2654435761u) >> 13);
  }
  s.is_dense = true;
  const auto r = round_trip("/human/points", s, t::qos::command_input(), t::qos::command_input());
  EXPECT_EQ(r.frame_id, "overhead");
  EXPECT_EQ(r.width, 256u);
  EXPECT_EQ(r.height, 256u);
  EXPECT_EQ(r.row_step, 4096u);
  ASSERT_EQ(r.fields.size(), 4u);
  EXPECT_EQ(r.fields[3].name, "label");
  EXPECT_EQ(r.fields[3].offset, 12u);
  EXPECT_EQ(r.fields[3].datatype, 2);
  EXPECT_TRUE(r.is_dense);
  ASSERT_EQ(r.data.size(), std::size_t{1} << 20);
  EXPECT_TRUE(r.data == s.data);
}

TEST(RoundTrip, SafetyStatus) {
  cg::SafetyStatusSample s;
  s.stamp_ns = 123'456'789'012;
  s.mode = cg::Mode::kReduced;
  s.speed_scaling = 0.375;
  s.min_distance_m = 0.91;
  s.protective_distance_m = 0.62;
  s.closest_point_robot_m = {0.1, 0.2, 0.3};
  s.closest_point_human_m = {1.1, -0.2, 0.9};
  s.limiting_link = "forearm";
  s.limiting_rule = "ssm";
  s.body_region_id = 10;
  s.human_speed_m_per_s = 1.6;
  s.robot_speed_m_per_s = 0.25;
  s.v_rel_max_m_per_s = 1.35;
  s.effective_mass_kg = 12.0;
  s.reflected_mass_kg = 3.4;
  s.cycle_latency_s = 0.00042;
  s.inputs_taken = 0x1234'5678'9abcull;
  s.fault_reason = "none";
  const auto r = round_trip("/safety/status", s, t::qos::safety_output(40'000'000, 80'000'000),
                            t::qos::safety_watch(0, 0));
  EXPECT_EQ(r.stamp_ns, s.stamp_ns);
  EXPECT_EQ(r.mode, cg::Mode::kReduced);
  EXPECT_EQ(r.speed_scaling, 0.375);
  EXPECT_EQ(r.min_distance_m, 0.91);
  EXPECT_EQ(r.protective_distance_m, 0.62);
  EXPECT_EQ(r.closest_point_robot_m, s.closest_point_robot_m);
  EXPECT_EQ(r.closest_point_human_m, s.closest_point_human_m);
  EXPECT_EQ(r.limiting_link, "forearm");
  EXPECT_EQ(r.limiting_rule, "ssm");
  EXPECT_EQ(r.body_region_id, 10);
  EXPECT_EQ(r.human_speed_m_per_s, 1.6);
  EXPECT_EQ(r.robot_speed_m_per_s, 0.25);
  EXPECT_EQ(r.v_rel_max_m_per_s, 1.35);
  EXPECT_EQ(r.effective_mass_kg, 12.0);
  EXPECT_EQ(r.reflected_mass_kg, 3.4);
  EXPECT_EQ(r.cycle_latency_s, 0.00042);
  EXPECT_EQ(r.inputs_taken, 0x1234'5678'9abcull);
  EXPECT_EQ(r.fault_reason, "none");
}

TEST(RoundTrip, SmallMessages) {
  EXPECT_EQ(round_trip("/safety/speed_scaling", t::Float64Sample{0.625},
                       t::qos::safety_output(40'000'000, 80'000'000), t::qos::safety_watch(0, 0))
                .data,
            0.625);
  EXPECT_TRUE(round_trip("/hand_guiding/enable", t::BoolSample{true}, t::qos::command_input(),
                         t::qos::command_input())
                  .data);
  EXPECT_EQ(round_trip("/clock", t::ClockSample{987'654'321'000}, t::qos::command_input(),
                       t::qos::sensor_input())
                .clock_ns,
            987'654'321'000);
  const t::Float64ArraySample cmd{{0.1, -0.2, 0.3, 0.0, 0.5, -0.6, 0.7}};
  EXPECT_EQ(round_trip("/hand_guiding/joint_velocity_cmd", cmd, t::qos::command_input(),
                       t::qos::command_input())
                .data,
            cmd.data);
  cg::WrenchSample w;
  w.stamp_ns = 5;
  w.frame_id = "ft_sensor";
  w.force_n = {1.0, -2.0, 30.5};
  w.torque_n_m = {0.1, 0.2, -0.3};
  const auto rw =
      round_trip("/ft_sensor/wrench", w, t::qos::sensor_input(), t::qos::sensor_input());
  EXPECT_EQ(rw.frame_id, "ft_sensor");
  EXPECT_EQ(rw.force_n, w.force_n);
  EXPECT_EQ(rw.torque_n_m, w.torque_n_m);
}

TEST(Liveliness, SubscriberSeesTheMonitorGo) {
  // MANUAL_BY_TOPIC with a 200 ms lease: once the writer stops writing, the subscriber's
  // alive count drops within the lease (plus discovery slack), without waiting for the
  // 10 s participant lease.
  t::Participant a(kDomain, dds_xml());
  t::Participant b(kDomain, dds_xml());
  t::Reader<t::Float64Sample> reader(b, "/safety/speed_scaling",
                                     t::qos::safety_watch(100'000'000, 200'000'000));
  {
    t::Writer<t::Float64Sample> writer(a, "/safety/speed_scaling",
                                       t::qos::safety_output(100'000'000, 200'000'000));
    ASSERT_TRUE(cg::test::wait_for([&] { return writer.matched_subscribers() > 0; }, 10s));
    ASSERT_TRUE(cg::test::wait_for(
        [&] {
          (void)writer.write(t::Float64Sample{1.0});
          return reader.publishers().alive > 0;
        },
        5s));
    // Writer silent (a hung monitor): liveliness is lost although the writer still exists.
    const auto silent_since = std::chrono::steady_clock::now();
    ASSERT_TRUE(cg::test::wait_for([&] { return reader.publishers().alive == 0; }, 8s));
    const auto lost_after = std::chrono::steady_clock::now() - silent_since;
    // The 200 ms lease plus up to 1.8 s for a loaded two-core machine: a lease ten times too
    // long, or the 10 s participant lease, fails it.
    EXPECT_LT(lost_after, 2s);
    EXPECT_GT(reader.publishers().deadline_missed_total, 0u);
  }
}
