// sixdof-drivesim: six simulated CiA 402 drives and the platform they move (ports/sim: the drive bank,
// the plant) as one process on a SocketCAN interface, for sixdof-host or any CANopen master.
//   sixdof-drivesim --can vcan0 [--config PLATFORM.toml] [--plant PLANT.toml] [--nodes 1-6]
//                   [--fault NODE:KIND[=VALUE]@TIME]... [--log FILE.log] [--duration S] [--realtime]
// The drives answer a burst of frames within 200 µs of its first frame; their timers run every 10 ms;
// the plant advances in real time at every SYNC. The object dictionary is ports/sim/cia402_drive.eds.
// Fault injection: tools/drivesim/fault_schedule.hpp. Exit: 0 on SIGINT/SIGTERM or --duration, 1 the
// interface could not be used, 2 bad usage or a file that cannot be used.
#include <time.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <optional>
#include <random>

#include "firmware/generated/firmware_config.hpp"
#include "ports/linux/candump_log.hpp"
#include "ports/linux/monotonic_clock.hpp"
#include "ports/linux/periodic_loop.hpp"
#include "ports/linux/socketcan_bus.hpp"
#include "ports/sim/drive_bank.hpp"
#include "ports/sim/sim_board.hpp"
#include "tools/common/tool_main.hpp"
#include "tools/configgen/firmware_config_io.hpp"
#include "tools/drivesim/fault_schedule.hpp"
#include "tools/plant/plant_config.hpp"

using namespace sixdof;
using namespace sixdof::linux_port;

namespace {

SocketCanBus bus;
CandumpLog frame_log;
PeriodicLoop loop;
std::optional<sim::DriveBank> bank;
constexpr uint32_t kCoalesceUs = 200;

/// The drives hear SYNC through the bank; this notices the first one (the origin of "sync+T").
class SyncWatch final : public hal::ForwardingCanBus {
 public:
  using ForwardingCanBus::ForwardingCanBus;
  hal::CanResult receive(hal::CanFrame* f) override {
    const hal::CanResult r = inner().receive(f);
    if (r == hal::CanResult::Ok && first_sync_us == 0 && !f->extended && f->id == 0x080 && f->dlc == 0)
      first_sync_us = f->timestamp_us;
    return r;
  }
  uint64_t first_sync_us = 0;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"sixdof-drivesim: six simulated CiA 402 drives and the platform on a SocketCAN interface",
               "sixdof-drivesim"};
  std::string interface, config_path, plant_path, nodes_text = "1-6", log_path;
  std::vector<std::string> fault_texts;
  double duration = 0;
  bool realtime = false;
  cli.add_option("--can", interface, "SocketCAN interface (vcan0, can0)")->required();
  cli.add_option("--config", config_path, "platform TOML: node-ids, scaling, geometry (default: the compiled-in)");
  cli.add_option("--plant", plant_path, "plant TOML (default: ports/sim/plant.toml's values)");
  cli.add_option("--nodes", nodes_text, "node-ids simulated on the bus (the others stay silent), e.g. 1-6, 1-3,5");
  cli.add_option("--fault", fault_texts, "NODE:KIND[=VALUE]@TIME, repeatable (tools/README.md)");
  cli.add_option("--log", log_path, "write every frame sent and received, candump -L format");
  cli.add_option("--duration", duration, "stop after this many seconds (0: run until a signal)")
      ->check(in_range(0, kMaxDurationS, "s"));
  cli.add_flag("--realtime", realtime, "SCHED_FIFO (priority 70, below sixdof-host's 80), locked memory");
  // Anything thrown (a file that cannot be used, a malformed --fault) is exit 2 with its message.
  return run_tool(cli, argc, argv, [&] {
    FirmwareConfig config = generated::default_firmware_config();
    sim::DriveBankParams params;
    std::vector<ScheduledFault> faults;
    std::vector<int> nodes;
    {
      if (!config_path.empty()) config = firmware_config(load_platform_config(config_path));
      params = sim::simulated_platform_params(config);
      for (int i = 1; i < kDrives; ++i) {
        if (config.node_id[i] != config.node_id[0] + i)
          throw std::invalid_argument(config_path +
                                      ": [drives] node_ids: the simulated bank needs consecutive node-ids");
      }
      if (!plant_path.empty()) params.plant = load_plant_params(plant_path);
      params.plant.leg.transport_delay_cycles = 0;  // the drives' SYNC timing is the delay (drive_bank.hpp)
      params.drive.heartbeat_ms = 0;                // the master configures it
      nodes = parse_nodes(nodes_text);
      for (const std::string& t : fault_texts) faults.push_back(parse_fault(t));
      for (const ScheduledFault& f : faults) {
        if (f.node < params.first_node_id || f.node >= params.first_node_id + kDrives)
          throw std::invalid_argument("--fault: node " + std::to_string(f.node) + " is not in the bank");
      }
    }

    if (!bus.open(interface.c_str())) {
      std::cerr << "sixdof-drivesim: " << bus.error() << "\n";
      return 1;
    }
    if (!log_path.empty()) {
      if (!frame_log.open(log_path.c_str(), interface.c_str())) {
        std::cerr << "sixdof-drivesim: " << log_path << ": cannot be written\n";
        return 2;
      }
      bus.set_log(&frame_log);
    }
    // The drives' timers (heartbeat, boot-up, SDO timeout, fault ramp) run every 10 ms (the heartbeats are
    // 50 ms apart); frames wake it, and every wake-up steps the bank.
    if (!loop.open(10000, bus.fd())) {
      std::cerr << "sixdof-drivesim: " << loop.error() << "\n";
      return 1;
    }
    if (realtime) {
      char message[256];
      if (!apply_realtime(70, -1, message, sizeof message))
        std::cerr << "sixdof-drivesim: --realtime: " << message << "; running without it\n";
    }
    static MonotonicClock clock;
    static SyncWatch watch(bus);
    bank.emplace(watch, params);
    Vector6<double> home;
    for (int i = 0; i < 6; ++i) home[i] = double(config.home[i]);
    const uint64_t started = clock.now_us();
    if (bank->reset(sixdof::geometry(config).cast<double>(), home, started) != sim::ResetStatus::Ok) {
      std::cerr << "sixdof-drivesim: the plant refused the configuration's home pose\n";
      return 2;
    }
    for (int i = 0; i < kDrives; ++i) {
      bool on = false;
      for (int n : nodes) on = on || n == params.first_node_id + i;
      bank->drive(i).set_silent(!on);
    }
    std::cerr << "sixdof-drivesim: drives " << int(params.first_node_id) << "-" << params.first_node_id + kDrives - 1
              << " on " << interface << " (simulated: " << nodes_text << ")\n";

    std::mt19937_64 rng(1);
    std::normal_distribution<double> normal;
    double noise[kDrives] = {};
    uint64_t last_flush = started, last_rejoin = 0;
    for (;;) {
      const PeriodicLoop::Event e = loop.wait();
      if (e == PeriodicLoop::Event::Stop || e == PeriodicLoop::Event::Error) break;
      // The master sends its RPDOs and the SYNC as one burst: a short nap lets the burst arrive, so the
      // bank handles it in one wake-up (the SYNC is answered within kCoalesceUs + the handling).
      if (e == PeriodicLoop::Event::Readable) {
        const timespec nap{0, long(kCoalesceUs) * 1000};
        nanosleep(&nap, nullptr);
      }
      const uint64_t now = clock.now_us();
      if (rejoin_if_down(bus, now, &last_rejoin)) {  // the interface was down or gone: the drives hear again
        loop.watch(bus.fd());
        std::cerr << "sixdof-drivesim: " << interface << " is back\n";
      }
      for (ScheduledFault& f : faults) {
        if (f.done || (f.after_first_sync && watch.first_sync_us == 0)) continue;
        const uint64_t origin = f.after_first_sync ? watch.first_sync_us : started;
        if (now < origin + uint64_t(f.at_s * 1e6)) continue;
        f.done = true;
        const int i = f.node - params.first_node_id;
        sim::Cia402Drive& d = bank->drive(i);
        switch (f.kind) {
          case ScheduledFault::Kind::HeartbeatOff:
            d.set_heartbeat_producer(false);
            break;
          case ScheduledFault::Kind::HeartbeatOn:
            d.set_heartbeat_producer(true);
            break;
          case ScheduledFault::Kind::TpdoOff:
            d.drop_tpdo(true);
            break;
          case ScheduledFault::Kind::TpdoOn:
            d.drop_tpdo(false);
            break;
          case ScheduledFault::Kind::Emcy:
            d.inject_fault(uint16_t(f.value));
            break;
          case ScheduledFault::Kind::QuickStop:
            d.local_quick_stop();
            break;
          case ScheduledFault::Kind::Noise:
            noise[i] = f.value;
            break;
          case ScheduledFault::Kind::Silent:
            d.set_silent(true);
            break;
          case ScheduledFault::Kind::Online:
            d.set_silent(false);
            break;
        }
        std::cerr << "sixdof-drivesim: [" << (now - started) / 1000 << " ms] node " << f.node << ": "
                  << to_string(f.kind) << "\n";
      }
      for (int i = 0; i < kDrives; ++i) {
        if (noise[i] > 0) bank->drive(i).set_encoder_error(noise[i] * normal(rng));
      }
      bank->step(now);
      if (now - last_flush >= 1000000) {
        frame_log.flush();
        last_flush = now;
      }
      if (duration > 0 && double(now - started) >= duration * 1e6) break;
    }
    frame_log.close();
    if (frame_log.failed()) {
      std::cerr << "sixdof-drivesim: " << printable(log_path) << ": a write to the frame log failed (disk full?)\n";
      return 2;
    }
    return 0;
  });
}
