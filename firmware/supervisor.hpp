// The supervisor: the controller's top-level state machine (DESIGN §3, §6).
//
//   Boot → ConfigureDrives → Homing → Idle ⇄ Running → Stopping → Idle
//                    any state → Fault (latched) | EStop (latched)
//
// Every transition carries a reason code. Faults and E-stops latch: only a
// reset command leaves them, and only back to ConfigureDrives (the drives are
// brought up again). The supervisor decides; the application acts on
// motion_allowed() and stopping(). No heap, no exceptions.
#pragma once

#include <cstdint>

namespace sixdof {

enum class SupervisorState : uint8_t { Boot, ConfigureDrives, Homing, Idle, Running, Stopping, Fault, EStop };

enum class Reason : uint8_t {
  None,
  PowerOn,
  GainTableInvalid,
  ConfigurationInvalid,
  DrivesReady,
  DriveFault,  ///< the drive master latched a fault (its code says which)
  HomingDone,
  HomingFailed,
  Armed,
  Disarmed,
  MoveStarted,
  MoveDone,
  StopCommanded,
  Stopped,
  SupervisorHeartbeatLost,
  EStopCommanded,
  FkFailed,
  SingularPose,
  ResetCommanded,
  StreamTimeout,  ///< a stream of set-points stopped arriving
};

const char* to_string(SupervisorState s);
const char* to_string(Reason r);

/// Why a command was refused (also the reason codes of CommandAck).
enum class Refusal : uint8_t { None, WrongState, Latched, NotArmed };

struct Transition {
  SupervisorState from = SupervisorState::Boot;
  SupervisorState to = SupervisorState::Boot;
  Reason reason = Reason::None;
  uint64_t time_us = 0;
};

class Supervisor {
 public:
  SupervisorState state() const { return state_; }
  Reason reason() const { return last_.reason; }  ///< why the current state was entered
  const Transition& last_transition() const { return last_; }
  uint32_t transitions() const { return count_; }
  bool armed() const { return armed_; }

  /// The platform may be commanded to move (Homing, Idle with the hold at the pose, Running, Stopping).
  bool motion_allowed() const;
  /// The drives must be stopped now (Fault, EStop) — zero velocity, power stage off.
  bool must_halt() const { return state_ == SupervisorState::Fault || state_ == SupervisorState::EStop; }

  // --- events from the application ---
  void boot_checked(bool table_ok, bool config_ok, uint64_t now);
  void drives_ready(uint64_t now);
  void homing_finished(bool ok, uint64_t now);
  void move_finished(uint64_t now);
  void stopped(uint64_t now);
  void fault(Reason reason, uint64_t now);  ///< latches (FkFailed, SingularPose, DriveFault, heartbeat lost …)

  // --- commands from the supervising computer ---
  Refusal arm(uint64_t now);
  Refusal disarm(uint64_t now);
  Refusal start_move(uint64_t now);
  Refusal stop(uint64_t now, Reason reason = Reason::StopCommanded);
  void estop(uint64_t now);  ///< always accepted
  Refusal reset(uint64_t now);

 private:
  void go(SupervisorState to, Reason reason, uint64_t now);

  SupervisorState state_ = SupervisorState::Boot;
  Transition last_{SupervisorState::Boot, SupervisorState::Boot, Reason::PowerOn, 0};
  uint32_t count_ = 0;
  bool armed_ = false;
  bool fatal_ = false;  ///< the image's gain table or configuration is invalid: no reset helps
};

}  // namespace sixdof
