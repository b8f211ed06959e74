// sixdof-bench-cycle: the cost of one control cycle of the firmware App on this host, as a whole and
// stage by stage, in nanoseconds and in instructions.
//
//   1. The run: the sim board (ports/sim/sim_board.hpp: the App with its real image on the simulated
//      platform, and the scripted supervising computer with its 50 ms heartbeat), ts = 4 ms. Boot to
//      Idle, arm, moves of all six axes under MPC (back and forth between two poses) for --cycles
//      moving cycles; SelectPi and the same under PI; SelectMpc and a streamed circle for --cycles
//      cycles. App::poll + App::tick of every cycle that begins in Running is timed (steady_clock; the
//      simulated platform and the supervisor's side are outside the timed region).
//   2. The stages, in isolation, called on what the run recorded (leg lengths and velocities, poses,
//      the trajectory and its clock, the drives' frames, and the controller's state each stage starts
//      from: the predicted pose and the kept Newton step, the reference windows, the integral, the held
//      axes): the controller's own stage functions (platform/workspace_controller.hpp: estimate_pose,
//      pose_rates, ReferenceWindows::update or Trajectory::at, mpc_command, PiController::step,
//      leg_velocities), the DriveMaster fed the drives' frames, Telemetry::publish,
//      CommandSession::receive of a command, and the simulated CAN's share (the App's receives and
//      sends on a configured copy of the network). The stages' results are checked against the run.
//      The sum of the stages (telemetry and commands weighted by how often a cycle has them) is set
//      against the whole cycle; the rest is what no stage covers.
//   3. Instructions: when valgrind is installed, the program reruns itself under callgrind
//      (tools/bench/callgrind.hpp) with collection on only around the measured regions.
// A benchmark, not a test: it prints, and exits 0 unless it could not run.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "firmware/canopen.hpp"
#include "firmware/default_image.hpp"
#include "ports/sim/sim_board.hpp"
#include "tools/bench/callgrind.hpp"
#include "tools/bench/figures_json.hpp"
#include "tools/bench/report.hpp"

#ifndef SIXDOF_BUILD_TYPE
#define SIXDOF_BUILD_TYPE "unknown"
#endif
#ifndef SIXDOF_CXX_FLAGS
#define SIXDOF_CXX_FLAGS "unknown"
#endif
#ifndef SIXDOF_BINARY_DIR
#define SIXDOF_BINARY_DIR "unknown"
#endif

namespace sixdof::bench {
namespace {

using hal::CanFrame;
using SteadyClock = std::chrono::steady_clock;

/// The moves: home+A → home−A → home+A …, all six axes (A as in test_app's moving()).
const double kOffsetA[6] = {0.05, -0.04, 0.03, 0.08, -0.06, 0.1};
/// The stream: a 0.5 Hz circle of 20 mm in x-y about home, one set-point per period (as in test_app).
constexpr double kStreamHz = 0.5, kStreamRadius = 0.02;
/// The isolated stages are timed over this many consecutive calls per sample.
constexpr size_t kBatch = 16;

/// The parts, in the order of the table. "cycle" is App::poll + App::tick.
const char* const kParts[] = {"cycle", "fk",     "jacobian", "reference", "mpc", "pi",
                              "legs",  "master", "encode",   "decode",    "bus"};

volatile float g_sink;  // every timed body stores a result here, so that none of it is optimised away

enum class Phase : uint8_t { Mpc, Pi, Stream };
const char* key(Phase p) { return p == Phase::Mpc ? "mpc" : p == Phase::Pi ? "pi" : "stream"; }

struct Options {
  int cycles = 2000;
  int passes = 20;
  std::set<std::string> parts;  ///< empty: all
  bool callgrind_child = false;
  bool no_callgrind = false;
  std::string json_path;  ///< --json: the figures also as JSON
  bool selected(const std::string& p) const { return parts.empty() || parts.count(p) > 0; }
};

/// A bus that forwards to another until it is cut; then it swallows every frame and receives none.
class CuttableBus final : public hal::ForwardingCanBus {
 public:
  using ForwardingCanBus::ForwardingCanBus;
  bool cut = false;
  hal::CanResult send(const CanFrame& f) override { return cut ? hal::CanResult::Ok : inner().send(f); }
  hal::CanResult receive(CanFrame* f) override { return cut ? hal::CanResult::Empty : inner().receive(f); }
  hal::CanBusStatus status() const override { return cut ? hal::CanBusStatus{} : inner().status(); }
};

/// Frames a drive sends (EMCY, TPDOs, SDO responses, heartbeat): what the App's DriveMaster is fed.
bool from_drive(const CanFrame& f, const FirmwareConfig& c) {
  if (f.extended) return false;
  const uint32_t fc = f.id & 0x780, node = f.id & 0x7F;
  bool drive = false;
  for (int i = 0; i < kDrives; ++i) drive = drive || node == c.node_id[i];
  return drive && (fc == canopen::kEmcyBase || fc == canopen::kTpdo1Base || fc == canopen::kTpdo2Base || fc == 0x380 ||
                   fc == 0x480 || fc == canopen::kSdoTxBase || fc == canopen::kHeartbeatBase);
}

/// One control cycle of the run, as the App saw and computed it.
struct Record {
  Phase phase = Phase::Mpc;
  bool measured = false;  ///< began in Running (and streaming, in the stream phase): timed and replayed
  uint64_t now_us = 0;
  int trajectory = -1;            ///< the move's trajectory (index into Scenario::trajectories), -1 while streaming
  float motion_t = 0;             ///< the controller's clock: s since the move began
  Vector6<float> lengths, rates;  ///< from the drives' TPDO1, as the App's master converts them
  // What the App's WorkspaceController started the cycle from and what its stages kept, so that each
  // stage replays exactly what the App computed (Parts::check).
  Vector6<float> guess;                  ///< FK's warm start: the pose predicted one period on
  Vector6<float> last_command;           ///< Vr of the previous cycle (eq. 15)
  Vector6<float> integral;               ///< the offset-free law's z before the cycle
  NewtonStep<float> kept_before;         ///< the FK's kept Newton step (refines the guess)
  NewtonStep<float> kept_after;          ///< the step the pose rates reuse
  ReferenceWindows<float> windows;       ///< the reference windows before the cycle
  std::array<float, kAxes * kMpcMaxReference> window_after{};  ///< axis i's window after, at i·kMpcMaxReference
  uint8_t held = 0;                      ///< axes held still (HoldWindow)
  Vector6<float> pose, pose_rate, reference, axis_velocity, leg_velocity;
  int fk_iterations = 0;
  uint32_t cycle = 0;                         ///< the App's cycle count
  uint32_t frame_begin = 0, frame_count = 0;  ///< the drives' frames of this cycle, in Scenario::frames
  uint32_t app_begin = 0, app_count = 0;      ///< the frames the App sent, in Scenario::app_frames
  int commands = 0;                           ///< protocol frames the App's poll() received
  double ns = 0;                              ///< App::poll + App::tick
};

/// The samples of one part: ns per call, each the mean of a batch of consecutive calls.
struct Measurement {
  std::vector<double> ns;
  size_t calls = 0;
};

struct Stats {
  double mean = NAN, median = NAN, p99 = NAN, max = NAN;
  size_t n = 0;
};

Stats stats_of(std::vector<double> v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / double(v.size());
  s.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  s.p99 = v[size_t(std::ceil(0.99 * double(v.size()))) - 1];
  s.max = v.back();
  return s;
}

double now_ns() { return double(SteadyClock::now().time_since_epoch().count()); }

/// Median cost of one pair of steady_clock readings (subtracted from every timed sample).
double timer_overhead_ns() {
  std::vector<double> d;
  for (int i = 0; i < 20000; ++i) {
    const double a = now_ns();
    const double b = now_ns();
    d.push_back(b - a);
  }
  return stats_of(d).median;
}

// ---- the run ------------------------------------------------------------------------------------

class Scenario final : private sim::SimBoard::Listener {
 public:
  Scenario(const Options& options, bool callgrind) : options_(options), callgrind_(callgrind) {
    if (options_.cycles < 10) throw std::runtime_error("--cycles must be at least 10");
    board_->set_listener(this);
  }

  void run() {
    board_->launch(home());
    if (!run_until([&] { return state() == SupervisorState::Idle; }, 10.0))
      throw std::runtime_error(format("no Idle after 10 s (supervisor %s, reason %s)", to_string(state()),
                                      to_string(app().supervisor().reason())));
    command(board_->supervisor().mode_frame(protocol::ModeCommandCode::Arm));
    if (callgrind_) callgrind_start();

    moves(Phase::Mpc);
    command(board_->supervisor().mode_frame(protocol::ModeCommandCode::SelectPi));
    if (app().controller() != ControllerKind::Pi) throw std::runtime_error("SelectPi did not select PI");
    moves(Phase::Pi);
    command(board_->supervisor().mode_frame(protocol::ModeCommandCode::SelectMpc));
    stream();
    const CycleStatistics st = app().stats();
    if (st.telemetry_errors != 0 || st.rejected != 0)
      throw std::runtime_error(
          format("the App counted %u telemetry errors and %u rejected commands", st.telemetry_errors, st.rejected));
  }

  const AppImage& image() const { return image_; }
  const Geometry<double>& geometry_d() const { return board_->geometry(); }
  const std::vector<Record>& records() const { return records_; }
  const std::vector<CanFrame>& frames() const { return frames_; }
  const std::vector<CanFrame>& app_frames() const { return app_frames_; }
  const std::vector<Trajectory<float>>& trajectories() const { return trajectories_; }
  const App& app() const { return board_->app(); }
  int moves_made(Phase p) const { return moves_made_[int(p)]; }
  float bus_load(Phase p) const { return bus_load_[int(p)]; }
  uint64_t simulated_us() const { return board_->now(); }
  uint64_t cycles_run() const { return cycles_run_; }

 private:
  const Vector6<double>& home() const { return board_->geometry().home; }
  SupervisorState state() const { return app().supervisor().state(); }

  void on_frame(const CanFrame& f) override {
    if (phase_active_) (from_drive(f, image_.config) ? frames_ : app_frames_).push_back(f);
  }
  void on_ack(const protocol::CommandAck& a) override {
    ++acks_;
    if (!a.accepted) refused_ = a;
  }

  template <class M>
  void send(const M& m) {
    if (!board_->supervisor().send(m)) throw std::runtime_error("the supervisor could not send");
    ++pending_commands_;
  }

  /// One control period: the simulated side, poll + tick (timed), then the supervisor's side.
  void cycle() {
    board_->begin_cycle();
    ++cycles_run_;
    const uint64_t t = board_->now();
    const SupervisorState before = state();
    const bool measured =
        phase_active_ && before == SupervisorState::Running && (phase_ == Phase::Stream) == app().streaming();
    Record r;
    const WorkspaceController<float>& wc = app().motion().workspace_controller();
    r.guess = wc.predicted_pose(image_.config.ts);
    r.last_command = wc.last_command();
    r.integral = wc.integral();
    r.kept_before = wc.kept_newton_step();
    r.windows = wc.reference_windows();
    r.commands = pending_commands_;
    r.cycle = app().stats().cycles;
    pending_commands_ = 0;

    const bool collect = callgrind_ && measured && options_.selected("cycle");
    double t0 = 0, t1 = 0;
    if (collect) callgrind_toggle();
    if (!callgrind_) t0 = now_ns();
    board_->run_app();
    if (!callgrind_) t1 = now_ns();
    if (collect) callgrind_toggle();

    if (before == SupervisorState::Idle && state() == SupervisorState::Running && !app().streaming()) {
      trajectories_.push_back(app().trajectory());  // a move began in this poll: its plan and its clock
      motion_start_us_ = t;
      ++moves_made_[int(phase_)];
    }
    r.frame_begin = uint32_t(frames_.size());
    r.app_begin = uint32_t(app_frames_.size());
    board_->end_cycle();  // the supervisor's queue holds every frame of this cycle, the drives' and the App's
    if (board_->supervisor().last_heartbeat_us == t) ++pending_commands_;
    if (refused_.acked_id != 0)
      throw std::runtime_error(
          format("command 0x%03x refused: reason %d", unsigned(refused_.acked_id), int(refused_.reason)));
    if (!phase_active_) return;
    r.frame_count = uint32_t(frames_.size()) - r.frame_begin;
    r.app_count = uint32_t(app_frames_.size()) - r.app_begin;
    r.phase = phase_;
    r.measured = measured;
    r.now_us = t;
    r.ns = t1 - t0;
    r.trajectory = app().streaming() ? -1 : int(trajectories_.size()) - 1;
    r.motion_t = float(uint32_t(t - motion_start_us_)) / 1e6f;  // the controller's clock (Motion::time)
    for (int i = 0; i < kDrives; ++i) {
      r.lengths(i) = app().master().leg_length(i);
      r.rates(i) = app().master().leg_velocity(i);
    }
    const CycleResult<float>& c = app().last_cycle();
    r.pose = c.pose;
    r.pose_rate = c.pose_rate;
    r.reference = c.reference;
    r.axis_velocity = c.axis_velocity;
    r.leg_velocity = c.leg_velocity;
    r.fk_iterations = c.fk_iterations;
    r.held = c.held;
    r.kept_after = wc.kept_newton_step();
    for (int i = 0; i < kAxes; ++i) {
      const float* w = wc.reference_windows().window(i);
      std::copy(w, w + kMpcMaxReference, r.window_after.begin() + ptrdiff_t(i) * kMpcMaxReference);
    }
    records_.push_back(std::move(r));
    if (measured) ++measured_;
  }

  template <class Done>
  bool run_until(Done&& done, double seconds) {
    const uint64_t end = board_->now() + uint64_t(seconds * 1e6);
    while (board_->now() < end) {
      cycle();
      if (done()) return true;
    }
    return false;
  }

  /// Sends a command and waits (0.1 s at most) for its accepted CommandAck.
  void command(const CanFrame& f) {
    const int before = acks_;
    send(f);
    if (!run_until([&] { return acks_ > before; }, 0.1)) throw std::runtime_error("a command was not answered");
  }

  void begin_phase(Phase p) {
    phase_ = p;
    phase_active_ = true;
    measured_ = 0;
  }
  void end_phase() {
    phase_active_ = false;
    // The App's meter: the load of the last whole second (CycleStats' window), which lies in this phase.
    bus_load_[int(phase_)] = app().stats().bus_load;
    if (callgrind_ && options_.selected("cycle"))
      callgrind_dump(format("cycle/%s n=%d t=%d", key(phase_), measured_, measured_));
  }

  /// Moves to home+A, home−A, home+A … until `cycles` moving cycles were measured; then back home.
  void moves(Phase p) {
    begin_phase(p);
    Vector6<double> offset;
    for (int i = 0; i < 6; ++i) offset(i) = kOffsetA[i];
    const uint64_t period = board_->period_us();
    const uint64_t give_up = board_->now() + uint64_t(4 * options_.cycles + 5000) * period;
    while (measured_ < options_.cycles) {
      if (board_->now() > give_up)
        throw std::runtime_error(
            format("%s: moves did not make progress (%d measured, %d moves, supervisor %s, reason %s)", key(p),
                   measured_, moves_made_[int(p)], to_string(state()), to_string(app().supervisor().reason())));
      if (state() == SupervisorState::Idle && pending_commands_ == 0)
        send_move(home() + ((move_id_ % 2) ? Vector6<double>(-offset) : offset));
      cycle();
    }
    end_phase();
    // Back home (not measured), where the next phase starts.
    for (int leg = 0; leg < 2; ++leg) {
      if (!run_until([&] { return state() == SupervisorState::Idle; }, 5.0))
        throw std::runtime_error(format("%s: the last move did not end", key(p)));
      if (leg == 0) {
        send_move(home());
        cycle();
      }
    }
  }

  void send_move(const Vector6<double>& target) {
    ++move_id_;
    send(protocol::MoveTargetPosition{float(target(0)), float(target(1)), float(target(2)), move_id_});
    send(protocol::MoveTargetOrientation{float(target(3)), float(target(4)), float(target(5)), move_id_});
    send(board_->supervisor().execute_frame(move_id_));
  }

  /// A streamed circle, one set-point pair per period, until `cycles` streaming cycles were measured.
  void stream() {
    begin_phase(Phase::Stream);
    const uint64_t give_up = board_->now() + uint64_t(2 * options_.cycles + 500) * board_->period_us();
    for (int k = 1; measured_ < options_.cycles; ++k) {
      if (board_->now() > give_up) throw std::runtime_error("stream: did not make progress");
      const double a = 2 * M_PI * kStreamHz * k * double(image_.config.ts);
      Vector6<float> p = home().cast<float>();
      p(0) = float(home()(0) + kStreamRadius * std::sin(a));
      p(1) = float(home()(1) + kStreamRadius * (1 - std::cos(a)));
      if (!board_->supervisor().stream(p, uint8_t(k))) throw std::runtime_error("the supervisor could not send");
      pending_commands_ += 2;
      cycle();
    }
    end_phase();
    if (!run_until([&] { return state() == SupervisorState::Idle; }, 3.0))
      throw std::runtime_error("stream: no Idle after the stream ended");
  }

  Options options_;
  bool callgrind_;
  float bus_load_[3] = {};  ///< the App's measured bus load at the end of each phase (Phase order)
  AppImage image_ = default_image();
  std::unique_ptr<sim::SimBoard> board_ = std::make_unique<sim::SimBoard>(image_);
  uint64_t motion_start_us_ = 0, cycles_run_ = 0;
  uint8_t move_id_ = 0;
  int pending_commands_ = 0, acks_ = 0;
  protocol::CommandAck refused_;
  Phase phase_ = Phase::Mpc;
  bool phase_active_ = false;
  int measured_ = 0;
  int moves_made_[3] = {};
  std::vector<Record> records_;
  std::vector<CanFrame> frames_, app_frames_;
  std::vector<Trajectory<float>> trajectories_;
};

// ---- the stages, called on the run's records ----------------------------------------------------

/// What the stages gave that differs from the run (each should be 0).
struct Mismatches {
  int fk = 0, jacobian = 0, reference = 0, mpc = 0, legs = 0;
  float pose_rate_error = 0;  ///< largest |Δ| of the pose rate
};

class Parts {
 public:
  Parts(const Scenario& s, const Options& o, bool callgrind)
      : s_(s),
        o_(o),
        callgrind_(callgrind),
        config_(s.image().config),
        geometry_(geometry(config_)),
        probe_platform_(std::make_unique<sim::SimulatedPlatform>(sim::simulated_platform_params(config_))),
        probe_bus_(probe_platform_->controller_bus()),
        probe_(std::make_unique<DriveMaster>(probe_bus_, drive_master_config(config_))),
        telemetry_(metered_, config_.bitrate, config_.telemetry_divider),
        session_(metered_),
        stats_(s.app().stats()) {
    null_.cut = true;
    GainTable table;
    if (parse_gain_table(s.image().gain_table, s.image().gain_table_bytes, &table) != GainTableError::None ||
        !seed_.load(s.image().mpr))
      throw std::runtime_error("the default image's tables do not load");
    settings_ = controller_settings(config_, table);
    for (size_t k = 0; k < s.records().size(); ++k) {
      const Record& r = s.records()[k];
      if (r.measured) measured_[int(r.phase)].push_back(k);
      all_[int(r.phase)].push_back(k);
      // The Jacobian at each pose, for the leg-velocity stage (which takes it from the pose-rate stage).
      Matrix6<float> j;
      Vector6<float> rate;
      pose_rates(geometry_, r.pose, r.rates, &j, &rate, &r.kept_after);
      jacobians_.push_back(j);
      CanFrame hb;
      protocol::encode(protocol::SupervisorHeartbeat{uint8_t(k)}, &hb);
      heartbeat_frames_.push_back(hb);
    }
    bring_up_probe();
  }

  /// Runs every selected stage on the records of phase p (the cycle part was measured in the run).
  std::map<std::string, Measurement> run(Phase p) {
    std::map<std::string, Measurement> m;
    const std::vector<size_t>& idx = measured_[int(p)];
    if (p == Phase::Stream) return m;
    const char* ph = key(p);
    part(m, "fk", ph, idx, [&](size_t k) {
      const Record& r = rec(k);
      const PoseEstimate<float> e = fk(r);
      return e.fk.pose(0) + float(e.iterations);
    });
    part(m, "jacobian", ph, idx, [&](size_t k) {
      const Record& r = rec(k);
      Matrix6<float> j;
      Vector6<float> rate;
      return pose_rates(geometry_, r.pose, r.rates, &j, &rate, &r.kept_after) ? rate(0) : -1.0f;
    });
    if (p == Phase::Mpc) {
      // The windows move on in place from cycle to cycle, as in the App (a copy of the App's at a gap).
      size_t last = SIZE_MAX;
      part(m, "reference", ph, idx, [&](size_t k) {
        const Record& r = rec(k);
        if (k != last + 1) windows_ = r.windows;
        last = k;
        windows_.update(trajectory(r), nullptr, r.motion_t, settings_.ts, settings_.mpc);
        return windows_.window(0)[0];
      });
      part(m, "mpc", ph, idx, [&](size_t k) {
        const Record& r = rec(k);
        float sum = 0;
        for (int i = 0; i < kAxes; ++i) {
          if ((r.held & (1u << i)) != 0) continue;
          sum += mpc_command(settings_, i, window_after(r, i), r.pose(i), r.pose_rate(i), r.last_command(i),
                             r.integral(i))
                     .velocity;
        }
        return sum;
      });
    } else {
      part(m, "reference", ph, idx, [&](size_t k) {
        const Record& r = rec(k);
        return trajectory(r).at(r.motion_t).position(0);
      });
      for (PiController<float>& c : pi_) c.reset();
      part(m, "pi", ph, idx, [&](size_t k) {
        const Record& r = rec(k);
        float sum = 0;
        for (int i = 0; i < kAxes; ++i)
          sum += pi_[i]
                     .step(settings_.pi[i], r.reference(i), 0.0f /* the firmware PI: kv = 0 */, r.pose(i), settings_.ts,
                           settings_.limits[i])
                     .velocity;
        return sum;
      });
    }
    part(m, "legs", ph, idx, [&](size_t k) {
      bool limited = false;
      return leg_velocities(jacobians_[k], rec(k).axis_velocity, settings_.max_leg_velocity, &limited)(0);
    });
    // The master runs on every cycle of the phase (it must see each drive's heartbeats), in order.
    part(m, "master", ph, all_[int(p)], [&](size_t k) {
      const Record& r = rec(k);
      probe_now_ += period_us();
      for (uint32_t i = 0; i < r.frame_count; ++i) {
        CanFrame f = s_.frames()[r.frame_begin + i];
        f.timestamp_us = probe_now_;
        probe_->on_frame(f, probe_now_);
      }
      probe_->poll(probe_now_);
      for (int i = 0; i < kDrives; ++i) probe_->set_leg_velocity(i, r.leg_velocity(i));
      probe_->send_commands_and_sync(probe_now_);
      return probe_->leg_length(0);
    });
    part(m, "encode", ph, idx, [&](size_t k) {
      // Status, the six pose frames and CycleStats, as at every telemetry_divider-th cycle.
      const Record& r = rec(k);
      protocol::Status st;
      st.state = protocol::ControllerState::Moving;
      st.controller = p == Phase::Mpc ? protocol::ControllerType::Mpc : protocol::ControllerType::Pi;
      st.drives_enabled = st.move_active = st.heartbeat_ok = true;
      st.move_id = uint8_t(r.trajectory);
      telemetry_.publish_status(st);
      telemetry_.publish_poses(r.now_us, 0, r.pose, r.reference, stats_);
      return telemetry_.bus_load();
    });
    bus_part(m, ph, idx);
    part(m, "decode", ph, idx, [&](size_t k) {
      // What App::poll does with a command frame: the E-stop test, classify, the session's receive.
      const CanFrame& f = heartbeat_frames_[k];
      if (protocol::is_estop(f)) return -1.0f;
      const Command c = session_.receive(f, protocol::classify(f), rec(k).now_us);
      return float(c.kind == Command::Kind::None) + float(session_.heartbeat_seen());
    });
    return m;
  }

  /// Calls that toggle collection around nothing: the cost of the two client requests of a toggled cycle.
  void calibrate(int n) {
    if (!callgrind_) return;
    for (int i = 0; i < n; ++i) {
      callgrind_toggle();
      callgrind_toggle();
    }
    callgrind_dump(format("calibrate n=%d t=0", n));
  }

  /// The stages against the run: FK, pose rates, reference, MPC and legs must give what the App computed.
  Mismatches check() const {
    Mismatches x;
    for (const std::vector<size_t>& idx : measured_) {
      for (size_t k : idx) {
        const Record& r = rec(k);
        if (r.phase == Phase::Stream) continue;
        const PoseEstimate<float> e = fk(r);
        if (!e.fk.converged || e.iterations != r.fk_iterations || e.fk.pose != r.pose) ++x.fk;
        Matrix6<float> j;
        Vector6<float> rate;
        if (!pose_rates(geometry_, r.pose, r.rates, &j, &rate, &r.kept_after)) {
          ++x.jacobian;
        } else {
          const float d = (rate - r.pose_rate).cwiseAbs().maxCoeff();
          x.pose_rate_error = std::max(x.pose_rate_error, d);
          if (!(d == 0.0f)) ++x.jacobian;
        }
        const Trajectory<float>& traj = trajectory(r);
        if (r.phase == Phase::Mpc) {
          ReferenceWindows<float> w = r.windows;
          w.update(traj, nullptr, r.motion_t, settings_.ts, settings_.mpc);
          bool same_reference = true, same = true;
          for (int i = 0; i < kAxes; ++i) {
            const int length = 2 * (settings_.mpc[i].horizon + 1);
            same_reference = same_reference && w.window(i)[0] == r.reference(i) &&
                             std::equal(w.window(i), w.window(i) + length, window_after(r, i));
            const float v = (r.held & (1u << i)) != 0 ? 0.0f
                                                       : mpc_command(settings_, i, window_after(r, i), r.pose(i),
                                                                     r.pose_rate(i), r.last_command(i), r.integral(i))
                                                             .velocity;
            same = same && v == r.axis_velocity(i);
          }
          if (!same_reference) ++x.reference;
          if (!same) ++x.mpc;
        } else if (traj.at(r.motion_t).position != r.reference) {
          ++x.reference;
        }
        bool limited = false;
        if (leg_velocities(j, r.axis_velocity, settings_.max_leg_velocity, &limited) != r.leg_velocity) ++x.legs;
      }
    }
    return x;
  }

  const DriveMaster& probe() const { return *probe_; }
  void set_timer_overhead(double ns) { overhead_ns_ = ns; }
  double timer_overhead() const { return overhead_ns_; }

 private:
  const Record& rec(size_t k) const { return s_.records()[k]; }
  /// Stage 1 as the App ran it: from the predicted pose, refining with the kept Newton step.
  PoseEstimate<float> fk(const Record& r) const {
    NewtonStep<float> taken;
    return estimate_pose(geometry_, &seed_, r.lengths, r.guess, settings_.fk, &taken, &r.kept_before);
  }
  static const float* window_after(const Record& r, int axis) {
    return r.window_after.data() + ptrdiff_t(axis) * kMpcMaxReference;
  }
  const Trajectory<float>& trajectory(const Record& r) const {
    if (r.trajectory < 0) throw std::logic_error("a measured move cycle without its trajectory");
    return s_.trajectories()[size_t(r.trajectory)];
  }
  uint64_t period_us() const { return sixdof::period_us(config_); }

  /// A second DriveMaster, brought up on its own simulated drives, then cut off (its bus swallows
  /// everything): the master stage feeds it the run's drive frames.
  void bring_up_probe() {
    uint64_t t = 0;
    if (probe_platform_->reset(s_.geometry_d(), s_.geometry_d().home, t) != sim::ResetStatus::Ok)
      throw std::runtime_error("probe platform reset failed");
    probe_->start(t);
    int operational = 0;
    for (int n = 0; n < 5000 && operational < 50; ++n) {
      t += period_us();
      probe_platform_->step(t);
      CanFrame f;
      while (probe_bus_.receive(&f) == hal::CanResult::Ok) probe_->on_frame(f, t);
      probe_->poll(t);
      for (int i = 0; i < kDrives; ++i) probe_->set_leg_velocity(i, 0.0f);
      probe_->send_commands_and_sync(t);
      if (probe_->state() == MasterState::Operational) ++operational;
    }
    if (operational < 50) throw std::runtime_error("the probe DriveMaster did not become operational");
    probe_bus_.cut = true;
    probe_now_ = t;
    // The probe's network, drives configured (their acceptance filters set) and never stepped again,
    // with a supervisor node as in the run: the bus stage sends and receives the run's frames on it.
    bus_supervisor_ = probe_platform_->network().attach();
    if (bus_supervisor_ == nullptr) throw std::runtime_error("no free endpoint on the probe network");
  }

  /// The simulated bus as the App uses it in one cycle: the drives' and the commands' frames taken out of
  /// its queue (and the empty receive that ends poll()'s loop), then the App's frames sent, each queued at
  /// every node whose filters accept it. The frames of each batch are queued untimed beforehand.
  void bus_part(std::map<std::string, Measurement>& out, const char* phase, const std::vector<size_t>& idx) {
    if (!o_.selected("bus") || idx.empty()) return;
    constexpr size_t kBusBatch = 4;  // cycles per batch: every receive queue (64 frames) has room for them
    sim::SimulatedPlatform& b = *probe_platform_;
    sim::SimCanEndpoint& app = b.controller_endpoint();
    CanFrame f;
    auto drain = [&] {
      while (b.bank_endpoint().receive(&f) == hal::CanResult::Ok) {
      }
      while (bus_supervisor_->receive(&f) == hal::CanResult::Ok) {
      }
    };
    auto fill = [&](size_t first, size_t last) {
      while (app.receive(&f) == hal::CanResult::Ok) {
      }
      for (size_t j = first; j < last; ++j) {
        const Record& r = rec(idx[j]);
        for (uint32_t i = 0; i < r.frame_count; ++i) b.bank_endpoint().send(s_.frames()[r.frame_begin + i]);
        for (int i = 0; i < r.commands; ++i) bus_supervisor_->send(heartbeat_frames_[idx[j]]);
      }
      drain();
    };
    auto cycle = [&](size_t k) {
      const Record& r = rec(k);
      const int received = int(r.frame_count) + r.commands + 1;
      for (int i = 0; i < received; ++i) app.receive(&f);
      for (uint32_t i = 0; i < r.app_count; ++i) app.send(s_.app_frames()[r.app_begin + i]);
      return float(f.id);
    };
    Measurement& m = out["bus"];
    m.calls = idx.size();
    size_t batches = 0;
    const int passes = callgrind_ ? 1 : o_.passes + 1;  // the first pass warms up
    for (int pass = 0; pass < passes; ++pass) {
      for (size_t first = 0; first + kBusBatch <= idx.size(); first += kBusBatch) {
        fill(first, first + kBusBatch);
        if (callgrind_) {
          callgrind_toggle();
          for (size_t j = first; j < first + kBusBatch; ++j) g_sink = cycle(idx[j]);
          callgrind_toggle();
          ++batches;
          continue;
        }
        const double t0 = now_ns();
        for (size_t j = first; j < first + kBusBatch; ++j) g_sink = cycle(idx[j]);
        const double t1 = now_ns();
        if (pass > 0) m.ns.push_back((t1 - t0 - overhead_ns_) / double(kBusBatch));
      }
    }
    drain();
    if (callgrind_) callgrind_dump(format("bus/%s n=%zu t=%zu", phase, batches * kBusBatch, batches));
  }

  template <class F>
  void part(std::map<std::string, Measurement>& out, const char* name, const char* phase,
            const std::vector<size_t>& idx, F&& body) {
    if (!o_.selected(name) || idx.empty()) return;
    Measurement& m = out[name];
    m.calls = idx.size();
    if (callgrind_) {
      callgrind_toggle();
      for (size_t k : idx) g_sink = body(k);
      callgrind_toggle();
      callgrind_dump(format("%s/%s n=%zu t=1", name, phase, idx.size()));
      return;
    }
    for (size_t k : idx) g_sink = body(k);  // warm-up
    // Timed in batches of kBatch consecutive calls (one clock reading costs more than the smallest
    // stages): a sample is a batch's time per call.
    for (int pass = 0; pass < o_.passes; ++pass) {
      for (size_t b = 0; b + kBatch <= idx.size(); b += kBatch) {
        const double t0 = now_ns();
        for (size_t j = b; j < b + kBatch; ++j) g_sink = body(idx[j]);
        const double t1 = now_ns();
        m.ns.push_back((t1 - t0 - overhead_ns_) / double(kBatch));
      }
    }
  }

  const Scenario& s_;
  const Options& o_;
  bool callgrind_;
  const FirmwareConfig& config_;
  Geometry<float> geometry_;
  MprSeed<float> seed_;
  ControllerSettings<float> settings_;
  PiController<float> pi_[kAxes];
  ReferenceWindows<float> windows_;  ///< the reference stage's, moved on from cycle to cycle
  std::vector<size_t> measured_[3], all_[3];
  std::vector<Matrix6<float>> jacobians_;
  std::vector<CanFrame> heartbeat_frames_;
  std::unique_ptr<sim::SimulatedPlatform> probe_platform_;
  CuttableBus probe_bus_;
  sim::SimCanEndpoint* bus_supervisor_ = nullptr;
  std::unique_ptr<DriveMaster> probe_;
  uint64_t probe_now_ = 0;
  CuttableBus null_{probe_bus_};  ///< the telemetry's and the session's bus: swallows what they send
  MeteredBus metered_{null_};
  Telemetry telemetry_;
  CommandSession session_;
  CycleStatistics stats_;  ///< what the telemetry stage reports
  double overhead_ns_ = 0;
};

// ---- the report ---------------------------------------------------------------------------------

std::string num(double v, const char* fmt = "%.0f") { return std::isfinite(v) ? format(fmt, v) : std::string("-"); }

std::string cpu_model() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "unknown CPU";
}

double load_average() {
  double load = -1;
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &load) != 1) load = -1;
    std::fclose(f);
  }
  return load;
}

struct PartRow {
  const char* key;
  const char* label;
};
const PartRow kRows[] = {
    {"fk", "estimate_pose: FK warm start (float)"},
    {"jacobian", "pose_rates: Jacobian + LU + solve"},
    {"reference", "reference: windows (MPC), at() (PI)"},
    {"mpc", "MPC: 6 x mpc_command (window, row, eq. 15)"},
    {"pi", "PI: 6 x PiController::step"},
    {"legs", "leg_velocities: J * Vr, drive limit"},
    {"master", "DriveMaster: frames, poll, RPDOs + SYNC"},
    {"encode", "Telemetry::publish: Status, poses, stats"},
    {"decode", "CommandSession::receive: 1 heartbeat"},
    {"bus", "simulated CAN: the App's receives + sends"},
};

void report(const Scenario& s, const Parts& parts, const std::map<std::string, Measurement> (&m)[2],
            const Instructions& ins, int passes, nlohmann::json& figures) {
  const FirmwareConfig& c = s.image().config;
  const double divider = c.telemetry_divider > 0 ? c.telemetry_divider : 1;
  const Phase phases[3] = {Phase::Mpc, Phase::Pi, Phase::Stream};

  // Whole cycles.
  Stats whole[3];
  double commands_per_cycle[3] = {}, frames_per_cycle[3] = {}, fk_iterations[3] = {};
  for (Phase p : phases) {
    std::vector<double> ns;
    double commands = 0, frames = 0, fk = 0;
    for (const Record& r : s.records()) {
      if (r.phase != p || !r.measured) continue;
      ns.push_back(r.ns - parts.timer_overhead());
      commands += r.commands;
      frames += r.frame_count;
      fk += r.fk_iterations;
    }
    whole[int(p)] = stats_of(ns);
    const double n = double(std::max<size_t>(ns.size(), 1));
    commands_per_cycle[int(p)] = commands / n;
    frames_per_cycle[int(p)] = frames / n;
    fk_iterations[int(p)] = fk / n;
  }
  std::printf("Whole cycle: App::poll + App::tick of every cycle that began in Running\n");
  print_rule(format("  %-28s | %6s | %8s %8s %8s %8s | %9s", "controller", "cycles", "mean ns", "median", "p99", "max",
                    "Ir/cycle"));
  const char* labels[3] = {"MPC, moves of all six axes", "PI, the same moves", "MPC, streamed circle"};
  for (Phase p : phases) {
    const Stats& w = whole[int(p)];
    std::printf("  %-28s | %6zu | %8s %8s %8s %8s | %9s\n", labels[int(p)], w.n, num(w.mean).c_str(),
                num(w.median).c_str(), num(w.p99).c_str(), num(w.max).c_str(),
                num(ins.of(std::string("cycle/") + key(p))).c_str());
    figures["whole"][key(p)] = {{"cycles", w.n},
                                {"mean_ns", w.mean},
                                {"median_ns", w.median},
                                {"p99_ns", w.p99},
                                {"max_ns", w.max},
                                {"ir", ins.of(std::string("cycle/") + key(p))},
                                {"fk_iterations", fk_iterations[int(p)]}};
  }
  std::printf("  per cycle (MPC / PI / stream): FK iterations %.2f / %.2f / %.2f, drive frames received\n",
              fk_iterations[0], fk_iterations[1], fk_iterations[2]);
  std::printf("  %.2f / %.2f / %.2f, command frames received %.3f / %.3f / %.3f (heartbeats; the stream's\n",
              frames_per_cycle[0], frames_per_cycle[1], frames_per_cycle[2], commands_per_cycle[0],
              commands_per_cycle[1], commands_per_cycle[2]);
  std::printf("  set-point pairs).\n\n");

  std::printf("Stages in isolation, called on the run's own cycles (ns per call: batches of %zu calls, %d passes)\n",
              kBatch, passes);
  print_rule(format("  %-42s | %8s %7s %8s | %8s %7s %8s", "stage", "MPC mean", "median", "Ir/call", "PI mean",
                    "median", "Ir/call"));
  double sum_ns[2] = {0, 0}, sum_ir[2] = {0, 0};
  bool complete_ns[2] = {true, true}, complete_ir[2] = {ins.ok(), ins.ok()};
  for (const PartRow& row : kRows) {
    const std::string name = row.key;
    std::string line = format("  %-42s |", row.label);
    for (int i = 0; i < 2; ++i) {
      const auto it = m[i].find(name);
      Stats st;
      if (it != m[i].end()) st = stats_of(it->second.ns);
      const double instr = ins.of(name + "/" + key(phases[i]));
      line += format(" %8s %7s %8s%s", num(st.mean).c_str(), num(st.median).c_str(), num(instr).c_str(),
                     i == 0 ? " |" : "");
      figures["stages"][name][key(phases[i])] = {{"median_ns", st.median}, {"ir", instr}};
      if ((i == 0 && name == "pi") || (i == 1 && name == "mpc")) continue;
      // One cycle's share: telemetry goes out every telemetry_divider-th cycle; a receive per command frame.
      const double weight = name == "encode" ? 1.0 / divider : name == "decode" ? commands_per_cycle[i] : 1.0;
      if (std::isfinite(st.median)) {
        sum_ns[i] += weight * st.median;
      } else {
        complete_ns[i] = false;
      }
      if (std::isfinite(instr)) {
        sum_ir[i] += weight * instr;
      } else {
        complete_ir[i] = false;
      }
    }
    std::printf("%s\n", line.c_str());
  }
  std::printf("\n");
  std::printf("Sum of the stages per cycle vs the whole cycle (medians: the whole cycle's mean carries the VM's\n");
  std::printf("preemptions; telemetry counts 1/%g, going out every %gth cycle; receive x command frames)\n", divider,
              divider);
  print_rule(format("  %-42s | %8s %9s | %8s %9s", "", "MPC ns", "Ir", "PI ns", "Ir"));
  const char* what[4] = {"sum of the stages", "whole cycle, in the run", "rest (whole - stages)", "stages / whole"};
  for (int row = 0; row < 4; ++row) {
    std::string line = format("  %-42s |", what[row]);
    for (int i = 0; i < 2; ++i) {
      const double wn = whole[i].median, wi = ins.of(std::string("cycle/") + key(phases[i]));
      const double sn = complete_ns[i] ? sum_ns[i] : NAN, si = complete_ir[i] ? sum_ir[i] : NAN;
      const double vn = row == 0 ? sn : row == 1 ? wn : row == 2 ? wn - sn : 100 * sn / wn;
      const double vi = row == 0 ? si : row == 1 ? wi : row == 2 ? wi - si : 100 * si / wi;
      line += row < 3 ? format(" %8s %9s", num(vn).c_str(), num(vi).c_str())
                      : format(" %7s%% %8s%%", num(vn).c_str(), num(vi).c_str());
      if (i == 0) line += " |";
    }
    std::printf("%s\n", line.c_str());
  }
  std::printf("  rest = what no stage covers: the App's metered bus, classify() of every received frame, the\n");
  std::printf("  supervisor, progress tracking (in position?), the Status fields, statistics; in ns also the\n");
  std::printf("  cache and branch-predictor misses of the real cycle (the simulator runs in between). The\n");
  std::printf("  simulated CAN stage is the port's, not the firmware's: with latency 0, SimCanEndpoint::send\n");
  std::printf("  queues each frame at every node that accepts it, inside the App's send (a bxCAN port writes a\n");
  std::printf("  mailbox instead).\n\n");

  if (ins.ok()) {
    const double per_cycle_protocol = ins.of("encode/mpc") / divider + commands_per_cycle[0] * ins.of("decode/mpc");
    const double design =
        ins.of("fk/mpc") + ins.of("reference/mpc") + ins.of("mpc/mpc") + ins.of("jacobian/mpc") + per_cycle_protocol;
    std::printf("  Ir = instructions executed on this host (x86-64, callgrind), not Cortex-M4F instructions. DESIGN\n");
    std::printf("  section 8's row (<= 8,000 Cortex-M4F instructions for FK + 6 MPC axes + Jacobian + protocol):\n");
    std::printf("  here FK + reference + MPC + Jacobian + protocol share = %s x86-64 Ir per MPC cycle; the App's\n",
                num(design).c_str());
    std::printf("  whole cycle without the simulated CAN (the port's) = %s Ir with MPC, %s with PI.\n",
                num(ins.of("cycle/mpc") - ins.of("bus/mpc")).c_str(),
                num(ins.of("cycle/pi") - ins.of("bus/pi")).c_str());
    figures["design_row_ir"] = design;
    figures["app_without_bus_ir"] = {{"mpc", ins.of("cycle/mpc") - ins.of("bus/mpc")},
                                     {"pi", ins.of("cycle/pi") - ins.of("bus/pi")}};
    std::printf("  The whole-cycle Ir have %.0f Ir of the two collection toggles per cycle subtracted; the callgrind\n",
                ins.toggle_pair);
    auto calls = [&](const char* k) { return ins.calls.count(k) ? ins.calls.at(k) : size_t(0); };
    std::printf(
        "  run (%.1f s) repeats the same deterministic scenario (measured cycles: MPC %zu, PI %zu, stream %zu).\n",
        ins.seconds, calls("cycle/mpc"), calls("cycle/pi"), calls("cycle/stream"));
  } else {
    std::printf("  Instructions (Ir) unavailable: %s.\n", ins.error.c_str());
    figures["ir_unavailable"] = ins.error;
  }
}

int run_main(const Options& o) {
  const auto t_start = SteadyClock::now();
  if (o.callgrind_child) {
    Scenario s(o, true);
    s.run();
    Parts parts(s, o, true);
    parts.calibrate(o.cycles);
    (void)parts.run(Phase::Mpc);
    (void)parts.run(Phase::Pi);
    std::printf("callgrind child: %zu records\n", s.records().size());
    return 0;
  }

  std::printf("sixdof-bench-cycle: the cost of one control cycle of the firmware App on this host\n");
  std::printf("  build: g++ %s, %s, CXXFLAGS \"%s\", build dir %s\n", __VERSION__, SIXDOF_BUILD_TYPE, SIXDOF_CXX_FLAGS,
              SIXDOF_BINARY_DIR);
  const double load = load_average();
  std::printf("  host: %s, %u hardware threads, load average %.2f%s\n", cpu_model().c_str(),
              std::thread::hardware_concurrency(), load,
              load > 0.5 ? " (other work shares the cores: ns vary, Ir do not)" : "");
  Scenario s(o, false);
  std::printf("  the sim board: default_image() (firmware/generated), ts = %g ms, telemetry every %d cycles, on\n",
              double(s.image().config.ts) * 1e3, int(s.image().config.telemetry_divider));
  std::printf("  the simulated platform (6 CiA 402 drives, plant, 1 Mbit/s in-memory CAN) with the supervisor\n");
  std::printf("  node's heartbeat every %d ms. Boot to Idle, arm; moves home+A <-> home-A (all six axes,\n",
              int(sim::SupervisorNode::kHeartbeatPeriodUs / 1000));
  std::printf("  A = %g %g %g m, %g %g %g rad) under MPC for %d moving cycles; SelectPi, the same under PI;\n",
              kOffsetA[0], kOffsetA[1], kOffsetA[2], kOffsetA[3], kOffsetA[4], kOffsetA[5], o.cycles);
  std::printf("  SelectMpc, a streamed %g Hz circle of %g mm for %d cycles. Timed: App::poll + App::tick of\n",
              kStreamHz, kStreamRadius * 1e3, o.cycles);
  std::printf("  every cycle that began in Running (the simulator's step and the supervisor side are not).\n");
  const double overhead = timer_overhead_ns();
  std::printf("  timer: steady_clock, %.0f ns per pair of readings, subtracted from every sample.\n\n", overhead);

  s.run();
  Parts parts(s, o, false);
  parts.set_timer_overhead(overhead);
  const Mismatches x = parts.check();
  std::map<std::string, Measurement> m[2] = {parts.run(Phase::Mpc), parts.run(Phase::Pi)};
  const bool probe_ok = parts.probe().state() == MasterState::Operational && !parts.probe().halted();
  const CycleStatistics st = s.app().stats();
  std::printf("  run: %.1f s simulated in %llu cycles, %d MPC moves, %d PI moves; App stats: %u cycles, %u FK cold\n",
              double(s.simulated_us()) * 1e-6, static_cast<unsigned long long>(s.cycles_run()),
              s.moves_made(Phase::Mpc), s.moves_made(Phase::Pi), st.cycles, st.fk_cold_starts);
  std::printf("  starts, %u rejected commands, %u telemetry errors; measured bus load (the last second of each\n"
              "  phase) MPC moves %.1f %%, PI moves %.1f %%, stream %.1f %% (its set-points: two frames a period).\n",
              st.rejected, st.telemetry_errors, 100.0 * double(s.bus_load(Phase::Mpc)),
              100.0 * double(s.bus_load(Phase::Pi)), 100.0 * double(s.bus_load(Phase::Stream)));
  std::printf("  stages vs run (cycles that differ, should all be 0): FK %d, pose rates %d (max |d| %.1e),\n", x.fk,
              x.jacobian, double(x.pose_rate_error));
  std::printf("  reference %d, MPC %d, leg velocities %d; replayed DriveMaster still operational: %s.\n\n", x.reference,
              x.mpc, x.legs, probe_ok ? "yes" : "NO");

  Instructions ins;
  if (o.no_callgrind) {
    ins.error = "--no-callgrind";
  } else {
    std::fflush(stdout);
    std::vector<std::string> args = {"--callgrind-child", "--cycles", std::to_string(o.cycles)};
    for (const std::string& p : o.parts) args.insert(args.end(), {"--part", p});
    ins = run_under_callgrind(args);
  }
  nlohmann::json figures;
  figures["bus_load"] = {{"measured", {{"mpc", s.bus_load(Phase::Mpc)},
                                        {"pi", s.bus_load(Phase::Pi)},
                                        {"stream", s.bus_load(Phase::Stream)}}},
                         {"computed", bus_load(s.image().config)},
                         {"limit", s.image().config.bus_load_limit},
                         {"ts_s", s.image().config.ts}};
  figures["mismatches"] = x.fk + x.jacobian + x.reference + x.mpc + x.legs;
  report(s, parts, m, ins, o.passes, figures);
  const double total = std::chrono::duration<double>(SteadyClock::now() - t_start).count();
  std::printf("\ntotal %.1f s\n", total);
  figures["total_s"] = total;
  write_figures(o.json_path, figures);
  return 0;
}

}  // namespace
}  // namespace sixdof::bench

int main(int argc, char** argv) {
  using namespace sixdof::bench;
  CLI::App cli{"sixdof-bench-cycle: the cost of one control cycle of the firmware App (ns and instructions)",
               "sixdof-bench-cycle"};
  Options o;
  std::vector<std::string> parts;
  cli.add_option("--cycles", o.cycles, "measured cycles per controller (MPC moves, PI moves, stream)")
      ->check(CLI::Range(10, 1000000));
  cli.add_option("--passes", o.passes, "calls of the recorded cycles per isolated stage")->check(CLI::Range(1, 1000));
  cli.add_option("--part", parts, "measure only these parts")
      ->check(CLI::IsMember(std::vector<std::string>(std::begin(kParts), std::end(kParts))));
  cli.add_option("--json", o.json_path, "also write the figures to this file (JSON, for tools/bench/bench_report.py)");
  cli.add_flag("--no-callgrind", o.no_callgrind, "do not rerun under valgrind for the instruction counts");
  cli.add_flag("--callgrind-child", o.callgrind_child, "internal: the run under callgrind")->group("");
  CLI11_PARSE(cli, argc, argv);
  o.parts.insert(parts.begin(), parts.end());
  try {
    return run_main(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sixdof-bench-cycle: %s\n", e.what());
    return 2;
  }
}
