// sixdof-host: the firmware App on Linux, on a SocketCAN interface (ports/linux).
//   sixdof-host --can vcan0 [--config PLATFORM.toml] [--gains TABLE.bin] [--rate HZ] [--log FILE.log]
//               [--realtime [--cpu N]] [--duration S] [--stats FILE.json]
// Every period (timerfd): App::poll (every frame received since the last period) then App::tick. SIGINT/SIGTERM (or
// --duration): an E-stop to every drive and a last Status frame, then exit 0. Exit codes: 0 stopped as asked, 1 the
// interface could not be used, 2 bad usage or a file the firmware would refuse (the file, the key and the reason on
// stderr).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <optional>

#include "firmware/app.hpp"
#include "ports/linux/candump_log.hpp"
#include "ports/linux/monotonic_clock.hpp"
#include "ports/linux/periodic_loop.hpp"
#include "ports/linux/socketcan_bus.hpp"
#include "ports/linux/stderr_log.hpp"
#include "tools/common/output_file.hpp"
#include "tools/common/tool_main.hpp"
#include "tools/host/host_image.hpp"

using namespace sixdof;
using namespace sixdof::linux_port;

namespace {

// Static storage: the loop's histograms and the App are large, and nothing here allocates after start.
SocketCanBus bus;
CandumpLog frame_log;
PeriodicLoop loop;
PeriodStats compute;
std::optional<App> app;

void write_stats(const std::string& path, const std::string& interface, uint32_t period_us, uint64_t started,
                 uint64_t ended) {
  const PeriodStats& p = loop.periods();
  const CycleStatistics s = app->stats();
  std::ostringstream j;
  j << "{\"interface\":\"" << interface << "\",\"period_us\":" << period_us << ",\"cycles\":" << p.count()
    << ",\"seconds\":" << double(ended - started) / 1e6
    << ",\"rate_hz\":" << (ended > started ? double(p.count()) / (double(ended - started) / 1e6) : 0.0)
    << ",\"period\":{\"mean_us\":" << p.mean_us() << ",\"p50_us\":" << p.quantile(0.5)
    << ",\"p99_us\":" << p.quantile(0.99) << ",\"max_us\":" << p.max_us() << ",\"min_us\":" << p.min_us()
    << "},\"late_periods\":" << p.count_above(3 * uint64_t(period_us) / 2)  // as the App counts them
    << ",\"missed_periods\":" << loop.overruns() << ",\"app_overruns\":" << s.overruns
    << ",\"compute\":{\"mean_us\":" << compute.mean_us() << ",\"p50_us\":" << compute.quantile(0.5)
    << ",\"p99_us\":" << compute.quantile(0.99) << ",\"max_us\":" << compute.max_us() << "}"
    << ",\"bus_load\":" << s.bus_load << ",\"rx_overruns\":" << bus.status().rx_overruns
    << ",\"frames_sent\":" << bus.counters().sent << ",\"frames_received\":" << bus.counters().received
    << ",\"send_full\":" << bus.counters().full << ",\"state\":\"" << to_string(app->supervisor().state())
    << "\",\"fault_code\":" << int(app->fault_code()) << "}\n";
  if (path == "-") {
    std::cout << j.str();
  } else {
    write_file(path, j.str());  // complete or not at all (output_file.hpp); a failure is exit 2
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"sixdof-host: the sixdof firmware on a Linux SocketCAN interface", "sixdof-host"};
  std::string interface, log_path, stats_path;
  HostImageOptions o;
  bool realtime = false;
  int cpu = -1;
  double duration = 0;
  cli.add_option("--can", interface, "SocketCAN interface (vcan0, can0)")->required();
  cli.add_option("--config", o.config_path, "platform TOML (default: the compiled-in image)");
  cli.add_option("--gains", o.gains_path, "gain table .bin (default: the compiled-in one)");
  cli.add_option("--rate", o.rate_hz, "control rate, Hz (default: the configuration's)")
      ->check(in_range(1, 10000, "Hz"));
  cli.add_option("--log", log_path, "write every frame sent and received, candump -L format");
  cli.add_flag("--realtime", realtime, "SCHED_FIFO, locked memory");
  cli.add_option("--cpu", cpu, "with --realtime: pin to this CPU")->check(CLI::Range(0, 1023));
  cli.add_option("--duration", duration, "stop after this many seconds, as on SIGTERM (0: run until a signal)")
      ->check(in_range(0, kMaxDurationS, "s"));
  cli.add_option("--stats", stats_path, "at exit, write the loop's statistics as JSON (- for stdout)");
  // Anything thrown (a file the firmware would refuse, an output that cannot be written) is exit 2.
  return run_tool(cli, argc, argv, [&] {
    static HostImage image;
    build_host_image(o, &image);
    // The statistics' file is checked now, not after a run of hours: its folder exists and is writable.
    if (!stats_path.empty() && stats_path != "-") OutputFile{stats_path};
    for (const std::string& n : image.notes) std::cerr << "sixdof-host: " << n << "\n";

    if (!bus.open(interface.c_str())) {
      std::cerr << "sixdof-host: " << bus.error() << "\n";
      return 1;
    }
    if (!log_path.empty()) {
      if (!frame_log.open(log_path.c_str(), interface.c_str())) {
        std::cerr << "sixdof-host: " << log_path << ": cannot be written\n";
        return 2;
      }
      bus.set_log(&frame_log);
    }
    const uint32_t period = period_us(image.image.config);
    // The frames are polled once per period, right before the tick (as on the MCU): no wake-up per frame,
    // and an E-stop still reaches every drive within one period.
    if (!loop.open(period, -1)) {
      std::cerr << "sixdof-host: " << loop.error() << "\n";
      return 1;
    }
    if (realtime) {
      char message[256];
      if (!apply_realtime(80, cpu, message, sizeof message))
        std::cerr << "sixdof-host: --realtime: " << message << "; running without it\n";
    }

    static MonotonicClock clock;
    static StderrLog log("sixdof-host");
    app.emplace(bus, image.image, &clock, nullptr, &log);
    const uint64_t started = clock.now_us();
    app->start(started);
    std::cerr << "sixdof-host: running on " << interface << " at " << 1e6 / period << " Hz\n";

    uint64_t last_flush = started;
    for (;;) {
      const PeriodicLoop::Event e = loop.wait();
      if (e == PeriodicLoop::Event::Stop || e == PeriodicLoop::Event::Error) break;
      const uint64_t now = loop.last_tick_us();  // the App measures the same periods as the loop
      app->poll(now);
      app->tick(now);
      compute.add(app->stats().compute_us);  // poll + tick, as the App measured it
      if (now - last_flush >= 1000000) {
        frame_log.flush();
        last_flush = now;
      }
      if (duration > 0 && double(now - started) >= duration * 1e6) break;
    }
    const uint64_t ended = clock.now_us();
    app->shut_down(ended);
    if (loop.stop_signal() != 0) std::cerr << "sixdof-host: signal " << loop.stop_signal() << ": drives stopped\n";
    frame_log.close();
    if (!stats_path.empty()) write_stats(stats_path, interface, period, started, ended);
    if (frame_log.failed()) {
      std::cerr << "sixdof-host: " << printable(log_path) << ": a write to the frame log failed (disk full?)\n";
      return 2;
    }
    return 0;
  });
}
