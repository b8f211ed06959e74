// sixdof-ctl: the supervising computer's side, as a person uses it, on a SocketCAN interface.
//   sixdof-ctl --can vcan0 status | arm | disarm | reset | estop | stop | mode mpc|pi
//   sixdof-ctl --can vcan0 move X,Y,Z,ROLL,PITCH,YAW [--absolute] [--profile trapezoid|scurve] [--speed 0..1]
//   sixdof-ctl --can vcan0 check X,Y,Z,ROLL,PITCH,YAW [--absolute] [--profile trapezoid|scurve] [--speed 0..1]
//   sixdof-ctl --can vcan0 stream FILE.csv | watch [--duration S] | record FILE.csv [--duration S]
//   sixdof-ctl --can vcan0 pivot [X,Y,Z] | work [X,Y,Z,ROLL,PITCH,YAW] | tool [X,Y,Z,ROLL,PITCH,YAW]
//   sixdof-ctl --can vcan0 limits [AXIS LOWER UPPER] | legs | drives
//   sixdof-ctl --can vcan0 jog [--frame work|tool] [--speed 0.05..1] [--script FILE]
// mm and degrees on the command line and in files. It sends the supervisor heartbeat for as long as it
// runs. Exit codes (tools/ctl/client.hpp): 0 done, 1 refused, 2 bad usage, 3 fault, 4 timeout or no
// controller.
#include <termios.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cctype>
#include <cerrno>
#include <cmath>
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

constexpr double kPi = 3.14159265358979323846;

/// A number as a person types it: all of `text`, finite.
double parse_number(const std::string& text, const char* what) {
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v))
    throw CLI::ValidationError(what, "\"" + text + "\" is not a number");
  return v;
}

/// `count` comma-separated values x,y,z[,roll,pitch,yaw] in mm and degrees, in m and rad.
Vector6<double> parse_pose(const std::string& text, int count = 6) {
  const char* expected = count == 6 ? "six values x,y,z,roll,pitch,yaw expected" : "three values x,y,z expected";
  std::istringstream in(text);
  Vector6<double> p = Vector6<double>::Zero();
  for (int i = 0; i < count; ++i) {
    std::string cell;
    if (!std::getline(in, cell, ',')) throw CLI::ValidationError("pose", expected);
    p[i] = parse_number(cell, "pose") * (i < 3 ? 1e-3 : kPi / 180.0);
  }
  std::string extra;
  if (std::getline(in, extra, ',')) throw CLI::ValidationError("pose", expected);
  return p;
}

/// The terminal in raw mode while a jog runs (no line buffering, no echo, Ctrl-C a key: quit), restored
/// when it ends however it ends (quit, SIGINT or SIGTERM through the loop, an error thrown).
class RawTerminal {
 public:
  bool open() {
    if (tcgetattr(STDIN_FILENO, &saved_) != 0) return false;
    termios raw = saved_;
    raw.c_lflag &= ~tcflag_t(ICANON | ECHO | ISIG | IEXTEN);
    raw.c_iflag &= ~tcflag_t(IXON | ICRNL);
    raw.c_cc[VMIN] = 0;  // read() returns at once, with what has come
    raw.c_cc[VTIME] = 0;
    active_ = tcsetattr(STDIN_FILENO, TCSANOW, &raw) == 0;
    return active_;
  }
  ~RawTerminal() {
    if (active_) tcsetattr(STDIN_FILENO, TCSANOW, &saved_);
  }

 private:
  termios saved_{};
  bool active_ = false;
};

/// The keys typed on the terminal, read without waiting; an escape sequence (an arrow key) is skipped,
/// Esc alone is Esc (quit).
class TerminalKeys final : public KeySource {
 public:
  bool next(double, char* key) override {
    for (;;) {
      if (at_ >= length_) {
        const ssize_t n = read(STDIN_FILENO, buffer_, sizeof buffer_);
        if (n <= 0) return false;
        length_ = size_t(n);
        at_ = 0;
      }
      const char c = buffer_[at_++];
      if (c == '\033' && at_ < length_ && (buffer_[at_] == '[' || buffer_[at_] == 'O')) {
        ++at_;
        while (at_ < length_ && !std::isalpha(static_cast<unsigned char>(buffer_[at_])) && buffer_[at_] != '~') ++at_;
        if (at_ < length_) ++at_;
        continue;
      }
      *key = c;
      return true;
    }
  }
  bool ended() const override { return false; }

 private:
  char buffer_[64] = {};
  size_t length_ = 0, at_ = 0;
};

int axis_of(const std::string& name) {
  static const char* const names[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
  for (int i = 0; i < 6; ++i) {
    if (name == names[i]) return i;
  }
  throw CLI::ValidationError("limits", "\"" + name + "\" is not an axis (x, y, z, roll, pitch, yaw)");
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
  auto* check = cli.add_subcommand("check", "would this move be accepted, and where would it fail? Nothing moves");
  for (CLI::App* c : {move, check}) {  // the same request: check asks about the move it describes
    c->add_option("pose", pose_text, "x,y,z,roll,pitch,yaw in mm and degrees (negative first value: after --)")
        ->required();
    c->add_flag("--absolute", request.absolute,
                "a pose in the work frame, the base frame unless set (default: an offset from the actual pose)");
    c->add_option("--profile", profile, "trapezoid or scurve")->check(CLI::IsMember({"trapezoid", "scurve"}));
    c->add_option("--speed", request.speed, "fraction of the configured limits, 0.005..1")
        ->check(CLI::Range(0.005, 1.0));
  }
  std::string frame_text;
  auto* pivot = cli.add_subcommand("pivot", "show the pivot (rotations are about it), or set it (mm, platform frame)");
  pivot->add_option("xyz", frame_text, "x,y,z in mm; none: show it");
  auto* work = cli.add_subcommand("work", "show the work frame, or set it (mm, deg, in the base frame)");
  work->add_option("pose", frame_text, "x,y,z,roll,pitch,yaw in mm and degrees; none: show it");
  auto* tool = cli.add_subcommand("tool", "show the tool frame, or set it (mm, deg, in the platform frame)");
  tool->add_option("pose", frame_text, "x,y,z,roll,pitch,yaw in mm and degrees; none: show it");
  auto* limits = cli.add_subcommand("limits", "show the six axes' soft limits, or set one axis's (mm or deg)");
  std::vector<std::string> limit_args;
  limits->add_option("args", limit_args, "AXIS LOWER UPPER: x|y|z|roll|pitch|yaw, mm or deg; none: show all six")
;
  cli.add_subcommand("legs", "the six leg lengths, mm");
  cli.add_subcommand("drives", "the six drives' CiA 402 states");
  auto* jog = cli.add_subcommand("jog", "jog with the keyboard on a terminal (the keys: jog --help)");
  jog->footer(
      "Keys (first minus, second plus):  x a/d   y s/w   z f/r   roll j/l   pitch k/i   yaw u/o\n"
      "A key held down (the terminal repeats it) jogs its axis; 0.6 s without a repeat stops that axis.\n"
      "space stop all   1-9 speed 0.1-0.9, 0 speed 1   t toggle work/tool (stops first)   q or Esc quit\n"
      "--script FILE: lines `T KEY` (seconds from the start; a key, space or quit); it ends at quit, or at\n"
      "its end once nothing jogs.");
  JogOptions jog_options;
  std::string jog_frame = "work", script_path;
  jog->add_option("--frame", jog_frame, "work or tool: the axes the keys jog along")
      ->check(CLI::IsMember({"work", "tool"}));
  jog->add_option("--speed", jog_options.speed, "fraction of the planning velocity limit, 0.05..1 (default 0.2)")
      ->check(CLI::Range(0.05, 1.0));
  jog->add_option("--script", script_path, "key events from a file instead of the terminal: lines `T KEY` (s, a key, "
                                           "space or quit)");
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
    std::vector<JogKey> script;
    Vector6<double> frame_value = Vector6<double>::Zero();
    int limit_axis = -1;
    double limit_lower = 0, limit_upper = 0;
    static RecordFile csv;
    {
      if (move->parsed() || check->parsed()) {
        request.pose = parse_pose(pose_text);
        request.profile = profile == "scurve" ? protocol::MotionProfile::SCurve : protocol::MotionProfile::Trapezoid;
      }
      if (stream->parsed()) {  // a regular file of at most 256 MiB: a pipe or /dev/zero would never end
        std::istringstream in(read_input_file(stream_path, size_t(256) << 20, "a CSV file of set-points"));
        points = read_stream_csv(in, stream_path);
      }
      if (!frame_text.empty()) frame_value = parse_pose(frame_text, pivot->parsed() ? 3 : 6);
      if (limits->parsed() && !limit_args.empty()) {
        if (limit_args.size() != 3)
          throw CLI::ValidationError("limits", "AXIS LOWER UPPER expected (or nothing, to show them)");
        limit_axis = axis_of(limit_args[0]);
        const double scale = limit_axis < 3 ? 1e-3 : kPi / 180.0;
        limit_lower = parse_number(limit_args[1], "limits") * scale;
        limit_upper = parse_number(limit_args[2], "limits") * scale;
      }
      if (jog->parsed()) {
        jog_options.frame = jog_frame == "tool" ? protocol::JogFrame::Tool : protocol::JogFrame::Work;
        if (!script_path.empty()) {
          std::istringstream in(read_input_file(script_path, size_t(16) << 20, "a jog script"));
          script = read_jog_script(in, script_path);
        } else if (isatty(STDIN_FILENO) == 0) {
          std::cerr << "sixdof-ctl: jog needs a terminal (or --script FILE)\n";
          return exit_code::kUsage;
        }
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
    if (name == "check") return c.check(request);
    if (name == "pivot" || name == "work" || name == "tool") {
      const protocol::FrameId id = name == "pivot" ? protocol::FrameId::Pivot
                                   : name == "work" ? protocol::FrameId::Work
                                                    : protocol::FrameId::Tool;
      return c.frame(id, frame_text.empty() ? nullptr : &frame_value);
    }
    if (name == "limits") return c.limits(limit_axis, limit_lower, limit_upper);
    if (name == "legs") return c.legs();
    if (name == "drives") return c.drives();
    if (name == "jog") {
      if (!script_path.empty()) {
        ScriptKeys keys(script);
        return c.jog(jog_options, keys);
      }
      RawTerminal raw;  // restored when this scope ends, however it ends
      if (!raw.open()) {
        std::cerr << "sixdof-ctl: jog: the terminal cannot be put in raw mode: " << std::strerror(errno) << "\n";
        return exit_code::kUsage;
      }
      TerminalKeys keys;
      return c.jog(jog_options, keys);
    }
    if (name == "stream") return c.stream(points);
    if (name == "watch") return c.watch(nullptr, duration);
    if (name == "record") return c.watch(&csv, duration);
    return exit_code::kUsage;
  });
}
