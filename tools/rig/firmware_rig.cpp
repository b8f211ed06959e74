#include "tools/rig/firmware_rig.hpp"

#include <cmath>

#include "firmware/canopen.hpp"

namespace sixdof {

FirmwareRig::FirmwareRig(const AppImage& image)
    : image_(image),
      geometry_(sixdof::geometry(image.config)),
      platform_(simulated_platform_params(image.config)),
      bus_(platform_.controller_bus()) {
  period_us_ = uint64_t(std::llround(image.config.ts * 1e6));
  supervisor_ = platform_.network().attach();
  bus_.now = &t_;
  bus_.tag = [this] { return app_ ? int(app_->supervisor().state()) : 0; };
}

void FirmwareRig::launch(const Vector6<double>& pose) {
  platform_.reset(geometry_, pose, t_);
  app_ = std::make_unique<App>(bus_, image_);
  app_->start(t_);
}

void FirmwareRig::cycle(uint64_t poll_skew_us) {
  t_ += period_us_;
  platform_.step(t_);
  app_->poll(t_ + poll_skew_us);
  app_->tick(t_);
  if (on_cycle) on_cycle();
  if (heartbeat && t_ - last_heartbeat_us >= kHeartbeatPeriodUs) {
    send(protocol::SupervisorHeartbeat{counter_++});
    last_heartbeat_us = t_;
  }
  hal::CanFrame f;
  while (supervisor_->receive(&f) == hal::CanResult::Ok) on_frame(f);
}

bool FirmwareRig::run_until(const std::function<bool()>& done, double seconds) {
  for (const uint64_t end = t_ + uint64_t(seconds * 1e6); t_ < end;) {
    cycle();
    if (done()) return true;
  }
  return false;
}

void FirmwareRig::run_for(double seconds) {
  run_until([] { return false; }, seconds);
}

bool FirmwareRig::reach(SupervisorState s, double seconds) {
  return run_until([&] { return app_->supervisor().state() == s; }, seconds);
}

bool FirmwareRig::send(const hal::CanFrame& f) { return supervisor_->send(f) == hal::CanResult::Ok; }

protocol::CommandAck FirmwareRig::answer(const hal::CanFrame& f) {
  const size_t before = acks.size();
  send(f);
  cycle();
  cycle();  // delivered in the next step, answered in that poll
  for (size_t i = before; i < acks.size(); ++i) {
    if (acks[i].acked_id == f.id) return acks[i];
  }
  return protocol::CommandAck{};
}

protocol::CommandAck FirmwareRig::mode(protocol::ModeCommandCode c) {
  return answer(protocol::ModeCommand{c, counter_++});
}

FirmwareRig::MoveAcks FirmwareRig::move(const Vector6<double>& p, uint8_t id, float scale) {
  MoveAcks a;
  a.position = answer(protocol::MoveTargetPosition{float(p(0)), float(p(1)), float(p(2)), id});
  a.orientation = answer(protocol::MoveTargetOrientation{float(p(3)), float(p(4)), float(p(5)), id});
  a.execute = answer(protocol::MoveExecute{id, protocol::MotionProfile::Trapezoid, scale, scale, scale});
  return a;
}

bool FirmwareRig::motion_commanded_since(uint64_t t_us) const {
  for (const RecordingBus::Sent& s : bus_.sent) {
    if (s.time_us >= t_us && (s.frame.id & 0x780) == canopen::kRpdo1Base && canopen::get_u32(s.frame.data + 2) != 0)
      return true;
  }
  return false;
}

void FirmwareRig::on_frame(const hal::CanFrame& f) {
  protocol::CommandAck ack;
  protocol::Status status;
  protocol::PoseActualPosition ap;
  protocol::PoseActualOrientation ao;
  protocol::PoseReferencePosition rp;
  protocol::PoseReferenceOrientation ro;
  if (protocol::decode(f, &ack) == protocol::Result::Ok) acks.push_back(ack);
  if (protocol::decode(f, &status) == protocol::Result::Ok) statuses.push_back(status);
  // The four pose frames of one cycle arrive in identifier order: 0x050 (first) .. 0x053 (last).
  if (protocol::decode(f, &ap) == protocol::Result::Ok) row_ = {seconds(), {}, {ap.x, ap.y, ap.z}};
  if (protocol::decode(f, &ao) == protocol::Result::Ok)
    row_.act[3] = ao.roll, row_.act[4] = ao.pitch, row_.act[5] = ao.yaw;
  if (protocol::decode(f, &rp) == protocol::Result::Ok) row_.ref[0] = rp.x, row_.ref[1] = rp.y, row_.ref[2] = rp.z;
  if (protocol::decode(f, &ro) == protocol::Result::Ok) {
    row_.ref[3] = ro.roll, row_.ref[4] = ro.pitch, row_.ref[5] = ro.yaw;
    telemetry.push_back(row_);
  }
}

}  // namespace sixdof
