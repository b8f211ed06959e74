// The App's telemetry: Status (every telemetry_divider-th cycle and at once on
// a change of state or fault), the actual and reference pose, CycleStats.
// Status.State maps the supervisor: ConfigureDrives and Homing are
// Configuring, Idle is Disarmed or Armed (arming is immediate: Arming is never
// sent), Running is Moving or Streaming.
#include "firmware/app.hpp"

namespace sixdof {

using protocol::ControllerState;
using protocol::FaultCode;

ControllerState App::controller_state() const {
  switch (supervisor_.state()) {
    case SupervisorState::Boot:
      return ControllerState::Boot;
    case SupervisorState::ConfigureDrives:
    case SupervisorState::Homing:
      return ControllerState::Configuring;
    case SupervisorState::Idle:
      return supervisor_.armed() ? ControllerState::Armed : ControllerState::Disarmed;
    case SupervisorState::Running:
      return streaming_ ? ControllerState::Streaming : ControllerState::Moving;
    case SupervisorState::Stopping:
      return ControllerState::Stopping;
    case SupervisorState::Fault:
      return ControllerState::Fault;
    case SupervisorState::EStop:
      return ControllerState::EStop;
  }
  return ControllerState::Fault;
}

FaultCode App::fault_code() const {
  if (supervisor_.state() == SupervisorState::EStop) return FaultCode::EStop;
  if (supervisor_.state() != SupervisorState::Fault) return FaultCode::None;
  switch (supervisor_.reason()) {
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
  switch (master_.fault().fault) {  // Reason::DriveFault: the master says which
    case MasterFault::HeartbeatLost:
      return FaultCode::DriveHeartbeatLost;
    case MasterFault::TpdoMissing:
      return FaultCode::DriveTpdoTimeout;
    case MasterFault::BusOff:
      return FaultCode::BusOff;
    default:
      return FaultCode::DriveFault;
  }
}

uint8_t App::fault_node() const {
  const int8_t d = master_.fault().drive;
  if (supervisor_.state() != SupervisorState::Fault || supervisor_.reason() != Reason::DriveFault || d < 0) return 0;
  return image_.config.node_id[d];
}

void App::send(const hal::CanFrame& f) {
  if (bus_.send(f) != hal::CanResult::Ok) ++stats_.telemetry_errors;
}

void App::send_telemetry(uint64_t now) {
  const uint8_t divider = image_.config.telemetry_divider > 0 ? image_.config.telemetry_divider : 1;
  const bool periodic = stats_.cycles % divider == 0;
  const ControllerState state = controller_state();
  const FaultCode fault = fault_code();
  hal::CanFrame f;
  auto put = [&](protocol::Result r) {
    if (r == protocol::Result::Ok) {
      send(f);
    } else {
      ++stats_.telemetry_errors;  // a value outside the wire range (a pose beyond ±1 m, ±1.3 rad)
    }
  };
  if (periodic || state != sent_state_ || fault != sent_fault_) {
    const SupervisorState s = supervisor_.state();
    protocol::Status m;
    m.state = state;
    m.fault = fault;
    m.controller = settings_.kind == ControllerKind::Mpc ? protocol::ControllerType::Mpc : protocol::ControllerType::Pi;
    m.drives_enabled = master_.state() == MasterState::Operational && !master_.halted();
    m.move_active = s == SupervisorState::Homing || s == SupervisorState::Running || s == SupervisorState::Stopping;
    m.in_position = in_position_;
    m.limit_active = cycle_.saturated != 0 || cycle_.leg_speed_limited;
    m.heartbeat_ok = supervisor_heartbeat_ok();
    m.move_id = move_id_;
    m.fault_node = fault_node();
    m.counter = status_counter_++;
    put(protocol::encode(m, &f));
    sent_state_ = state;
    sent_fault_ = fault;
  }
  if (!periodic) return;
  const uint8_t cycle = uint8_t(stats_.cycles);
  const Vector6<float>& p = cycle_.pose;
  const Vector6<float>& r = cycle_.reference;
  put(protocol::encode(protocol::PoseActualPosition{p(0), p(1), p(2), cycle}, &f));
  put(protocol::encode(protocol::PoseActualOrientation{p(3), p(4), p(5), cycle}, &f));
  put(protocol::encode(protocol::PoseReferencePosition{r(0), r(1), r(2), cycle}, &f));
  put(protocol::encode(protocol::PoseReferenceOrientation{r(3), r(4), r(5), cycle}, &f));

  // The measured bus load: every frame this node sent or received since the last CycleStats.
  const uint64_t window = now - telemetry_window_start_us_;
  const uint32_t bits = bus_.take_bits();
  if (window > 0) {
    const double load = double(bits) / (double(window) * 1e-6 * double(image_.config.bitrate));
    stats_.bus_load = float(load > 1 ? 1 : load);
  }
  telemetry_window_start_us_ = now;
  protocol::CycleStats cs;
  cs.cycle_time = float(stats_.period_us > 65535 ? 65535 : stats_.period_us) * 1e-6f;
  cs.compute_time = float(stats_.compute_us > 65535 ? 65535 : stats_.compute_us) * 1e-6f;
  cs.fk_iterations = stats_.fk_iterations > 15 ? 15 : stats_.fk_iterations;
  cs.overruns = uint16_t(stats_.overruns > 4095 ? 4095 : stats_.overruns);
  cs.bus_load = stats_.bus_load;
  put(protocol::encode(cs, &f));
}

}  // namespace sixdof
