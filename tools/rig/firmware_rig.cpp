#include "tools/rig/firmware_rig.hpp"

#include "firmware/canopen.hpp"

namespace sixdof {

FirmwareRig::FirmwareRig(const AppImage& image) : board_(image) { board_.set_listener(this); }

bool FirmwareRig::run_until(const std::function<bool()>& done, double seconds) {
  for (const uint64_t end = now() + uint64_t(seconds * 1e6); now() < end;) {
    cycle();
    if (done()) return true;
  }
  return false;
}

void FirmwareRig::run_for(double seconds) {
  run_until([] { return false; }, seconds);
}

bool FirmwareRig::reach(SupervisorState s, double seconds) {
  return run_until([&] { return app().supervisor().state() == s; }, seconds);
}

FirmwareRig::MoveAcks FirmwareRig::move(const Vector6<double>& p, uint8_t id, float scale,
                                        protocol::MotionProfile profile) {
  MoveAcks a;
  a.position = answer(protocol::MoveTargetPosition{float(p(0)), float(p(1)), float(p(2)), id});
  a.orientation = answer(protocol::MoveTargetOrientation{float(p(3)), float(p(4)), float(p(5)), id});
  a.execute = answer(board_.supervisor().execute_frame(id, scale, profile));
  return a;
}

bool FirmwareRig::motion_commanded_since(uint64_t t_us) const {
  for (const Heard& s : heard) {
    if (s.time_us >= t_us && (s.frame.id & 0x780) == canopen::kRpdo1Base && get_u32(s.frame.data + 2) != 0) return true;
  }
  return false;
}

}  // namespace sixdof
