// sixdof-bench-cycle: the cost of one control cycle of the firmware App on this host (issue 4),
// as a whole and broken down into its parts, in nanoseconds and in instructions.
//
//   1. The scenario: the real App (firmware/default_image.hpp) on the SimulatedPlatform (six CiA 402
//      drives, the plant, the in-memory CAN bus), ts = 4 ms, with a supervisor node on the same bus
//      that sends a heartbeat every 50 ms (as tests/integration/test_app.cpp does). Boot to Idle, arm,
//      moves of all six axes under MPC (back and forth between two poses) for --cycles moving cycles;
//      SelectPi and the same under PI; SelectMpc and a streamed circle for --cycles cycles.
//      App::poll + App::tick of every cycle that begins in Running is timed (steady_clock; the
//      simulator's step and the supervisor's side are outside the timed region).
//   2. The parts, in isolation, replayed on what the run recorded (leg lengths and velocities, poses,
//      the trajectory and its clock, the drives' frames): FK warm start, the Jacobian with its LU
//      factor and the pose-rate solve, the reference sample, MPC (6 axes), PI (6 axes), the leg
//      velocities, the telemetry encoding and a command decode, the DriveMaster's part (the drives'
//      frames through on_frame, poll, the set-points, send_commands_and_sync to a null bus), and the
//      simulated CAN's share (the App's receives and sends on a configured copy of the network).
//      The replayed FK, Jacobian, reference, MPC and leg velocities are checked against the run.
//      The sum of the parts (telemetry and decodes weighted by how often a cycle has them) is set
//      against the whole cycle; the rest is what no part covers.
//   3. Instructions: when valgrind is installed, the program reruns itself under callgrind
//      (--callgrind-child) with collection switched on only around the measured regions, one dump
//      per region, and divides each dump's Ir by the calls it covers.
// A benchmark, not a test: it prints, and exits 0 unless it could not run.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "firmware/app.hpp"
#include "firmware/canopen.hpp"
#include "firmware/default_image.hpp"
#include "ports/sim/simulated_platform.hpp"
#include "tools/bench/report.hpp"
#include "tools/rig/firmware_rig.hpp"

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
constexpr bool kHaveCallgrindHeader = true;
#else
#define CALLGRIND_START_INSTRUMENTATION \
  do {                                  \
  } while (0)
#define CALLGRIND_TOGGLE_COLLECT \
  do {                           \
  } while (0)
#define CALLGRIND_DUMP_STATS_AT(name) (void)(name)
constexpr bool kHaveCallgrindHeader = false;
#endif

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

constexpr uint64_t kHeartbeatPeriodUs = 50000;  ///< the supervisor's, as in test_app.cpp
/// The moves: home+A → home−A → home+A …, all six axes (A as in test_app's moving()).
const double kOffsetA[6] = {0.05, -0.04, 0.03, 0.08, -0.06, 0.1};
/// The stream: a 0.5 Hz circle of 20 mm in x-y about home, one set-point per period (as in test_app).
constexpr double kStreamHz = 0.5, kStreamRadius = 0.02;
/// The isolated parts are timed over this many consecutive calls per sample.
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
  bool selected(const std::string& p) const { return parts.empty() || parts.count(p) > 0; }
};

/// A bus that forwards to `inner`, or, with inner == nullptr, swallows every frame and receives none.
class SwitchBus final : public hal::CanBus {
 public:
  hal::CanBus* inner = nullptr;
  hal::CanResult send(const CanFrame& f) override { return inner != nullptr ? inner->send(f) : hal::CanResult::Ok; }
  hal::CanResult receive(CanFrame* f) override { return inner != nullptr ? inner->receive(f) : hal::CanResult::Empty; }
  hal::CanBusState state() const override { return inner != nullptr ? inner->state() : hal::CanBusState::ErrorActive; }
  hal::CanErrorCounters error_counters() const override {
    return inner != nullptr ? inner->error_counters() : hal::CanErrorCounters{};
  }
  hal::CanResult set_filters(const hal::CanFilter* f, size_t n) override {
    return inner != nullptr ? inner->set_filters(f, n) : hal::CanResult::Ok;
  }
  hal::CanResult recover() override { return inner != nullptr ? inner->recover() : hal::CanResult::Ok; }
};

/// The controller settings the App runs with (as App::check_image builds them).
ControllerSettings<float> controller_settings(const AppImage& image) {
  const FirmwareConfig& c = image.config;
  GainTable table;
  if (parse_gain_table(image.gain_table, image.gain_table_bytes, &table) != GainTableError::None)
    throw std::runtime_error("the default image's gain table does not parse");
  return sixdof::controller_settings(c, table);
}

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
  Vector6<float> lengths, rates;  ///< from the drives' TPDO1, as the App converts them
  Vector6<float> guess;           ///< the pose of the previous cycle: FK's warm start
  Vector6<float> last_command;    ///< Vr of the previous cycle (eq. 15)
  Vector6<float> pose, pose_rate, reference, axis_velocity, leg_velocity;
  uint8_t status_counter = 0;
  int fk_iterations = 0;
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

/// Writes callgrind's counters to a file named after `region` and zeroes them. (The name must outlive
/// the client request: the macro's argument is read after a temporary passed to it would be gone.)
void dump(const std::string& region) { CALLGRIND_DUMP_STATS_AT(region.c_str()); }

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

class Scenario {
 public:
  Scenario(const Options& options, bool callgrind)
      : options_(options),
        callgrind_(callgrind),
        image_(default_image()),
        geometry_(geometry(image_.config)),
        platform_(std::make_unique<sim::SimulatedPlatform>(simulated_platform_params(image_.config))) {
    period_us_ = uint64_t(std::llround(image_.config.ts * 1e6));
    supervisor_ = platform_->network().attach();
    if (supervisor_ == nullptr) throw std::runtime_error("no free endpoint for the supervisor");
    if (options_.cycles < 10) throw std::runtime_error("--cycles must be at least 10");
  }

  void run() {
    if (platform_->reset(geometry_, geometry_.home, t_) != sim::ResetStatus::Ok)
      throw std::runtime_error("simulated platform reset failed");
    app_ = std::make_unique<App>(platform_->controller_bus(), image_);
    app_->start(t_);
    if (!run_until([&] { return state() == SupervisorState::Idle; }, 10.0))
      throw std::runtime_error(format("no Idle after 10 s (supervisor %s, reason %s)", to_string(state()),
                                      to_string(app_->supervisor().reason())));
    command(protocol::ModeCommand{protocol::ModeCommandCode::Arm, counter_++});
    if (callgrind_) CALLGRIND_START_INSTRUMENTATION;

    moves(Phase::Mpc);
    command(protocol::ModeCommand{protocol::ModeCommandCode::SelectPi, counter_++});
    if (app_->controller() != ControllerKind::Pi) throw std::runtime_error("SelectPi did not select PI");
    moves(Phase::Pi);
    command(protocol::ModeCommand{protocol::ModeCommandCode::SelectMpc, counter_++});
    stream();
    if (app_->stats().telemetry_errors != 0 || app_->stats().rejected != 0)
      throw std::runtime_error(format("the App counted %u telemetry errors and %u rejected commands",
                                      app_->stats().telemetry_errors, app_->stats().rejected));
  }

  const AppImage& image() const { return image_; }
  const Geometry<double>& geometry_d() const { return geometry_; }
  const std::vector<Record>& records() const { return records_; }
  const std::vector<CanFrame>& frames() const { return frames_; }
  const std::vector<CanFrame>& app_frames() const { return app_frames_; }
  const std::vector<Trajectory<float>>& trajectories() const { return trajectories_; }
  const App& app() const { return *app_; }
  int moves_made(Phase p) const { return moves_made_[int(p)]; }
  uint64_t simulated_us() const { return t_; }
  uint64_t cycles_run() const { return cycles_run_; }

 private:
  SupervisorState state() const { return app_->supervisor().state(); }

  template <class M>
  void send(const M& m) {
    CanFrame f;
    if (protocol::encode(m, &f) != protocol::Result::Ok) throw std::runtime_error("a command did not encode");
    if (supervisor_->send(f) != hal::CanResult::Ok) throw std::runtime_error("the supervisor could not send");
    ++pending_commands_;
  }

  /// One control period: the simulated side, poll + tick (timed), then the supervisor's side.
  void cycle() {
    t_ += period_us_;
    ++cycles_run_;
    platform_->step(t_);
    const SupervisorState before = state();
    const bool measured =
        phase_active_ && before == SupervisorState::Running && (phase_ == Phase::Stream) == app_->streaming();
    Record r;
    r.guess = app_->last_cycle().pose;
    r.last_command = app_->last_cycle().axis_velocity;
    r.commands = pending_commands_;
    pending_commands_ = 0;

    const bool collect = callgrind_ && measured && options_.selected("cycle");
    double t0 = 0, t1 = 0;
    if (collect) CALLGRIND_TOGGLE_COLLECT;
    if (!callgrind_) t0 = now_ns();
    app_->poll(t_);
    app_->tick(t_);
    if (!callgrind_) t1 = now_ns();
    if (collect) CALLGRIND_TOGGLE_COLLECT;

    const SupervisorState after = state();
    if (before == SupervisorState::Idle && after == SupervisorState::Running && !app_->streaming()) {
      trajectories_.push_back(app_->trajectory());  // a move began in this poll: its plan and its clock
      motion_start_us_ = t_;
      ++moves_made_[int(phase_)];
    }
    if (t_ - last_heartbeat_us_ >= kHeartbeatPeriodUs) {
      send(protocol::SupervisorHeartbeat{counter_++});
      last_heartbeat_us_ = t_;
    }
    // The supervisor's queue holds every frame of this cycle: the drives' (which the App polled) and the App's.
    r.frame_begin = uint32_t(frames_.size());
    r.app_begin = uint32_t(app_frames_.size());
    CanFrame f;
    while (supervisor_->receive(&f) == hal::CanResult::Ok) {
      protocol::CommandAck a;
      if (protocol::decode(f, &a) == protocol::Result::Ok) {
        ++acks_;
        if (!a.accepted)
          throw std::runtime_error(format("command 0x%03x refused: reason %d", unsigned(a.acked_id), int(a.reason)));
      }
      if (phase_active_) (from_drive(f, image_.config) ? frames_ : app_frames_).push_back(f);
    }
    if (!phase_active_) return;
    r.frame_count = uint32_t(frames_.size()) - r.frame_begin;
    r.app_count = uint32_t(app_frames_.size()) - r.app_begin;
    r.phase = phase_;
    r.measured = measured;
    r.now_us = t_;
    r.ns = t1 - t0;
    r.trajectory = app_->streaming() ? -1 : int(trajectories_.size()) - 1;
    r.motion_t = float(double(t_ - motion_start_us_) * 1e-6);
    for (int i = 0; i < kDrives; ++i) {
      r.lengths(i) = float(app_->master().leg_length(i));
      r.rates(i) = float(app_->master().leg_velocity(i));
    }
    const CycleResult<float>& c = app_->last_cycle();
    r.pose = c.pose;
    r.pose_rate = c.pose_rate;
    r.reference = c.reference;
    r.axis_velocity = c.axis_velocity;
    r.leg_velocity = c.leg_velocity;
    r.fk_iterations = c.fk_iterations;
    r.status_counter = uint8_t(app_->stats().cycles);
    records_.push_back(r);
    if (measured) ++measured_;
  }

  template <class Done>
  bool run_until(Done&& done, double seconds) {
    const uint64_t end = t_ + uint64_t(seconds * 1e6);
    while (t_ < end) {
      cycle();
      if (done()) return true;
    }
    return false;
  }

  /// Sends a mode command and waits (two periods at most) for its accepted CommandAck.
  template <class M>
  void command(const M& m) {
    const int before = acks_;
    send(m);
    if (!run_until([&] { return acks_ > before; }, 0.1)) throw std::runtime_error("a mode command was not answered");
  }

  void begin_phase(Phase p) {
    phase_ = p;
    phase_active_ = true;
    measured_ = 0;
  }
  void end_phase() {
    phase_active_ = false;
    if (callgrind_ && options_.selected("cycle")) dump(format("cycle/%s n=%d t=%d", key(phase_), measured_, measured_));
  }

  /// Moves to home+A, home−A, home+A … until `cycles` moving cycles were measured; then back home.
  void moves(Phase p) {
    begin_phase(p);
    Vector6<double> offset;
    for (int i = 0; i < 6; ++i) offset(i) = kOffsetA[i];
    const uint64_t give_up = t_ + uint64_t(4 * options_.cycles + 5000) * period_us_;
    while (measured_ < options_.cycles) {
      if (t_ > give_up)
        throw std::runtime_error(
            format("%s: moves did not make progress (%d measured, %d moves, supervisor %s, reason %s)", key(p),
                   measured_, moves_made_[int(p)], to_string(state()), to_string(app_->supervisor().reason())));
      if (state() == SupervisorState::Idle && pending_commands_ == 0)
        send_move(geometry_.home + ((move_id_ % 2) ? Vector6<double>(-offset) : offset));
      cycle();
    }
    end_phase();
    // Back home (not measured), where the next phase starts.
    for (int leg = 0; leg < 2; ++leg) {
      if (!run_until([&] { return state() == SupervisorState::Idle; }, 5.0))
        throw std::runtime_error(format("%s: the last move did not end", key(p)));
      if (leg == 0) {
        send_move(geometry_.home);
        cycle();
      }
    }
  }

  void send_move(const Vector6<double>& target) {
    ++move_id_;
    send(protocol::MoveTargetPosition{float(target(0)), float(target(1)), float(target(2)), move_id_});
    send(protocol::MoveTargetOrientation{float(target(3)), float(target(4)), float(target(5)), move_id_});
    protocol::MoveExecute m;
    m.move_id = move_id_;
    send(m);
  }

  /// A streamed circle, one set-point pair per period, until `cycles` streaming cycles were measured.
  void stream() {
    begin_phase(Phase::Stream);
    const uint64_t give_up = t_ + uint64_t(2 * options_.cycles + 500) * period_us_;
    for (int k = 1; measured_ < options_.cycles; ++k) {
      if (t_ > give_up) throw std::runtime_error("stream: did not make progress");
      const double a = 2 * M_PI * kStreamHz * k * image_.config.ts;
      const Vector6<double>& h = geometry_.home;
      const uint8_t seq = uint8_t(k);
      send(protocol::StreamSetpointPosition{float(h(0) + kStreamRadius * std::sin(a)),
                                            float(h(1) + kStreamRadius * (1 - std::cos(a))), float(h(2)), seq});
      send(protocol::StreamSetpointOrientation{float(h(3)), float(h(4)), float(h(5)), seq});
      cycle();
    }
    end_phase();
    if (!run_until([&] { return state() == SupervisorState::Idle; }, 3.0))
      throw std::runtime_error("stream: no Idle after the stream ended");
  }

  Options options_;
  bool callgrind_;
  AppImage image_;
  Geometry<double> geometry_;
  std::unique_ptr<sim::SimulatedPlatform> platform_;
  sim::SimCanEndpoint* supervisor_ = nullptr;
  std::unique_ptr<App> app_;
  uint64_t t_ = 0, period_us_ = 0, last_heartbeat_us_ = 0, motion_start_us_ = 0, cycles_run_ = 0;
  uint8_t counter_ = 0, move_id_ = 0;
  int pending_commands_ = 0, acks_ = 0;
  Phase phase_ = Phase::Mpc;
  bool phase_active_ = false;
  int measured_ = 0;
  int moves_made_[3] = {};
  std::vector<Record> records_;
  std::vector<CanFrame> frames_, app_frames_;
  std::vector<Trajectory<float>> trajectories_;
};

// ---- the parts, replayed ------------------------------------------------------------------------

/// What the replay found different from the run (each should be 0).
struct Mismatches {
  int fk = 0, jacobian = 0, reference = 0, mpc = 0, legs = 0;
  float pose_rate_error = 0;  ///< largest |Δ| of the pose rate (the solve is repeated, not copied)
};

class Parts {
 public:
  Parts(const Scenario& s, const Options& o, bool callgrind)
      : s_(s),
        o_(o),
        callgrind_(callgrind),
        geometry_(s.geometry_d().cast<float>()),
        settings_(controller_settings(s.image())),
        probe_platform_(std::make_unique<sim::SimulatedPlatform>(simulated_platform_params(s.image().config))),
        probe_(std::make_unique<DriveMaster>(probe_bus_, drive_master_config(s.image().config))) {
    for (size_t k = 0; k < s.records().size(); ++k) {
      const Record& r = s.records()[k];
      if (r.measured) measured_[int(r.phase)].push_back(k);
      all_[int(r.phase)].push_back(k);
      // The Jacobian at each pose, for the leg-velocity part (which takes it from the Jacobian part).
      jacobians_.push_back(jacobian(LegVectors<float>(geometry_, r.pose)));
      CanFrame hb;
      protocol::encode(protocol::SupervisorHeartbeat{uint8_t(k)}, &hb);
      heartbeat_frames_.push_back(hb);
    }
    bring_up_probe();
  }

  /// Runs every selected part on the records of phase p (the cycle part was measured in the run).
  std::map<std::string, Measurement> run(Phase p) {
    std::map<std::string, Measurement> m;
    const std::vector<size_t>& idx = measured_[int(p)];
    if (p == Phase::Stream) return m;
    const float ts = settings_.ts;
    const char* ph = key(p);
    part(m, "fk", ph, idx, [&](size_t k) {
      const Record& r = rec(k);
      const FkResult<float> fk = forward_kinematics(geometry_, r.lengths, r.guess, settings_.fk);
      return fk.pose(0) + float(fk.iterations);
    });
    part(m, "jacobian", ph, idx, [&](size_t k) {
      const Record& r = rec(k);
      const LegVectors<float> legs(geometry_, r.pose);
      const Matrix6<float> j = jacobian(legs);
      LuSolver<float, 6> lu;
      if (!lu.factor(j, min_jacobian_pivot<float>())) return -1.0f;
      return lu.solve(r.rates)(0);
    });
    part(m, "reference", ph, idx, [&](size_t k) {
      const Record& r = rec(k);
      return trajectory(r).at(r.motion_t).position(0);
    });
    if (p == Phase::Mpc) {
      part(m, "mpc", ph, idx, [&](size_t k) {
        const Record& r = rec(k);
        const Trajectory<float>& traj = trajectory(r);
        float sum = 0;
        for (int i = 0; i < kAxes; ++i) {
          float window[kMpcMaxReference];
          traj.reference_window(i, r.motion_t, ts, settings_.mpc[i].horizon, window);
          const float u = mpc_acceleration(settings_.mpc[i], r.pose(i), r.pose_rate(i), window);
          sum +=
              velocity_command(settings_.law, u, r.pose_rate(i), r.last_command(i), ts, settings_.limits[i]).velocity;
        }
        return sum;
      });
    } else {
      for (PiController<float>& c : pi_) c.reset();
      part(m, "pi", ph, idx, [&](size_t k) {
        const Record& r = rec(k);
        float sum = 0;
        for (int i = 0; i < kAxes; ++i)
          sum += pi_[i].step(settings_.pi[i], r.reference(i), r.pose(i), ts, settings_.limits[i]).velocity;
        return sum;
      });
    }
    part(m, "legs", ph, idx, [&](size_t k) {
      const Record& r = rec(k);
      Vector6<float> v = jacobians_[k] * r.axis_velocity;
      const float fastest = v.cwiseAbs().maxCoeff();
      if (fastest > settings_.max_leg_velocity) v *= settings_.max_leg_velocity / fastest;
      return v(0);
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
      for (int i = 0; i < kDrives; ++i) probe_->set_leg_velocity(i, double(r.leg_velocity(i)));
      probe_->send_commands_and_sync(probe_now_);
      return float(probe_->leg_length(0));
    });
    part(m, "encode", ph, idx, [&](size_t k) {
      const Record& r = rec(k);
      CanFrame f[6];
      protocol::Status st;
      st.state = protocol::ControllerState::Moving;
      st.controller = p == Phase::Mpc ? protocol::ControllerType::Mpc : protocol::ControllerType::Pi;
      st.drives_enabled = st.move_active = st.heartbeat_ok = true;
      st.move_id = uint8_t(r.trajectory);
      st.counter = r.status_counter;
      const Vector6<float>& q = r.pose;
      const Vector6<float>& y = r.reference;
      protocol::CycleStats cs;
      cs.cycle_time = 0.004f;
      cs.fk_iterations = uint8_t(r.fk_iterations);
      cs.bus_load = 0.43f;
      int ok = 0;
      ok += protocol::encode(st, &f[0]) == protocol::Result::Ok;
      ok += protocol::encode(protocol::PoseActualPosition{q(0), q(1), q(2), r.status_counter}, &f[1]) ==
            protocol::Result::Ok;
      ok += protocol::encode(protocol::PoseActualOrientation{q(3), q(4), q(5), r.status_counter}, &f[2]) ==
            protocol::Result::Ok;
      ok += protocol::encode(protocol::PoseReferencePosition{y(0), y(1), y(2), r.status_counter}, &f[3]) ==
            protocol::Result::Ok;
      ok += protocol::encode(protocol::PoseReferenceOrientation{y(3), y(4), y(5), r.status_counter}, &f[4]) ==
            protocol::Result::Ok;
      ok += protocol::encode(cs, &f[5]) == protocol::Result::Ok;
      return float(ok + f[1].data[0] + f[5].data[1]);
    });
    bus_part(m, ph, idx);
    part(m, "decode", ph, idx, [&](size_t k) {
      // What App::poll does with a command frame before acting on it: E-stop test, classify, decode.
      const CanFrame& f = heartbeat_frames_[k];
      if (protocol::is_estop(f)) return -1.0f;
      if (protocol::classify(f) != protocol::MessageKind::SupervisorHeartbeat) return -2.0f;
      protocol::SupervisorHeartbeat hb;
      return protocol::decode(f, &hb) == protocol::Result::Ok ? float(hb.counter) : -3.0f;
    });
    return m;
  }

  /// Calls that toggle collection around nothing: the cost of the two client requests of a toggled cycle.
  void calibrate(int n) {
    if (!callgrind_) return;
    for (int i = 0; i < n; ++i) {
      CALLGRIND_TOGGLE_COLLECT;
      CALLGRIND_TOGGLE_COLLECT;
    }
    dump(format("calibrate n=%d t=0", n));
  }

  /// The replay against the run: FK, Jacobian, reference, MPC and legs must give what the App computed.
  Mismatches check() const {
    Mismatches x;
    const float ts = settings_.ts;
    for (const std::vector<size_t>& idx : measured_) {
      for (size_t k : idx) {
        const Record& r = rec(k);
        if (r.phase == Phase::Stream) continue;
        const FkResult<float> fk = forward_kinematics(geometry_, r.lengths, r.guess, settings_.fk);
        if (!fk.converged || fk.iterations != r.fk_iterations || fk.pose != r.pose) ++x.fk;
        LuSolver<float, 6> lu;
        if (!lu.factor(jacobians_[k], min_jacobian_pivot<float>())) {
          ++x.jacobian;
        } else {
          const float e = (lu.solve(r.rates) - r.pose_rate).cwiseAbs().maxCoeff();
          x.pose_rate_error = std::max(x.pose_rate_error, e);
          if (!(e <= 1e-5f)) ++x.jacobian;
        }
        const Trajectory<float>& traj = trajectory(r);
        if (traj.at(r.motion_t).position != r.reference) ++x.reference;
        if (r.phase == Phase::Mpc) {
          bool same = true;
          for (int i = 0; i < kAxes; ++i) {
            float window[kMpcMaxReference];
            traj.reference_window(i, r.motion_t, ts, settings_.mpc[i].horizon, window);
            const float u = mpc_acceleration(settings_.mpc[i], r.pose(i), r.pose_rate(i), window);
            const VelocityCommand<float> v =
                velocity_command(settings_.law, u, r.pose_rate(i), r.last_command(i), ts, settings_.limits[i]);
            same = same && v.velocity == r.axis_velocity(i);
          }
          if (!same) ++x.mpc;
        }
        Vector6<float> v = jacobians_[k] * r.axis_velocity;
        const float fastest = v.cwiseAbs().maxCoeff();
        if (fastest > settings_.max_leg_velocity) v *= settings_.max_leg_velocity / fastest;
        if (!((v - r.leg_velocity).cwiseAbs().maxCoeff() <= 1e-6f)) ++x.legs;
      }
    }
    return x;
  }

  const DriveMaster& probe() const { return *probe_; }
  size_t measured(Phase p) const { return measured_[int(p)].size(); }
  double timer_overhead() const { return overhead_ns_; }
  void set_timer_overhead(double ns) { overhead_ns_ = ns; }

 private:
  const Record& rec(size_t k) const { return s_.records()[k]; }
  const Trajectory<float>& trajectory(const Record& r) const {
    if (r.trajectory < 0) throw std::logic_error("a measured move cycle without its trajectory");
    return s_.trajectories()[size_t(r.trajectory)];
  }
  uint64_t period_us() const { return uint64_t(std::llround(s_.image().config.ts * 1e6)); }

  /// A second DriveMaster, brought up on its own simulated drives, then cut off (a null bus): the
  /// DriveMaster part replays the run's drive frames into it.
  void bring_up_probe() {
    probe_bus_.inner = &probe_platform_->controller_bus();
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
      for (int i = 0; i < kDrives; ++i) probe_->set_leg_velocity(i, 0.0);
      probe_->send_commands_and_sync(t);
      if (probe_->state() == MasterState::Operational) ++operational;
    }
    if (operational < 50) throw std::runtime_error("the probe DriveMaster did not become operational");
    probe_bus_.inner = nullptr;
    probe_now_ = t;
    // The probe's network, drives configured (their acceptance filters set) and never stepped again,
    // with a supervisor node as in the run: the bus part sends and receives the run's frames on it.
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
    const uint8_t first_node = s_.image().config.node_id[0];
    CanFrame f;
    auto drain = [&] {
      for (int i = 0; i < kDrives; ++i) {
        while (b.drive_endpoint(i).receive(&f) == hal::CanResult::Ok) {
        }
      }
      while (bus_supervisor_->receive(&f) == hal::CanResult::Ok) {
      }
    };
    auto fill = [&](size_t first, size_t last) {
      while (app.receive(&f) == hal::CanResult::Ok) {
      }
      for (size_t j = first; j < last; ++j) {
        const Record& r = rec(idx[j]);
        for (uint32_t i = 0; i < r.frame_count; ++i) {
          const CanFrame& d = s_.frames()[r.frame_begin + i];
          const int drive = int(d.id & 0x7F) - int(first_node);
          if (drive >= 0 && drive < kDrives) b.drive_endpoint(drive).send(d);
        }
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
          CALLGRIND_TOGGLE_COLLECT;
          for (size_t j = first; j < first + kBusBatch; ++j) g_sink = cycle(idx[j]);
          CALLGRIND_TOGGLE_COLLECT;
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
    if (callgrind_) dump(format("bus/%s n=%zu t=%zu", phase, batches * kBusBatch, batches));
  }

  template <class F>
  void part(std::map<std::string, Measurement>& out, const char* name, const char* phase,
            const std::vector<size_t>& idx, F&& body) {
    if (!o_.selected(name) || idx.empty()) return;
    Measurement& m = out[name];
    m.calls = idx.size();
    if (callgrind_) {
      CALLGRIND_TOGGLE_COLLECT;
      for (size_t k : idx) g_sink = body(k);
      CALLGRIND_TOGGLE_COLLECT;
      dump(format("%s/%s n=%zu t=1", name, phase, idx.size()));
      return;
    }
    for (size_t k : idx) g_sink = body(k);  // warm-up
    // Timed in batches of kBatch consecutive calls (one clock reading costs more than the smallest
    // parts): a sample is a batch's time per call.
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
  Geometry<float> geometry_;
  ControllerSettings<float> settings_;
  PiController<float> pi_[kAxes];
  std::vector<size_t> measured_[3], all_[3];
  std::vector<Matrix6<float>> jacobians_;
  std::vector<CanFrame> heartbeat_frames_;
  std::unique_ptr<sim::SimulatedPlatform> probe_platform_;
  SwitchBus probe_bus_;
  sim::SimCanEndpoint* bus_supervisor_ = nullptr;
  std::unique_ptr<DriveMaster> probe_;
  uint64_t probe_now_ = 0;
  double overhead_ns_ = 0;
};

// ---- callgrind ----------------------------------------------------------------------------------

std::string find_in_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::string p = path != nullptr ? path : "/usr/bin:/bin";
  size_t start = 0;
  while (start <= p.size()) {
    const size_t end = std::min(p.find(':', start), p.size());
    const std::string candidate = p.substr(start, end - start) + "/" + program;
    if (end > start && access(candidate.c_str(), X_OK) == 0) return candidate;
    start = end + 1;
  }
  return "";
}

std::string self_path() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return "";
  buf[n] = 0;
  return buf;
}

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// Instructions per call of every dumped region ("part/phase" → Ir / n), or an error message.
struct Instructions {
  std::map<std::string, double> per_call;
  std::map<std::string, size_t> calls;
  double toggle_pair = 0;  ///< Ir of one pair of collection toggles (subtracted from the whole cycles)
  std::string error;
  double seconds = 0;
};

Instructions run_callgrind(const Options& o) {
  Instructions out;
  const std::string valgrind = find_in_path("valgrind");
  if (valgrind.empty()) {
    out.error = "valgrind is not installed (Debian package valgrind)";
    return out;
  }
  if (!kHaveCallgrindHeader) {
    out.error = "built without <valgrind/callgrind.h> (install valgrind, re-run cmake, rebuild)";
    return out;
  }
  const std::string self = self_path();
  char dir_template[] = "/tmp/sixdof-bench-cycle-XXXXXX";
  if (self.empty() || mkdtemp(dir_template) == nullptr) {
    out.error = "no executable path or no temporary directory";
    return out;
  }
  const std::string dir = dir_template;
  std::string cmd = quoted(valgrind) +
                    " --tool=callgrind --instr-atstart=no --collect-atstart=no --dump-line=no"
                    " --callgrind-out-file=" +
                    quoted(dir + "/cg.out") + " --log-file=" + quoted(dir + "/valgrind.log") + " " + quoted(self) +
                    " --callgrind-child --cycles " + std::to_string(o.cycles);
  for (const std::string& p : o.parts) cmd += " --part " + quoted(p);
  cmd += " >" + quoted(dir + "/child.txt") + " 2>&1";
  const auto t0 = SteadyClock::now();
  const int rc = std::system(cmd.c_str());
  out.seconds = std::chrono::duration<double>(SteadyClock::now() - t0).count();
  if (rc == -1 || !WIFEXITED(rc) || WEXITSTATUS(rc) != 0) {
    std::ifstream child(dir + "/child.txt");
    std::string line, last;
    while (std::getline(child, line)) last = line;
    out.error = format("the callgrind run failed (status %d): %s (files kept in %s)", rc, last.c_str(), dir.c_str());
    return out;
  }
  const std::string prefix = "desc: Trigger: Client Request: ";
  struct Region {
    double ir, n, toggles;
  };
  std::map<std::string, Region> regions;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("cg.out", 0) != 0) continue;
    std::ifstream f(entry.path());
    std::string line, region;
    double ir = -1;
    while (std::getline(f, line)) {
      if (line.rfind(prefix, 0) == 0) region = line.substr(prefix.size());
      if (line.rfind("summary: ", 0) == 0 || line.rfind("totals: ", 0) == 0)
        ir = std::atof(line.c_str() + line.find(' '));
    }
    // "NAME n=CALLS t=TOGGLE_PAIRS"
    const size_t at_n = region.rfind(" n="), at_t = region.rfind(" t=");
    if (region.empty() || at_n == std::string::npos || at_t == std::string::npos || at_t < at_n || ir < 0) continue;
    const size_t n = size_t(std::atoll(region.c_str() + at_n + 3));
    const double toggles = std::atof(region.c_str() + at_t + 3);
    const std::string what = region.substr(0, at_n);
    if (n == 0) continue;
    if (what == "calibrate") {
      out.toggle_pair = ir / double(n);
    } else {
      regions[what] = {ir, double(n), toggles};
      out.calls[what] = n;
    }
  }
  for (const auto& [what, r] : regions) out.per_call[what] = (r.ir - r.toggles * out.toggle_pair) / r.n;
  if (out.per_call.empty()) {
    out.error = "the callgrind run wrote no dumps (files kept in " + dir + ")";
    return out;
  }
  std::filesystem::remove_all(dir);
  return out;
}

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
    {"fk", "FK warm start (float, from the last pose)"},
    {"jacobian", "Jacobian + LU factor + pose-rate solve"},
    {"reference", "reference sample (Trajectory::at)"},
    {"mpc", "MPC: 6 x (window + gain row + eq. 15)"},
    {"pi", "PI: 6 x PiController::step"},
    {"legs", "leg velocities (J * Vr, drive limit)"},
    {"master", "DriveMaster: frames, poll, RPDOs + SYNC"},
    {"encode", "protocol: encode the 6 telemetry frames"},
    {"decode", "protocol: decode 1 command (heartbeat)"},
    {"bus", "simulated CAN: the App's receives + sends"},
};

void report(const Scenario& s, const Parts& parts, const std::map<std::string, Measurement> (&m)[2],
            const Instructions& ins, bool have_ins, int passes) {
  const FirmwareConfig& c = s.image().config;
  const double divider = c.telemetry_divider > 0 ? c.telemetry_divider : 1;
  const Phase phases[3] = {Phase::Mpc, Phase::Pi, Phase::Stream};
  auto ir = [&](const std::string& k) {
    if (!have_ins) return double(NAN);
    const auto it = ins.per_call.find(k);
    return it == ins.per_call.end() ? double(NAN) : it->second;
  };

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
                num(ir(std::string("cycle/") + key(p))).c_str());
  }
  std::printf("  per cycle (MPC / PI / stream): FK iterations %.2f / %.2f / %.2f, drive frames received\n",
              fk_iterations[0], fk_iterations[1], fk_iterations[2]);
  std::printf("  %.2f / %.2f / %.2f, command frames received %.3f / %.3f / %.3f (heartbeats; the stream's\n",
              frames_per_cycle[0], frames_per_cycle[1], frames_per_cycle[2], commands_per_cycle[0],
              commands_per_cycle[1], commands_per_cycle[2]);
  std::printf("  set-point pairs).\n\n");

  std::printf("Parts in isolation, replayed on the run's own cycles (ns per call: batches of %zu calls, %d passes)\n",
              kBatch, passes);
  print_rule(format("  %-42s | %8s %7s %8s | %8s %7s %8s", "part", "MPC mean", "median", "Ir/call", "PI mean", "median",
                    "Ir/call"));
  double sum_ns[2] = {0, 0}, sum_ir[2] = {0, 0};
  bool complete_ns[2] = {true, true}, complete_ir[2] = {have_ins, have_ins};
  for (const PartRow& row : kRows) {
    const std::string name = row.key;
    std::string line = format("  %-42s |", row.label);
    for (int i = 0; i < 2; ++i) {
      const auto it = m[i].find(name);
      Stats st;
      if (it != m[i].end()) st = stats_of(it->second.ns);
      const double instr = ir(name + "/" + key(phases[i]));
      line += format(" %8s %7s %8s%s", num(st.mean).c_str(), num(st.median).c_str(), num(instr).c_str(),
                     i == 0 ? " |" : "");
      if ((i == 0 && name == "pi") || (i == 1 && name == "mpc")) continue;
      // One cycle's share: telemetry goes out every telemetry_divider-th cycle; a decode per command frame.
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
  std::printf("Sum of the parts per cycle vs the whole cycle (medians: the whole cycle's mean carries the VM's\n");
  std::printf("preemptions; encode counts 1/%g, telemetry going out every %gth cycle; decode x command frames)\n",
              divider, divider);
  print_rule(format("  %-42s | %8s %9s | %8s %9s", "", "MPC ns", "Ir", "PI ns", "Ir"));
  const char* what[4] = {"sum of the parts", "whole cycle, in the run", "rest (whole - parts)", "parts / whole"};
  for (int row = 0; row < 4; ++row) {
    std::string line = format("  %-42s |", what[row]);
    for (int i = 0; i < 2; ++i) {
      const double wn = whole[i].median, wi = ir(std::string("cycle/") + key(phases[i]));
      const double sn = complete_ns[i] ? sum_ns[i] : NAN, si = complete_ir[i] ? sum_ir[i] : NAN;
      const double vn = row == 0 ? sn : row == 1 ? wn : row == 2 ? wn - sn : 100 * sn / wn;
      const double vi = row == 0 ? si : row == 1 ? wi : row == 2 ? wi - si : 100 * si / wi;
      line += row < 3 ? format(" %8s %9s", num(vn).c_str(), num(vi).c_str())
                      : format(" %7s%% %8s%%", num(vn).c_str(), num(vi).c_str());
      if (i == 0) line += " |";
    }
    std::printf("%s\n", line.c_str());
  }
  std::printf("  rest = what no part covers: the App's metered bus, classify() of every received frame, the\n");
  std::printf("  supervisor, progress tracking (in position?), Status fields and bus load, statistics; in ns\n");
  std::printf("  also the cache and branch-predictor misses of the real cycle (the simulator runs in between).\n");
  std::printf("  The simulated CAN part is the port's, not the firmware's: with latency 0, SimCanEndpoint::send\n");
  std::printf("  queues each frame at every node that accepts it, inside the App's send (a bxCAN port writes a\n");
  std::printf("  mailbox instead).\n\n");

  if (have_ins) {
    const double per_cycle_protocol = ir("encode/mpc") / divider + commands_per_cycle[0] * ir("decode/mpc");
    const double design = ir("fk/mpc") + ir("reference/mpc") + ir("mpc/mpc") + ir("jacobian/mpc") + per_cycle_protocol;
    std::printf("  Ir = instructions executed on this host (x86-64, callgrind), not Cortex-M4F instructions. DESIGN\n");
    std::printf("  section 8's row (<= 8,000 Cortex-M4F instructions for FK + 6 MPC axes + Jacobian + protocol):\n");
    std::printf("  here FK + reference + MPC + Jacobian + protocol share = %s x86-64 Ir per MPC cycle; the App's\n",
                num(design).c_str());
    std::printf("  whole cycle without the simulated CAN (the port's) = %s Ir with MPC, %s with PI.\n",
                num(ir("cycle/mpc") - ir("bus/mpc")).c_str(), num(ir("cycle/pi") - ir("bus/pi")).c_str());
    std::printf("  The whole-cycle Ir have %.0f Ir of the two collection toggles per cycle subtracted; the callgrind\n",
                ins.toggle_pair);
    auto calls = [&](const char* k) { return ins.calls.count(k) ? ins.calls.at(k) : size_t(0); };
    std::printf(
        "  run (%.1f s) repeats the same deterministic scenario (measured cycles: MPC %zu, PI %zu, stream %zu).\n",
        ins.seconds, calls("cycle/mpc"), calls("cycle/pi"), calls("cycle/stream"));
  } else {
    std::printf("  Instructions (Ir) unavailable: %s.\n", ins.error.c_str());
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

  std::printf("sixdof-bench-cycle: the cost of one control cycle of the firmware App on this host (issue 4)\n");
  std::printf("  build: g++ %s, %s, CXXFLAGS \"%s\", build dir %s\n", __VERSION__, SIXDOF_BUILD_TYPE, SIXDOF_CXX_FLAGS,
              SIXDOF_BINARY_DIR);
  const double load = load_average();
  std::printf("  host: %s, %u hardware threads, load average %.2f%s\n", cpu_model().c_str(),
              std::thread::hardware_concurrency(), load,
              load > 0.5 ? " (other work shares the cores: ns vary, Ir do not)" : "");
  Scenario s(o, false);
  std::printf("  App: default_image() (firmware/generated), ts = %g ms, telemetry every %d cycles; on the\n",
              s.image().config.ts * 1e3, int(s.image().config.telemetry_divider));
  std::printf("  SimulatedPlatform (6 CiA 402 drives, plant, 1 Mbit/s in-memory CAN) with a supervisor node\n");
  std::printf("  sending a heartbeat every %d ms. Boot to Idle, arm; moves home+A <-> home-A (all six axes,\n",
              int(kHeartbeatPeriodUs / 1000));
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
  std::printf("  run: %.1f s simulated in %llu cycles, %d MPC moves, %d PI moves; App stats: %u cycles, %u FK cold\n",
              double(s.simulated_us()) * 1e-6, static_cast<unsigned long long>(s.cycles_run()),
              s.moves_made(Phase::Mpc), s.moves_made(Phase::Pi), s.app().stats().cycles,
              s.app().stats().fk_cold_starts);
  std::printf("  starts, %u rejected commands, %u telemetry errors, bus load %.1f %%.\n", s.app().stats().rejected,
              s.app().stats().telemetry_errors, 100.0 * s.app().stats().bus_load);
  std::printf("  replay vs run (cycles that differ, should all be 0): FK %d, Jacobian %d (max |d pose rate| %.1e),\n",
              x.fk, x.jacobian, double(x.pose_rate_error));
  std::printf("  reference %d, MPC %d, leg velocities %d; replayed DriveMaster still operational: %s.\n\n", x.reference,
              x.mpc, x.legs, probe_ok ? "yes" : "NO");

  Instructions ins;
  bool have_ins = false;
  if (o.no_callgrind) {
    ins.error = "--no-callgrind";
  } else {
    std::fflush(stdout);
    ins = run_callgrind(o);
    have_ins = ins.error.empty();
  }
  report(s, parts, m, ins, have_ins, o.passes);
  std::printf("\ntotal %.1f s\n", std::chrono::duration<double>(SteadyClock::now() - t_start).count());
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
  cli.add_option("--passes", o.passes, "replays of the recorded cycles per isolated part")->check(CLI::Range(1, 1000));
  cli.add_option("--part", parts, "measure only these parts")
      ->check(CLI::IsMember(std::vector<std::string>(std::begin(kParts), std::end(kParts))));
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
