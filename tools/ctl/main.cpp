// sixdof-ctl: the supervising computer's side, as a person uses it, on a SocketCAN interface.
//   sixdof-ctl --can vcan0 status | arm | disarm | reset | estop | stop | mode mpc|pi
//   sixdof-ctl --can vcan0 move X,Y,Z,ROLL,PITCH,YAW [--absolute] [--profile trapezoid|scurve] [--speed 0..1]
//   sixdof-ctl --can vcan0 stream FILE.csv | watch [--duration S] | record FILE.csv [--duration S]
// mm and degrees on the command line and in files. It sends the supervisor heartbeat for as long as it
// runs. Exit codes (tools/ctl/client.hpp): 0 done, 1 refused, 2 bad usage, 3 fault, 4 timeout or no
// controller.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstring>
#include <iostream>
#include <sstream>

#include "ports/linux/candump_log.hpp"
#include "ports/linux/line_file.hpp"
#include "ports/linux/monotonic_clock.hpp"
#include "ports/linux/periodic_loop.hpp"
#include "ports/linux/socketcan_bus.hpp"
#include "tools/common/byte_files.hpp"
#include "tools/common/tool_main.hpp"
#include "tools/ctl/client.hpp"

using namespace sixdof;
using namespace sixdof::linux_port;

namespace {

SocketCanBus bus;
PeriodicLoop loop;

/// `record`'s CSV file, in whole lines (ports/linux/line_file.hpp).
struct RecordFile final : RecordSink {
  LineFile file;
  void line(const std::string& text) override { file.append(text.data(), text.size()); }
  void flush() override { file.flush(); }
  bool failed() const override { return file.failed(); }
};

Vector6<double> parse_pose(const std::string& text) {
  std::istringstream in(text);
  Vector6<double> p;
  for (int i = 0; i < 6; ++i) {
    std::string cell;
    size_t used = 0;
    if (!std::getline(in, cell, ',')) throw CLI::ValidationError("pose", "six values x,y,z,roll,pitch,yaw expected");
    try {
      p[i] = std::stod(cell, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != cell.size() || !std::isfinite(p[i]))
      throw CLI::ValidationError("pose", "\"" + cell + "\" is not a number");
    p[i] = i < 3 ? p[i] * 1e-3 : p[i] * 3.14159265358979323846 / 180.0;
  }
  std::string extra;
  if (std::getline(in, extra, ',')) throw CLI::ValidationError("pose", "six values x,y,z,roll,pitch,yaw expected");
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"sixdof-ctl: command the sixdof controller over CAN (mm and degrees)", "sixdof-ctl"};
  cli.require_subcommand(1);
  std::string interface;
  cli.add_option("--can", interface, "SocketCAN interface (vcan0, can0)")->required();
  double timeout_s = 1.0;
  cli.add_option("--timeout", timeout_s, "how long the controller has to answer, s")->check(CLI::Range(0.05, 60.0));
  cli.add_subcommand("status", "state, fault, pose; exit 3 when in Fault or EStop");
  cli.add_subcommand("arm", "arm (moves and streams arm by themselves when disarmed)");
  cli.add_subcommand("disarm", "disarm (at rest)");
  cli.add_subcommand("reset", "fault reset, then wait until the drives are up and homed");
  cli.add_subcommand("estop", "emergency stop: every drive quick stop; only reset leaves it");
  cli.add_subcommand("stop", "controlled stop of the current move or stream");
  auto* mode = cli.add_subcommand("mode", "select the controller");
  std::string law;
  mode->add_option("law", law, "mpc or pi")->required()->check(CLI::IsMember({"mpc", "pi"}));
  auto* move = cli.add_subcommand("move", "move and wait for completion; prints the final pose error");
  std::string pose_text, profile = "trapezoid";
  MoveRequest request;
  move->add_option("pose", pose_text, "x,y,z,roll,pitch,yaw in mm and degrees (negative first value: after --)")
      ->required();
  move->add_flag("--absolute", request.absolute, "a pose in the base frame (default: an offset from the actual pose)");
  move->add_option("--profile", profile, "trapezoid or scurve")->check(CLI::IsMember({"trapezoid", "scurve"}));
  move->add_option("--speed", request.speed, "fraction of the configured limits, 0.005..1")
      ->check(CLI::Range(0.005, 1.0));
  auto* stream = cli.add_subcommand("stream", "stream timed set-points from a CSV file (t,x,y,z,roll,pitch,yaw)");
  std::string stream_path;
  stream->add_option("file", stream_path, "CSV: s, mm, deg")->required();
  auto* watch = cli.add_subcommand("watch", "live telemetry until Ctrl-C");
  auto* record = cli.add_subcommand("record", "telemetry to CSV (tools/plot/plot_tracking.py) until Ctrl-C");
  std::string record_path;
  record->add_option("file", record_path, "CSV to write")->required();
  double duration = 0;
  watch->add_option("--duration", duration, "stop after this many seconds")->check(in_range(0, kMaxDurationS, "s"));
  record->add_option("--duration", duration, "stop after this many seconds")->check(in_range(0, kMaxDurationS, "s"));
  // Anything thrown (a malformed pose, a broken CSV file) is exit 2 (kUsage) with its message.
  return run_tool(cli, argc, argv, [&] {
    std::vector<StreamPoint> points;
    static RecordFile csv;
    {
      if (move->parsed()) {
        request.pose = parse_pose(pose_text);
        request.profile = profile == "scurve" ? protocol::MotionProfile::SCurve : protocol::MotionProfile::Trapezoid;
      }
      if (stream->parsed()) {  // a regular file of at most 256 MiB: a pipe or /dev/zero would never end
        std::istringstream in(read_input_file(stream_path, size_t(256) << 20, "a CSV file of set-points"));
        points = read_stream_csv(in, stream_path);
      }
    }
    if (record->parsed() && !csv.file.open(record_path.c_str())) {
      std::cerr << "sixdof-ctl: " << printable(record_path) << ": cannot be written: " << std::strerror(errno) << "\n";
      return exit_code::kUsage;
    }

    if (!bus.open(interface.c_str())) {
      std::cerr << "sixdof-ctl: " << bus.error() << "\n";
      return exit_code::kTimeout;
    }
    // Every 10 ms: the frames that came (Status every 20 ms at the default rate), the heartbeat, the next
    // command. No wake-up per frame: on a busy bus that would cost more than everything else.
    if (!loop.open(10000, -1)) {
      std::cerr << "sixdof-ctl: " << loop.error() << "\n";
      return exit_code::kTimeout;
    }
    static MonotonicClock clock;
    static Client* client = nullptr;
    Client c(
        bus,
        [](uint64_t* now) {
          PeriodicLoop::Event e;
          while ((e = loop.wait()) != PeriodicLoop::Event::Tick) {
            if (e == PeriodicLoop::Event::Stop || e == PeriodicLoop::Event::Error) return false;
          }
          *now = clock.now_us();
          static uint64_t last_rejoin = 0;
          rejoin_if_down(bus, *now, &last_rejoin);
          client->node().cycle(*now);
          return true;
        },
        std::cout, std::cerr, isatty(STDOUT_FILENO) != 0);
    client = &c;
    c.answer_timeout_us = uint64_t(timeout_s * 1e6);

    const std::string name = cli.get_subcommands().front()->get_name();
    if (name == "status") return c.status();
    if (name == "arm") return c.mode(protocol::ModeCommandCode::Arm);
    if (name == "disarm") return c.mode(protocol::ModeCommandCode::Disarm);
    if (name == "stop") return c.mode(protocol::ModeCommandCode::Stop);
    if (name == "mode")
      return c.mode(law == "mpc" ? protocol::ModeCommandCode::SelectMpc : protocol::ModeCommandCode::SelectPi);
    if (name == "reset") return c.reset();
    if (name == "estop") return c.estop();
    if (name == "move") return c.move(request);
    if (name == "stream") return c.stream(points);
    if (name == "watch") return c.watch(nullptr, duration);
    if (name == "record") return c.watch(&csv, duration);
    return exit_code::kUsage;
  });
}
