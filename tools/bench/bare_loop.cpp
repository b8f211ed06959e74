// sixdof-bench-bare-loop: the Linux port's timerfd + epoll loop with nothing in it, the reference the
// host benchmark puts sixdof-host beside (DESIGN §8: sixdof-host's period p99 within 1.2x of this).
//   sixdof-bench-bare-loop --rate HZ --seconds S [--realtime]
// Prints one JSON object: achieved rate, the period's p50/p99/max, the missed periods.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "ports/linux/monotonic_clock.hpp"
#include "ports/linux/periodic_loop.hpp"
#include "tools/common/tool_main.hpp"

using namespace sixdof;
using namespace sixdof::linux_port;

namespace {
PeriodicLoop loop;  // its period histogram is about 80 KB
}

int main(int argc, char** argv) {
  CLI::App cli{"sixdof-bench-bare-loop: an empty timerfd/epoll loop, measured", "sixdof-bench-bare-loop"};
  double rate = 250, seconds = 10;
  bool realtime = false;
  cli.add_option("--rate", rate, "Hz")->check(CLI::Range(1.0, 10000.0));
  cli.add_option("--seconds", seconds, "how long")->check(CLI::Range(0.1, 3600.0));
  cli.add_flag("--realtime", realtime, "SCHED_FIFO 80, locked memory (as sixdof-host --realtime)");
  if (int code = 0; !parse_command_line(cli, argc, argv, &code)) return code;
  const uint32_t period_us = uint32_t(1e6 / rate + 0.5);
  if (!loop.open(period_us, -1)) {
    std::fprintf(stderr, "sixdof-bench-bare-loop: %s\n", loop.error());
    return 1;
  }
  if (realtime) {
    char message[256];
    if (!apply_realtime(80, -1, message, sizeof message))
      std::fprintf(stderr, "sixdof-bench-bare-loop: --realtime: %s; running without it\n", message);
  }
  MonotonicClock clock;
  const uint64_t started = clock.now_us();
  while (loop.wait() == PeriodicLoop::Event::Tick && clock.now_us() - started < uint64_t(seconds * 1e6)) {
  }
  const double elapsed = double(clock.now_us() - started) / 1e6;
  const PeriodStats& p = loop.periods();
  std::printf(
      "{\"period_us\":%u,\"cycles\":%llu,\"rate_hz\":%.3f,\"period\":{\"mean_us\":%.2f,\"p50_us\":%llu,"
      "\"p99_us\":%llu,\"max_us\":%llu,\"min_us\":%llu},\"missed_periods\":%llu}\n",
      period_us, static_cast<unsigned long long>(p.count()), double(p.count()) / elapsed, p.mean_us(),
      static_cast<unsigned long long>(p.quantile(0.5)), static_cast<unsigned long long>(p.quantile(0.99)),
      static_cast<unsigned long long>(p.max_us()), static_cast<unsigned long long>(p.min_us()),
      static_cast<unsigned long long>(loop.overruns()));
  return 0;
}
