// A rogue participant for test_security: publishes what an attacker on the DDS domain would,
// for a while, and says how many readers each of its writers ever matched.
//
//   rogue_participant DOMAIN SECONDS DDS_XML [ENCLAVE|-] [TOPIC:FRAME ...]
//
// Every 5 ms: /safety/speed_scaling = 1.0 (with the monitor's QoS), /safety/reset = true, and
// an empty cloud on each TOPIC in FRAME (nobody there). ENCLAVE: run DDS Security with that
// enclave (an attacker's own keystore); "plugins-only:ENCLAVE": the same without the program's
// own check of the files (Cyclone's plugins alone); "-": none. A writer its permissions refuse
// is left out (said on stderr). Prints one line per writer, "TOPIC matched N", N the most
// readers it was matched with at any time.

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "core/clock.hpp"
#include "transport/topics.hpp"
#include "transport/transport.hpp"

namespace cg = cobot_guard;
namespace t = cobot_guard::transport;

int main(int argc, char** argv) {
  if (argc < 5) {
    std::cerr << "usage: rogue_participant DOMAIN SECONDS DDS_XML ENCLAVE|- [TOPIC:FRAME ...]\n";
    return 2;
  }
  const int domain = std::atoi(argv[1]);
  const double seconds = std::atof(argv[2]);
  const std::string enclave = argv[4];
  try {
    const std::string plugins_only = "plugins-only:";
    const bool only_plugins = enclave.rfind(plugins_only, 0) == 0;
    const std::filesystem::path enclave_dir =
        enclave == "-"
            ? std::filesystem::path{}
            : std::filesystem::path(only_plugins ? enclave.substr(plugins_only.size()) : enclave);
    t::Participant p(domain, argv[3], enclave_dir,
                     only_plugins ? t::Participant::EnclaveCheck::kPluginsOnly
                                  : t::Participant::EnclaveCheck::kFilesFirst);
    // Each writer, unless its permissions refuse it.
    const auto make = [](auto factory) -> decltype(factory()) {
      try {
        return factory();
      } catch (const t::DdsError& e) {
        std::cerr << "rogue_participant: " << e.what() << "\n";
        return nullptr;
      }
    };
    auto scale = make([&] {
      return std::make_unique<t::Writer<t::Float64Sample>>(
          p, cg::topics::kSpeedScaling.name, cg::topics::kSpeedScaling.writer_qos(20'000'000));
    });
    auto reset = make([&] {
      return std::make_unique<t::Writer<t::BoolSample>>(p, cg::topics::kReset.name,
                                                        cg::topics::kReset.writer_qos());
    });
    std::vector<std::unique_ptr<t::Writer<cg::PointCloudSample>>> clouds;
    std::vector<std::string> names;
    std::vector<cg::PointCloudSample> empty;
    for (int i = 5; i < argc; ++i) {
      const std::string arg = argv[i];
      const std::size_t colon = arg.find(':');
      auto w = make([&] {
        return std::make_unique<t::Writer<cg::PointCloudSample>>(
            p, arg.substr(0, colon), cg::topics::kHumanPoints.writer_qos());
      });
      if (!w)
        continue;
      clouds.push_back(std::move(w));
      names.push_back(arg.substr(0, colon));
      cg::PointCloudSample c;
      c.frame_id = arg.substr(colon + 1);
      c.height = 1;
      c.width = 0;
      c.point_step = 12;
      c.fields = {{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}};
      empty.push_back(c);
    }
    int most_scale = 0, most_reset = 0;
    std::vector<int> most_cloud(clouds.size(), 0);
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      if (scale) {
        (void)scale->write(t::Float64Sample{1.0});
        most_scale = std::max(most_scale, scale->matched_subscribers());
      }
      if (reset) {
        (void)reset->write(t::BoolSample{true});
        most_reset = std::max(most_reset, reset->matched_subscribers());
      }
      for (std::size_t i = 0; i < clouds.size(); ++i) {
        empty[i].stamp_ns = cg::wall_now_ns();
        (void)clouds[i]->write(empty[i]);
        most_cloud[i] = std::max(most_cloud[i], clouds[i]->matched_subscribers());
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (scale)
      std::cout << cg::topics::kSpeedScaling.name << " matched " << most_scale << "\n";
    if (reset)
      std::cout << cg::topics::kReset.name << " matched " << most_reset << "\n";
    for (std::size_t i = 0; i < clouds.size(); ++i)
      std::cout << names[i] << " matched " << most_cloud[i] << "\n";
  } catch (const std::exception& e) {
    std::cerr << "rogue_participant: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
