// `teach-background`: a sensor's reference background taught from its own frames of the
// static cell (docs/architecture.md, "Reference background"; file format in docs/formats.md).

#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "config/config_error.hpp"
#include "core/clock.hpp"
#include "perception/background.hpp"
#include "transport/topics.hpp"
#include "transport/transport.hpp"

namespace cobot_guard::app {

namespace cg = cobot_guard;

int cmd_teach_background(const DdsOptions& o, const std::string& sensor_name,
                         const std::string& output, int frame_count, double timeout_s) {
  const cg::CellConfig cell = cg::load_cell(o.cell_file);
  std::size_t index = cell.sensors.size();
  std::string names;
  for (std::size_t i = 0; i < cell.sensors.size(); ++i) {
    names += (i ? ", " : "") + cell.sensors[i].name;
    if (cell.sensors[i].name == sensor_name)
      index = i;
  }
  if (index == cell.sensors.size())
    throw CLI::ValidationError("--sensor", "no sensor '" + sensor_name + "' in " + o.cell_file +
                                               " (its sensors: " + names + ")");
  const cg::SensorConfig& sensor = cell.sensors[index];
  if (!sensor.background_check)
    throw CLI::ValidationError("--sensor", "sensor '" + sensor_name +
                                               "' has background: none; give it "
                                               "{tolerance_m, max_mismatch_fraction} first");
  const DdsSetup dds = resolve_dds(o, &cell);
  cg::transport::Participant p(dds.domain, dds.xml, enclave_for(dds, o, "commissioning"));
  cg::transport::Reader<cg::PointCloudSample> reader(p, sensor.topic,
                                                     cg::topics::kHumanPoints.reader_qos());
  cg::transport::Waitset ws(p);
  ws.attach(reader.handle());
  install_signal_handlers();

  // Frames of that sensor, each new (a repeated frame is a frozen camera, not its view).
  std::vector<cg::PointCloudSample> frames;
  cg::PointCloudSample sample;
  const std::int64_t start = cg::steady_now_ns();
  while (static_cast<int>(frames.size()) < frame_count) {
    if (stop_flag().load())
      return kExitRuntime;
    if (cg::steady_now_ns() - start > cg::seconds_to_ns(timeout_s)) {
      spdlog::error("teach-background: {} of {} frames of sensor '{}' on {} within {} s",
                    frames.size(), frame_count, sensor_name, sensor.topic, timeout_s);
      return kExitRuntime;
    }
    (void)ws.wait(50'000'000);
    if (reader.take_latest(sample) == 0)
      continue;
    if (sample.frame_id != sensor.name) {
      spdlog::error("teach-background: a frame on {} has frame_id '{}', not the sensor's '{}'",
                    sensor.topic, sample.frame_id, sensor.name);
      return kExitRuntime;
    }
    if (!frames.empty() && frames.back().data == sample.data) {
      spdlog::error("teach-background: sensor '{}' sent the same frame twice: a frozen camera",
                    sensor_name);
      return kExitRuntime;
    }
    frames.push_back(sample);
  }

  const cg::BackgroundModel computed = cg::sensor_background_of_cell(cell, index);
  const cg::TaughtBackground taught = cg::teach_background(computed, frames);
  if (!taught.ok) {
    spdlog::error("teach-background: sensor '{}': {}", sensor_name, taught.error);
    return kExitRuntime;
  }
  cg::write_background_pcd(output, sensor.width_px, sensor.height_px, taught.range_m,
                           computed.ray_S);
  const std::filesystem::path rel = std::filesystem::relative(
      std::filesystem::absolute(output), std::filesystem::absolute(o.cell_file).parent_path());
  nlohmann::json j = {{"sensor", sensor_name},
                      {"file", output},
                      {"frames", frames.size()},
                      {"pixels", computed.range_m.size()},
                      {"pixels_taught", taught.taught},
                      {"pixels_the_cell_expects", computed.expected},
                      {"nearer_than_the_cell", taught.nearer_than_cell},
                      {"farther_than_the_cell", taught.farther_than_cell}};
  std::cout << j.dump() << "\n";
  std::cerr << "add to sensor '" << sensor_name << "' of " << o.cell_file
            << ":\n  background: {tolerance_m: " << sensor.background_tolerance_m
            << ", max_mismatch_fraction: " << sensor.background_max_mismatch_fraction
            << ", taught: " << rel.string() << "}\n";
  return 0;
}

}  // namespace cobot_guard::app
