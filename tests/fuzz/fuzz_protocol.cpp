// The command decoder (firmware/protocol) and the App (firmware/app.hpp) on the simulated platform
// (ports/sim/sim_board.hpp) fed arbitrary frames on the command identifiers (DESIGN §6, sixdof.dbc). The
// board is brought up to Idle at home once, and every input starts from a copy of that state (the sim
// board is heap-free and self-contained, so its bytes restored at the same address are that state). The
// input is a sequence of records [identifier choice, dlc, 8 data bytes, periods]: the frame goes out
// from the supervising computer, then that many 4 ms control periods run (choice 9 switches the
// supervisor's heartbeat instead). Checked every period:
//   - no RPDO with a velocity other than 0 unless the supervisor allows motion (Homing, Idle's hold at
//     the pose, Running, Stopping: Supervisor::motion_allowed) in this period or the last one (a frame
//     reaches the supervisor's side at most one period late);
//   - every RPDO velocity within [motion] max_leg_velocity, every reference inside the command box (home
//     ± workspace_half_range) while Running;
//   - a latched Fault or EStop has its reason and fault code;
//   - the decoder gives finite values for every frame it accepts.
#include <cmath>
#include <cstring>
#include <new>

#include "firmware/canopen.hpp"
#include "firmware/default_image.hpp"
#include "platform/little_endian.hpp"
#include "ports/sim/sim_board.hpp"
#include "tests/fuzz/fuzz_input.hpp"

namespace {

using namespace sixdof;

struct Watch final : sim::SimBoard::Listener {
  const FirmwareConfig* config = nullptr;
  bool moving = false, over_limit = false;
  void on_frame(const hal::CanFrame& f) override {
    if ((f.id & 0x780) != canopen::kRpdo1Base || f.dlc < 6) return;
    const int32_t v = int32_t(get_u32(f.data + 2));
    if (v == 0) return;
    moving = true;
    const int leg = int(f.id - canopen::kRpdo1Base) - config->node_id[0];
    const double limit =
        double(config->max_leg_velocity) * double(config->counts_per_metre[leg >= 0 && leg < 6 ? leg : 0]);
    if (std::fabs(double(v)) > limit * 1.001 + 1) over_limit = true;
  }
};

Watch watch;
alignas(sim::SimBoard) unsigned char board_bytes[sizeof(sim::SimBoard)];
alignas(sim::SimBoard) unsigned char idle_bytes[sizeof(sim::SimBoard)];

sim::SimBoard& board() { return *std::launder(reinterpret_cast<sim::SimBoard*>(board_bytes)); }

/// The board at Idle at home, kept in idle_bytes.
void bring_up() {
  sim::SimBoard* b = new (board_bytes) sim::SimBoard(default_image());
  watch.config = &b->image().config;
  b->set_listener(&watch);
  b->launch(b->geometry().home);
  for (int i = 0; i < 5000 && b->app().supervisor().state() != SupervisorState::Idle; ++i) b->cycle();
  fuzz::check(b->app().supervisor().state() == SupervisorState::Idle, "the board did not reach Idle");
  std::memcpy(idle_bytes, board_bytes, sizeof board_bytes);
}

/// Decodes the frame as the App's command session would, and checks what is accepted is finite.
void check_decoder(const hal::CanFrame& f) {
  using namespace protocol;
  switch (classify(f)) {
    case MessageKind::StreamSetpointPosition: {
      StreamSetpointPosition m;
      if (decode(f, &m) == Result::Ok)
        fuzz::check(std::isfinite(m.x) && std::isfinite(m.y) && std::isfinite(m.z), "a decoded non-finite value");
      break;
    }
    case MessageKind::MoveExecute: {
      MoveExecute m;
      if (decode(f, &m) == Result::Ok)
        fuzz::check(m.velocity_scale > 0 && m.velocity_scale <= 1 && m.acceleration_scale > 0 &&
                        m.acceleration_scale <= 1 && m.jerk_scale > 0 && m.jerk_scale <= 1,
                    "a decoded limit scale outside (0, 1]");
      break;
    }
    case MessageKind::ModeCommand: {
      ModeCommand m;
      if (decode(f, &m) == Result::Ok)
        fuzz::check(uint8_t(m.command) >= 1 && uint8_t(m.command) <= 6, "a decoded mode outside its table");
      break;
    }
    default:
      break;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool up = (bring_up(), true);
  (void)up;
  std::memcpy(board_bytes, idle_bytes, sizeof board_bytes);
  sim::SimBoard& b = board();
  const FirmwareConfig& c = b.image().config;
  const Vector6<double> home = b.geometry().home;
  static const uint32_t kIds[] = {protocol::kIdEStop,
                                  protocol::kIdStreamSetpointPosition,
                                  protocol::kIdStreamSetpointOrientation,
                                  protocol::kIdSupervisorHeartbeat,
                                  protocol::kIdModeCommand,
                                  protocol::kIdMoveTargetPosition,
                                  protocol::kIdMoveTargetOrientation,
                                  protocol::kIdMoveExecute,
                                  0x061};  // no node's
  fuzz::FuzzInput in(data, size);
  bool previous_may_move = true;
  while (!in.empty()) {
    const uint8_t choice = in.u8() % 10;
    hal::CanFrame f;
    f.dlc = uint8_t(in.u8() % 9);
    in.bytes(f.data, 8);
    const int periods = in.u8() % 64;
    if (choice == 9) {
      b.supervisor().heartbeat = !b.supervisor().heartbeat;
    } else {
      f.id = kIds[choice];
      check_decoder(f);
      b.supervisor().send(f);
    }
    for (int p = 0; p < periods; ++p) {
      watch.moving = watch.over_limit = false;
      b.cycle();
      const Supervisor& s = b.app().supervisor();
      const bool may_move = s.motion_allowed();
      fuzz::check(!watch.moving || may_move || previous_may_move,
                  "motion commanded outside Homing, Idle's hold, Running and Stopping");
      previous_may_move = may_move;
      fuzz::check(!watch.over_limit, "an RPDO velocity beyond max_leg_velocity");
      if (s.state() == SupervisorState::Running) {
        const Vector6<float>& r = b.app().last_cycle().reference;
        for (int i = 0; i < 6; ++i)
          fuzz::check(std::fabs(double(r(i)) - home(i)) <= double(c.workspace_half_range[i]) * 1.0001 + 1e-6,
                      "a reference outside the command box");
      }
      if (s.must_halt())
        fuzz::check(s.reason() != Reason::None && b.app().fault_code() != protocol::FaultCode::None,
                    "a latched state without its reason or fault code");
    }
  }
  return 0;
}
