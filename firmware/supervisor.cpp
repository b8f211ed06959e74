#include "firmware/supervisor.hpp"

namespace sixdof {

const char* to_string(SupervisorState s) {
  switch (s) {
    case SupervisorState::Boot:
      return "boot";
    case SupervisorState::ConfigureDrives:
      return "configure_drives";
    case SupervisorState::Homing:
      return "homing";
    case SupervisorState::Idle:
      return "idle";
    case SupervisorState::Running:
      return "running";
    case SupervisorState::Stopping:
      return "stopping";
    case SupervisorState::Fault:
      return "fault";
    case SupervisorState::EStop:
      return "estop";
  }
  return "unknown";
}

const char* to_string(Reason r) {
  switch (r) {
    case Reason::None:
      return "none";
    case Reason::PowerOn:
      return "power_on";
    case Reason::GainTableInvalid:
      return "gain_table_invalid";
    case Reason::ConfigurationInvalid:
      return "configuration_invalid";
    case Reason::DrivesReady:
      return "drives_ready";
    case Reason::DriveFault:
      return "drive_fault";
    case Reason::HomingDone:
      return "homing_done";
    case Reason::HomingFailed:
      return "homing_failed";
    case Reason::Armed:
      return "armed";
    case Reason::Disarmed:
      return "disarmed";
    case Reason::MoveStarted:
      return "move_started";
    case Reason::MoveDone:
      return "move_done";
    case Reason::StopCommanded:
      return "stop_commanded";
    case Reason::Stopped:
      return "stopped";
    case Reason::SupervisorHeartbeatLost:
      return "supervisor_heartbeat_lost";
    case Reason::EStopCommanded:
      return "estop_commanded";
    case Reason::FkFailed:
      return "fk_failed";
    case Reason::SingularPose:
      return "singular_pose";
    case Reason::ResetCommanded:
      return "reset_commanded";
    case Reason::StreamTimeout:
      return "stream_timeout";
  }
  return "unknown";
}

void Supervisor::go(SupervisorState to, Reason reason, uint64_t now) {
  last_ = Transition{state_, to, reason, now};
  state_ = to;
  ++count_;
}

bool Supervisor::motion_allowed() const {
  return state_ == SupervisorState::Homing || state_ == SupervisorState::Idle || state_ == SupervisorState::Running ||
         state_ == SupervisorState::Stopping;
}

void Supervisor::boot_checked(bool table_ok, bool config_ok, uint64_t now) {
  if (state_ != SupervisorState::Boot) return;
  fatal_ = !config_ok || !table_ok;
  if (!config_ok) return go(SupervisorState::Fault, Reason::ConfigurationInvalid, now);
  if (!table_ok) return go(SupervisorState::Fault, Reason::GainTableInvalid, now);
  go(SupervisorState::ConfigureDrives, Reason::PowerOn, now);
}

void Supervisor::drives_ready(uint64_t now) {
  if (state_ == SupervisorState::ConfigureDrives) go(SupervisorState::Homing, Reason::DrivesReady, now);
}

void Supervisor::homing_finished(bool ok, uint64_t now) {
  if (state_ != SupervisorState::Homing) return;
  if (ok) {
    go(SupervisorState::Idle, Reason::HomingDone, now);
  } else {
    go(SupervisorState::Fault, Reason::HomingFailed, now);
  }
}

void Supervisor::move_finished(uint64_t now) {
  if (state_ == SupervisorState::Running) go(SupervisorState::Idle, Reason::MoveDone, now);
}

void Supervisor::stopped(uint64_t now) {
  if (state_ == SupervisorState::Stopping) go(SupervisorState::Idle, Reason::Stopped, now);
}

void Supervisor::fault(Reason reason, uint64_t now) {
  if (state_ == SupervisorState::Fault || state_ == SupervisorState::EStop) return;  // the first cause stays
  armed_ = false;
  go(SupervisorState::Fault, reason, now);
}

Refusal Supervisor::arm(uint64_t now) {
  if (must_halt()) return Refusal::Latched;
  if (state_ != SupervisorState::Idle) return Refusal::WrongState;
  if (!armed_) {
    armed_ = true;
    last_ = Transition{state_, state_, Reason::Armed, now};
    ++count_;
  }
  return Refusal::None;
}

Refusal Supervisor::disarm(uint64_t now) {
  if (state_ == SupervisorState::Running) return Refusal::WrongState;  // stop first
  if (armed_) {
    armed_ = false;
    last_ = Transition{state_, state_, Reason::Disarmed, now};
    ++count_;
  }
  return Refusal::None;
}

Refusal Supervisor::start_move(uint64_t now) {
  if (must_halt()) return Refusal::Latched;
  if (!armed_) return Refusal::NotArmed;
  if (state_ != SupervisorState::Idle && state_ != SupervisorState::Running) return Refusal::WrongState;
  go(SupervisorState::Running, Reason::MoveStarted, now);
  return Refusal::None;
}

Refusal Supervisor::stop(uint64_t now, Reason reason) {
  if (state_ == SupervisorState::Running) {
    go(SupervisorState::Stopping, reason, now);
    return Refusal::None;
  }
  return state_ == SupervisorState::Idle || state_ == SupervisorState::Stopping ? Refusal::None : Refusal::WrongState;
}

void Supervisor::estop(uint64_t now) {
  armed_ = false;
  if (state_ != SupervisorState::EStop) go(SupervisorState::EStop, Reason::EStopCommanded, now);
}

Refusal Supervisor::reset(uint64_t now) {
  if (!must_halt()) return Refusal::WrongState;
  if (fatal_) return Refusal::Latched;  // nothing to retry: the image itself is wrong
  go(SupervisorState::ConfigureDrives, Reason::ResetCommanded, now);
  return Refusal::None;
}

}  // namespace sixdof
