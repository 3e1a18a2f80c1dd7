// `reset`: asks the monitor to clear a latched fault stop.

#include <spdlog/spdlog.h>

#include <pwd.h>
#include <unistd.h>

#include <thread>

#include "app/cli.hpp"
#include "core/clock.hpp"
#include "transport/topics.hpp"
#include "transport/transport.hpp"

namespace cobot_guard::app {

namespace cg = cobot_guard;

int cmd_reset(const DdsOptions& o, double timeout_s) {
  std::optional<cg::CellConfig> cell;
  if (!o.cell_file.empty())
    cell = cg::load_cell(o.cell_file);
  const DdsSetup dds = resolve_dds(o, cell ? &*cell : nullptr);
  cg::transport::Participant p(dds.domain, dds.xml, enclave_for(dds, o, "operator"));
  // Who resets, for the monitor's audit log: the writer's USER_DATA.
  cg::transport::Qos qos = cg::topics::kReset.writer_qos();
  char host[256] = "?";
  (void)gethostname(host, sizeof host - 1);
  const passwd* user = getpwuid(geteuid());
  qos.user_data = std::string("cobot-guard reset: ") + (user != nullptr ? user->pw_name : "?") +
                  "@" + host + " pid " + std::to_string(getpid());
  cg::transport::Writer<cg::transport::BoolSample> writer(p, cg::topics::kReset.name, qos);
  // Only to a monitor that is up and publishing (its status seen here): a monitor ignores
  // resets from before its first status, so that a reset typed while it was down does not
  // release the one that starts next without its state seen.
  cg::transport::Reader<cg::SafetyStatusSample> status(p, cg::topics::kStatus.name,
                                                       cg::topics::kStatus.reader_qos());
  cg::SafetyStatusSample seen;
  const std::int64_t start = cg::steady_now_ns();
  while (writer.matched_subscribers() == 0 || status.take_latest(seen) == 0) {
    if (cg::steady_now_ns() - start > cg::seconds_to_ns(timeout_s)) {
      spdlog::error(
          "reset: no monitor subscribed to /safety/reset and publishing its status "
          "within {} s",
          timeout_s);
      return kExitRuntime;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!writer.write(cg::transport::BoolSample{true})) {
    spdlog::error("reset: the write was refused");
    return kExitRuntime;
  }
  // Reliable delivery: the sample must be acknowledged before the writer goes.
  if (!writer.wait_for_acks(cg::seconds_to_ns(timeout_s))) {
    spdlog::error("reset: the monitor did not acknowledge within {} s", timeout_s);
    return kExitRuntime;
  }
  // Stay until the monitor has evaluated it (a status after the ack, within a heartbeat or so),
  // so that its audit log can still name this writer.
  const std::int64_t acked = cg::steady_now_ns();
  while (status.take_latest(seen) == 0 && cg::steady_now_ns() - acked < 1'000'000'000)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  spdlog::info("reset: sent; a latched fault clears only if the inputs are valid again");
  if (cell && cell->perception.unseen_reset_confirms_clear)
    spdlog::warn(
        "reset: cell '{}' takes a reset while the robot is held, every input valid and "
        "nobody in view as the all-clear of unseen space (the status says whether it "
        "did): send it only from outside the cell, seeing all of it",
        cell->name);
  return 0;
}

}  // namespace cobot_guard::app
