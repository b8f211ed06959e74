// Fault soak (issue 13): one hour of simulated time at 250 Hz of the firmware App with its real image on
// the simulated platform (ports/sim/sim_board.hpp), driven from a seed by random valid and invalid
// commands, streams, dropped, delayed and corrupted frames, drive faults, a drive that goes mute, lost
// drive heartbeats and TPDOs, controller bus-off, E-stops, supervisor-heartbeat losses and resets; with
// invariants checked every cycle:
//   1. no motion command outside Running / Homing / Stopping: an RPDO with a velocity other than 0 was sent
//      in a cycle whose state (after the tick) was one of them, or in Idle, which holds its last target
//      (small corrections of a closed loop at rest) with a reference that does not move;
//   2. no set-point outside the limits: every RPDO velocity within [motion] max_leg_velocity, every
//      reference inside the command box (home ± workspace_half_range) while Running;
//   3. every fault latched with a reason (supervisor reason and App fault code not None), and reported in
//      Status once the bus carries frames again;
//   4. every leg at rest (plant velocity 0) within kAtRestAfterS of a latched Fault or EStop;
//   5. recovery: once the injected faults are cleared, ResetFault brings it back to Idle within
//      kRecoveryS;
//   6. no allocation after launch (the executable is linked with --wrap=malloc,calloc,realloc).
// It prints the seed and the simulated time of a failure, so the run replays:
//   SIXDOF_SOAK_SEED=7 SIXDOF_SOAK_SECONDS=3600 build/host/tests/integration_fault_soak
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "firmware/canopen.hpp"
#include "firmware/default_image.hpp"
#include "platform/little_endian.hpp"
#include "ports/sim/sim_board.hpp"
#include "tests/support/allocation_counter.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;
using protocol::ModeCommandCode;

namespace {

constexpr double kAtRestAfterS = 0.5;   ///< a latched fault's legs at rest within this (README fault table: ~0.1 s)
constexpr double kRecoveryS = 15.0;     ///< ResetFault to Idle: bring-up and homing from anywhere
constexpr double kFaultLatchedS = 1.0;  ///< how long a latched fault is left alone before it is cleared

bool moving_state(SupervisorState s) {
  return s == SupervisorState::Running || s == SupervisorState::Homing || s == SupervisorState::Stopping;
}
bool latched_state(SupervisorState s) { return s == SupervisorState::Fault || s == SupervisorState::EStop; }

long env_long(const char* name, long fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::strtol(v, nullptr, 10) : fallback;
}

/// SIXDOF_SOAK_LOG=1: the App's transitions on stdout, to follow a failing seed.
struct PrintLog final : hal::LogSink {
  void log(const hal::LogEvent& e) override {
    std::printf("  %10.3f s  %s: %s -> %s (%s) %s %s node %d\n", double(e.time_us) * 1e-6, e.source, e.from, e.to,
                e.reason, e.detail_name, e.detail, int(e.node));
  }
};

/// The soak: the board, the injected faults and the invariants. Fixed storage only.
class Soak final : private sim::SimBoard::Listener {
 public:
  explicit Soak(uint64_t seed) : board_(default_image()), rng_(seed), seed_(seed) { board_.set_listener(this); }

  /// Runs `seconds` of simulated time; false (with the reason in failure()) at the first broken invariant.
  bool run(double seconds) {
    home_ = board_.geometry().home;
    static PrintLog print;
    board_.launch(home_, env_long("SIXDOF_SOAK_LOG", 0) != 0 ? &print : nullptr);
    if (!until([this] { return state() == SupervisorState::Idle; }, kRecoveryS)) return fail("no Idle after launch");
    allocations_at_start_ = test::allocations();
    const uint64_t end = board_.now() + uint64_t(seconds * 1e6);
    while (board_.now() < end) {
      inject();
      if (!step()) return false;
      if (latched_state(state()) && !recover()) return false;
    }
    if (test::allocations() != allocations_at_start_) return fail("the cycle allocated");
    return true;
  }

  const char* failure() const { return failure_; }
  long faults() const { return faults_; }
  long commands() const { return commands_; }
  long recoveries() const { return recoveries_; }
  long moves_done() const { return moves_done_; }

 private:
  SupervisorState state() const { return board_.app().supervisor().state(); }
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  bool chance(double per_second) { return uniform(0, 1) < per_second * double(board_.period_us()) * 1e-6; }
  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }

  bool fail(const char* what) {
    std::snprintf(failure_, sizeof failure_,
                  "seed %" PRIu64
                  ", t = %.3f s: %s (state %s, reason %s, fault code %d, master %s on leg %d, "
                  "detail 0x%" PRIx32 "); replay: SIXDOF_SOAK_SEED=%" PRIu64 " SIXDOF_SOAK_SECONDS=%.0f",
                  seed_, double(board_.now()) * 1e-6, what, to_string(state()),
                  to_string(board_.app().supervisor().reason()), int(board_.app().fault_code()),
                  to_string(board_.app().master().fault().fault), int(board_.app().master().fault().drive),
                  board_.app().master().fault().detail, seed_, double(board_.now()) * 1e-6 + 1);
    return false;
  }

  /// One period and the per-cycle invariants (1, 2, 4).
  bool step() {
    rpdo_moving_ = false;
    rpdo_over_limit_ = false;
    board_.cycle();
    const SupervisorState s = state();
    // Frames reach the supervisor at most one period late (the latency stays below a period): the RPDOs
    // it heard now were sent in this tick or the last.
    // Idle holds its last target (a closed loop at rest: small corrections), with a reference that stays put.
    idle_cycles_ = s == SupervisorState::Idle ? idle_cycles_ + 1 : 0;
    const bool may_move = moving_state(s) || s == SupervisorState::Idle;
    if (rpdo_moving_ && !may_move && !previous_may_move_)
      return fail("motion commanded outside Running, Homing, Stopping and Idle's hold");
    previous_may_move_ = may_move;
    // From the third Idle tick: the first may still carry the last reference of the move or the stop.
    if (idle_cycles_ >= 3) {
      const CycleResult<float>& r = board_.app().last_cycle();
      if (r.reference_rate.cwiseAbs().maxCoeff() != 0.0f || r.reference != idle_reference_)
        return fail("Idle moved its reference");
    }
    if (s == SupervisorState::Idle) idle_reference_ = board_.app().last_cycle().reference;
    if (rpdo_over_limit_) return fail("an RPDO velocity beyond max_leg_velocity");
    const FirmwareConfig& c = board_.image().config;
    if (s == SupervisorState::Running) {
      const Vector6<float>& r = board_.app().last_cycle().reference;
      for (int i = 0; i < 6; ++i) {
        if (std::fabs(double(r(i)) - home_(i)) > double(c.workspace_half_range[i]) * 1.0001 + 1e-6)
          return fail("a reference outside the command box");
      }
    }
    if (latched_state(s)) {
      if (!latched_state(previous_state_)) {
        latched_at_ = board_.now();
        ++faults_;
      }
      if (board_.app().supervisor().reason() == Reason::None || board_.app().fault_code() == protocol::FaultCode::None)
        return fail("a latched state without its reason or fault code");
      if (double(board_.now() - latched_at_) * 1e-6 > kAtRestAfterS &&
          board_.platform().plant().velocities().cwiseAbs().maxCoeff() > 1e-9)
        return fail("a leg still moving after a latched fault");
    }
    if (previous_state_ == SupervisorState::Running && s == SupervisorState::Idle) ++moves_done_;
    previous_state_ = s;
    if (streaming_ > 0) stream_next();
    return true;
  }

  template <class Done>
  bool until(Done done, double seconds) {
    const uint64_t end = board_.now() + uint64_t(seconds * 1e6);
    while (board_.now() < end) {
      if (!step()) return false;
      if (done()) return true;
    }
    return false;
  }

  bool run_for(double seconds) {
    return until([] { return false; }, seconds) || failure_[0] == '\0';
  }

  /// A latched fault: left alone, then every injected fault cleared, its Status checked (3) and a reset
  /// that must bring it back (5).
  bool recover() {
    if (!run_for(kFaultLatchedS)) return false;
    clear_injections();
    if (!run_for(0.3)) return false;  // the bus carries Status again
    if (!latched_state(state())) return fail("a fault that did not stay latched");
    if (board_.supervisor().statuses() == 0 || board_.supervisor().last_status().fault != board_.app().fault_code())
      return fail("the latched fault is not the one Status reports");
    board_.supervisor().send(board_.supervisor().mode_frame(ModeCommandCode::ResetFault));
    note("cleared, ResetFault");
    ++recoveries_;
    if (!until([this] { return state() == SupervisorState::Idle; }, kRecoveryS))
      return fail("no Idle within the recovery time after ResetFault");
    return true;
  }

  void clear_injections() {
    note("clear");
    sim::SimCanNetwork& n = board_.platform().network();
    n.set_drop_probability(0);
    n.set_corrupt_probability(0);
    n.set_latency_us(0);
    for (int i = 0; i < 6; ++i) {
      sim::Cia402Drive& d = board_.platform().drive(i);
      d.drop_tpdo(false);
      d.set_heartbeat_producer(true);
      d.set_silent(false);
    }
    board_.supervisor().heartbeat = true;
    if (board_.platform().controller_endpoint().status().state == hal::CanBusState::BusOff)
      board_.platform().controller_endpoint().recover();
    streaming_ = 0;
    bus_fault_until_ = supervisor_off_until_ = 0;
  }

  /// This period's random events (each at its rate per second of simulated time).
  void inject() {
    const uint64_t now = board_.now();
    sim::SimCanNetwork& n = board_.platform().network();
    if (bus_fault_until_ != 0 && now >= bus_fault_until_) {
      n.set_drop_probability(0);
      n.set_corrupt_probability(0);
      n.set_latency_us(0);
      bus_fault_until_ = 0;
    }
    if (supervisor_off_until_ != 0 && now >= supervisor_off_until_) {
      board_.supervisor().heartbeat = true;
      supervisor_off_until_ = 0;
    }
    if (chance(3.0)) command();
    if (chance(0.05) && bus_fault_until_ == 0) {  // a noisy stretch of bus: drops, corruption, latency
      n.set_drop_probability(uniform(0, 0.2));
      n.set_corrupt_probability(uniform(0, 0.05));
      n.set_latency_us(uint32_t(uniform(0, double(board_.period_us()) * 0.75)));
      bus_fault_until_ = now + uint64_t(uniform(0.02, 0.5) * 1e6);
    }
    if (chance(0.03)) {  // a drive misbehaves
      sim::Cia402Drive& d = board_.platform().drive(pick(6));
      const int kind = pick(5);
      note(kind == 0   ? "drive EMCY"
           : kind == 1 ? "drive TPDO off"
           : kind == 2 ? "drive heartbeat off"
           : kind == 3 ? "drive local quick stop"
                       : "drive silent",
           int(&d - &board_.platform().drive(0)));
      switch (kind) {
        case 0:
          d.inject_fault(uint16_t(0x2310 + pick(16)));
          break;
        case 1:
          d.drop_tpdo(true);
          break;
        case 2:
          d.set_heartbeat_producer(false);
          break;
        case 3:
          d.local_quick_stop();
          break;
        default:
          d.set_silent(true);
          break;  // the drive is missing
      }
    }
    if (chance(0.01)) {
      note("bus-off");
      board_.platform().controller_endpoint().force_bus_off();
    }
    if (chance(0.02) && supervisor_off_until_ == 0) {
      board_.supervisor().heartbeat = false;
      supervisor_off_until_ = now + uint64_t(uniform(0.05, 1.0) * 1e6);
    }
    if (chance(0.01)) {
      hal::CanFrame estop;
      estop.id = protocol::kIdEStop;
      board_.supervisor().send(estop);
    }
  }

  /// A random command from the supervising computer: valid, out of range, or malformed.
  void command() {
    ++commands_;
    sim::SupervisorNode& s = board_.supervisor();
    const FirmwareConfig& c = board_.image().config;
    switch (pick(8)) {
      case 0:
        s.send(s.mode_frame(ModeCommandCode::Arm));
        break;
      case 1:
        s.send(s.mode_frame(ModeCommandCode(1 + pick(6))));
        break;
      case 2:
      case 3: {  // a move: inside the command box (mostly) or beyond it by up to half its size
        const double reach = pick(4) == 0 ? 1.5 : 0.9;
        const uint8_t id = uint8_t(pick(256));
        s.send(protocol::MoveTargetPosition{float(home_(0) + uniform(-reach, reach) * c.workspace_half_range[0]),
                                            float(home_(1) + uniform(-reach, reach) * c.workspace_half_range[1]),
                                            float(home_(2) + uniform(-reach, reach) * c.workspace_half_range[2]), id});
        s.send(protocol::MoveTargetOrientation{float(home_(3) + uniform(-reach, reach) * c.workspace_half_range[3]),
                                               float(home_(4) + uniform(-reach, reach) * c.workspace_half_range[4]),
                                               float(home_(5) + uniform(-reach, reach) * c.workspace_half_range[5]),
                                               id});
        s.send(s.execute_frame(id, float(uniform(-0.2, 1.3)),
                               pick(2) ? protocol::MotionProfile::SCurve : protocol::MotionProfile::Trapezoid));
        break;
      }
      case 4: {  // a stream of 0.1..2 s about home, sometimes leaving the box
        streaming_ = int(uniform(0.1, 2.0) / (double(board_.period_us()) * 1e-6));
        stream_scale_ = pick(3) == 0 ? 1.4 : 0.5;
        break;
      }
      case 5: {  // a frame with random bytes and length on a command identifier
        static const uint32_t ids[] = {
            protocol::kIdStreamSetpointPosition, protocol::kIdStreamSetpointOrientation, protocol::kIdModeCommand,
            protocol::kIdMoveTargetPosition,     protocol::kIdMoveTargetOrientation,     protocol::kIdMoveExecute};
        hal::CanFrame f;
        f.id = ids[pick(6)];
        f.dlc = uint8_t(pick(9));
        for (uint8_t& b : f.data) b = uint8_t(pick(256));
        s.send(f);
        break;
      }
      case 6: {  // a frame on an identifier of no node (0x061..0x07F): ignored by all
        hal::CanFrame f;
        f.id = uint32_t(0x061 + pick(0x1F));
        f.dlc = 8;
        for (uint8_t& b : f.data) b = uint8_t(pick(256));
        s.send(f);
        break;
      }
      default:
        s.send(s.mode_frame(ModeCommandCode::Stop));
        break;
    }
  }

  void stream_next() {
    --streaming_;
    const FirmwareConfig& c = board_.image().config;
    const double t = double(board_.now()) * 1e-6;
    Vector6<float> p;
    for (int i = 0; i < 6; ++i)
      p(i) = float(home_(i) + stream_scale_ * c.workspace_half_range[i] * std::sin(2 * M_PI * 0.5 * t + i));
    board_.supervisor().stream(p, stream_sequence_++);
  }

  // SupervisorNode::Listener: every frame the supervising computer hears (the App's and the drives').
  void on_frame(const hal::CanFrame& f) override {
    if ((f.id & 0x780) != canopen::kRpdo1Base || f.dlc < 6) return;
    const int32_t v = int32_t(get_u32(f.data + 2));
    if (v == 0) return;
    rpdo_moving_ = true;
    const FirmwareConfig& c = board_.image().config;
    const int i = int(f.id - canopen::kRpdo1Base) - c.node_id[0];
    const double limit = double(c.max_leg_velocity) * double(c.counts_per_metre[i >= 0 && i < 6 ? i : 0]);
    if (std::fabs(double(v)) > limit * 1.001 + 1) rpdo_over_limit_ = true;
  }

  sim::SimBoard board_;
  std::mt19937_64 rng_;
  uint64_t seed_;
  Vector6<double> home_;
  Vector6<float> idle_reference_ = Vector6<float>::Zero();
  SupervisorState previous_state_ = SupervisorState::Boot;
  uint64_t latched_at_ = 0, bus_fault_until_ = 0, supervisor_off_until_ = 0;
  int streaming_ = 0, idle_cycles_ = 0;
  double stream_scale_ = 0.5;
  uint8_t stream_sequence_ = 0;
  bool rpdo_moving_ = false, rpdo_over_limit_ = false, previous_may_move_ = false;
  long allocations_at_start_ = 0, faults_ = 0, commands_ = 0, recoveries_ = 0, moves_done_ = 0;
  char failure_[512] = {};
  /// The last events injected, printed with a failure (what led to it).
  struct Event {
    uint64_t t_us;
    const char* what;
    int arg;
  };
  Event events_[24] = {};
  int next_event_ = 0;
  void note(const char* what, int arg = -1) { events_[next_event_++ % 24] = {board_.now(), what, arg}; }

 public:
  void print_drives() {
    for (int i = 0; i < 6; ++i) {
      sim::Cia402Drive& d = board_.platform().drive(i);
      std::printf("  drive %d: statusword 0x%04x error 0x%04x register 0x%02x heartbeat_lost %d\n", i, d.statusword(),
                  d.error_code(), d.error_register(), int(d.heartbeat_lost()));
    }
  }
  void print_events() const {
    for (int k = 0; k < 24; ++k) {
      const Event& e = events_[(next_event_ + k) % 24];
      if (e.what != nullptr) std::printf("  %10.3f s  %s %d\n", double(e.t_us) * 1e-6, e.what, e.arg);
    }
  }
};

}  // namespace

TEST_GROUP(FaultSoak){};

TEST(FaultSoak, AnHourOfRandomCommandsAndFaultsKeepsEveryInvariant) {
  const uint64_t seed = uint64_t(env_long("SIXDOF_SOAK_SEED", 1));
  const double seconds = double(env_long("SIXDOF_SOAK_SECONDS", 3600));
  static Soak soak(seed);  // large: the App and the simulated platform
  const bool ok = soak.run(seconds);
  std::printf("\nfault soak: seed %" PRIu64
              ", %.0f s simulated: %ld commands, %ld latched faults, %ld resets, "
              "%ld moves done\n",
              seed, seconds, soak.commands(), soak.faults(), soak.recoveries(), soak.moves_done());
  if (!ok) soak.print_events();
  if (!ok) soak.print_drives();
  CHECK_TRUE_TEXT(ok, soak.failure());
  // The soak exercised what it is for: faults latched and recovered, moves completed between them.
  CHECK_TRUE(soak.faults() > 20);
  CHECK_TRUE(soak.recoveries() > 20);
  CHECK_TRUE(soak.moves_done() > 20);
}
