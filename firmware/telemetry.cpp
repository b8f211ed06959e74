#include "firmware/telemetry.hpp"

namespace sixdof {

using protocol::ControllerState;
using protocol::FaultCode;

hal::CanResult MeteredBus::send(const hal::CanFrame& f) {
  const hal::CanResult r = inner().send(f);
  if (r == hal::CanResult::Ok) bits_ += hal::can_frame_bits(f);
  return r;
}

hal::CanResult MeteredBus::receive(hal::CanFrame* f) {
  const hal::CanResult r = inner().receive(f);
  if (r == hal::CanResult::Ok) bits_ += hal::can_frame_bits(*f);
  return r;
}

uint32_t MeteredBus::take_bits() {
  const uint32_t b = bits_;
  bits_ = 0;
  return b;
}

ControllerState controller_state(const Supervisor& s, bool streaming, bool jogging) {
  switch (s.state()) {
    case SupervisorState::Boot:
      return ControllerState::Boot;
    case SupervisorState::ConfigureDrives:
    case SupervisorState::Homing:
      return ControllerState::Configuring;
    case SupervisorState::Idle:
      return s.armed() ? ControllerState::Armed : ControllerState::Disarmed;
    case SupervisorState::Running:
      return jogging ? ControllerState::Jogging : streaming ? ControllerState::Streaming : ControllerState::Moving;
    case SupervisorState::Stopping:
      return ControllerState::Stopping;
    case SupervisorState::Fault:
      return ControllerState::Fault;
    case SupervisorState::EStop:
      return ControllerState::EStop;
  }
  return ControllerState::Fault;
}

FaultCode fault_code(const Supervisor& s, const DriveMaster& m) {
  if (s.state() == SupervisorState::EStop) return FaultCode::EStop;
  if (s.state() != SupervisorState::Fault) return FaultCode::None;
  switch (s.reason()) {
    case Reason::ConfigurationInvalid:
      return FaultCode::ConfigInvalid;
    case Reason::GainTableInvalid:
      return FaultCode::GainTableInvalid;
    case Reason::SupervisorHeartbeatLost:
      return FaultCode::SupervisorHeartbeatLost;
    case Reason::FkFailed:
      return FaultCode::FkNotConverged;
    case Reason::SingularPose:
      return FaultCode::NearSingularity;
    case Reason::HomingFailed:
      return FaultCode::HomingFailed;
    default:
      break;
  }
  switch (m.fault().fault) {  // Reason::DriveFault: the master says which
    case MasterFault::HeartbeatLost:
      return FaultCode::DriveHeartbeatLost;
    case MasterFault::TpdoMissing:
      return FaultCode::DriveTpdoTimeout;
    case MasterFault::BusOff:
      return FaultCode::BusOff;
    case MasterFault::BusDown:
      return FaultCode::BusDown;
    default:
      return FaultCode::DriveFault;
  }
}

void Telemetry::put(protocol::Result encoded, const hal::CanFrame& f) {
  // Not encoded: a value outside the wire range (a pose beyond ±4 m, ±3.2 rad).
  if (encoded != protocol::Result::Ok || bus_.send(f) != hal::CanResult::Ok) ++errors_;
}

void Telemetry::publish_status(const protocol::Status& status) {
  hal::CanFrame f;
  protocol::Status m = status;
  m.counter = counter_++;
  put(protocol::encode(m, &f), f);
  sent_state_ = status.state;
  sent_fault_ = status.fault;
}

void Telemetry::publish_poses(uint64_t now, uint32_t cycle, const Vector6<float>& pose,
                              const Vector6<float>& reference, const CycleStatistics& stats) {
  hal::CanFrame f;
  const uint8_t tag = uint8_t(cycle);
  const Vector6<float>& p = pose;
  const Vector6<float>& r = reference;
  put(protocol::encode(protocol::PoseActualXY{p(0), p(1), tag}, &f), f);
  put(protocol::encode(protocol::PoseActualZRoll{p(2), p(3), tag}, &f), f);
  put(protocol::encode(protocol::PoseActualPitchYaw{p(4), p(5), tag}, &f), f);
  put(protocol::encode(protocol::PoseReferenceXY{r(0), r(1), tag}, &f), f);
  put(protocol::encode(protocol::PoseReferenceZRoll{r(2), r(3), tag}, &f), f);
  put(protocol::encode(protocol::PoseReferencePitchYaw{r(4), r(5), tag}, &f), f);

  // CycleStats once a second (the DBC's GenMsgCycleTime), with the bus load measured over that second:
  // every frame this node sent or received since the last CycleStats.
  const uint64_t window = now - window_start_us_;
  if (window < kStatsPeriodUs) return;
  const uint32_t bits = bus_.take_bits();
  const float load = float(bits) * 1e6f / (float(window) * float(bitrate_));
  bus_load_ = load > 1 ? 1 : load;
  window_start_us_ = now;
  protocol::CycleStats cs;
  cs.cycle_time = float(stats.period_us > 65535 ? 65535 : stats.period_us) * 1e-6f;
  cs.compute_time = float(stats.compute_us > 65535 ? 65535 : stats.compute_us) * 1e-6f;
  cs.fk_iterations = stats.fk_iterations > 15 ? 15 : stats.fk_iterations;
  cs.overruns = uint16_t(stats.overruns > 4095 ? 4095 : stats.overruns);
  cs.bus_load = bus_load_;
  put(protocol::encode(cs, &f), f);
}

}  // namespace sixdof
