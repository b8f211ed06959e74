// Part 2 of the demo: the closed loop through the firmware. The App with its
// real image (firmware/default_image.hpp) runs at its 4 ms period on six
// simulated CiA 402 drives and the plant (ports/sim); a supervising computer on
// the same simulated CAN bus arms it and commands moves with the protocol of
// firmware/protocol/sixdof.dbc and records the telemetry it gets back. Then
// each fault of the fault table is injected during a move, on a fresh rig, and
// the time to detection, the state, the reason and the stop are measured.
#include <cmath>
#include <cstdio>
#include <sstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "firmware/app.hpp"
#include "firmware/canopen.hpp"
#include "firmware/default_image.hpp"
#include "tools/common/output_file.hpp"
#include "tools/demo/demos.hpp"
#include "tools/rig/firmware_rig.hpp"

namespace sixdof {
namespace {

using protocol::AckReason;

constexpr double kDeg = 180.0 / M_PI;
double scale(int axis) { return axis < 3 ? 1e3 : kDeg; }
const char* axis_name(int i) {
  static const char* const names[] = {"x", "y", "z", "roll", "pitch", "yaw"};
  return names[i];
}

/// The name the DBC gives a Status fault code (its value table).
const char* fault_name(protocol::FaultCode code) {
  return protocol::value_name(protocol::MessageKind::Status, "FaultCode", int32_t(code));
}

Vector6<double> demo_target(const Vector6<double>& home) {
  Vector6<double> offset;
  offset << 0.040, -0.030, 0.030, 0.08, -0.06, 0.10;  // tools/scenarios/firmware.toml's move
  return home + offset;
}

/// How long the platform is watched at rest after MoveDone (hunting would show there).
constexpr double kRestWatch = 0.5;

struct MoveFigures {
  double cumulative[6] = {};  ///< Σ |plant pose − reference| over the move's periods (mm, deg)
  double peak[6] = {};
  double final_error[6] = {};  ///< plant pose − target at MoveDone
  double rest_error[6] = {};   ///< the largest |plant pose − target| from 0.2 s after the planned end to kRestWatch after MoveDone
  double duration_s = 0;
  double after_end_s = 0;      ///< MoveDone − the planned end
  double rest_command = 0;     ///< the largest |leg set-point| over kRestWatch after MoveDone, m/s
  bool in_position = false;    ///< MoveDone came in position (every axis held), not by the settling timeout
  bool done = false;
};

/// Out to the target and back home with the selected controller; figures of the outbound move.
MoveFigures run_move(FirmwareRig& rig, const Vector6<double>& target, uint8_t id) {
  MoveFigures m;
  const double start = rig.seconds();
  double planned = 0;
  rig.on_cycle = [&] {
    if (rig.app().supervisor().state() != SupervisorState::Running) return;
    planned = double(rig.app().trajectory().duration());
    const bool settled = rig.seconds() - start >= planned + 0.2;
    for (int i = 0; i < 6; ++i) {
      const double e =
          std::fabs(rig.platform().plant().pose()(i) - double(rig.app().last_cycle().reference(i))) * scale(i);
      m.cumulative[i] += e;
      m.peak[i] = std::fmax(m.peak[i], e);
      if (settled) m.rest_error[i] = std::fmax(m.rest_error[i], e);
    }
  };
  if (rig.move(target, id).execute.reason != AckReason::None) return m;
  m.done = rig.reach(SupervisorState::Idle, 5.0);
  m.duration_s = rig.seconds() - start;
  m.after_end_s = m.duration_s - planned;
  m.in_position = rig.app().in_position();
  for (int i = 0; i < 6; ++i) m.final_error[i] = (rig.platform().plant().pose()(i) - target(i)) * scale(i);
  rig.on_cycle = [&] {
    m.rest_command = std::fmax(m.rest_command, double(rig.app().last_cycle().leg_velocity.cwiseAbs().maxCoeff()));
    for (int i = 0; i < 6; ++i)
      m.rest_error[i] = std::fmax(m.rest_error[i], std::fabs(rig.platform().plant().pose()(i) - target(i)) * scale(i));
  };
  rig.run_for(kRestWatch);
  rig.on_cycle = nullptr;
  rig.move(rig.home(), uint8_t(id + 1));
  rig.reach(SupervisorState::Idle, 5.0);
  return m;
}

struct FaultCase {
  const char* name;
  std::function<void(FirmwareRig&)> inject;
  bool during_bring_up = false;
};

}  // namespace

void write_telemetry_csv(const std::string& path, const std::vector<sim::TelemetryRow>& rows, double from, double to) {
  std::ostringstream o;
  o << "t";
  for (const char* k : {"ref", "act"})
    for (int i = 0; i < 6; ++i) o << "," << k << "_" << axis_name(i);
  o << "\n";
  for (const sim::TelemetryRow& r : rows) {
    const double t = double(r.time_us) * 1e-6;
    if (t < from || t > to) continue;
    o << t - from;
    for (float v : r.reference) o << "," << v;
    for (float v : r.actual) o << "," << v;
    o << "\n";
  }
  write_file(path, o.str());
}

int run_firmware_demo(const std::string& out) {
  const AppImage image = default_image();
  std::printf("\n== Part 2: the closed loop through the firmware App (ts = %.0f ms, %u bit/s, six CiA 402 drives)\n",
              image.config.ts * 1e3, image.config.bitrate);

  // --- bring-up, homing, the move with MPC and with PI ---
  FirmwareRig rig(image);
  rig.launch(rig.home());
  if (!rig.reach(SupervisorState::Idle, 10.0)) {
    std::printf("bring-up failed: %s\n", to_string(rig.app().supervisor().reason()));
    return 1;
  }
  std::printf("bring-up and homing to Idle: %.0f ms simulated\n", rig.seconds() * 1e3);
  rig.mode(protocol::ModeCommandCode::Arm);
  const Vector6<double> target = demo_target(rig.home());
  const double mpc_from = rig.seconds();
  const MoveFigures mpc = run_move(rig, target, 1);
  const double mpc_to = rig.seconds();
  rig.mode(protocol::ModeCommandCode::SelectPi);
  const double pi_from = rig.seconds();
  const MoveFigures pi = run_move(rig, target, 3);
  const double pi_to = rig.seconds();
  write_telemetry_csv(out + "/firmware_mpc.csv", rig.telemetry, mpc_from, mpc_to);
  write_telemetry_csv(out + "/firmware_pi.csv", rig.telemetry, pi_from, pi_to);

  std::printf("\nMove of all six axes (40, -30, 30 mm; 4.6, -3.4, 5.7 deg) commanded over CAN, MPC vs PI:\n");
  std::printf("%-6s %-4s | %10s %10s | %9s %9s | %9s %9s\n", "axis", "unit", "cum. PI", "cum. MPC", "peak PI",
              "peak MPC", "final PI", "final MPC");
  bool beats = mpc.done && pi.done;
  nlohmann::json result;
  for (int i = 0; i < 6; ++i) {
    beats = beats && mpc.cumulative[i] < pi.cumulative[i];
    std::printf("%-6s %-4s | %10.2f %10.2f | %9.3f %9.3f | %9.4f %9.4f\n", axis_name(i), i < 3 ? "mm" : "deg",
                pi.cumulative[i], mpc.cumulative[i], pi.peak[i], mpc.peak[i], pi.final_error[i], mpc.final_error[i]);
    result["pi"][axis_name(i)] = pi.cumulative[i];
    result["mpc"][axis_name(i)] = mpc.cumulative[i];
  }
  std::printf("(cumulative: the sum over the 4 ms periods of the move of |plant pose - reference|; final: plant pose -\n"
              " target at MoveDone)\n");
  std::printf("move to Idle (MoveDone): MPC %.2f s, PI %.2f s; MPC beats PI on every axis: %s\n", mpc.duration_s,
              pi.duration_s, beats ? "yes" : "NO");
  // The goal of a positioning hexapod (DESIGN §8): from 0.2 s after the planned end within 5 um and
  // 0.001 deg of the target, in position (held) and still: the leg set-points stay 0.
  bool on_target = true;
  for (const MoveFigures* f : {&mpc, &pi}) {
    double worst_mm = 0, worst_deg = 0;
    for (int i = 0; i < 6; ++i) (i < 3 ? worst_mm : worst_deg) = std::fmax(i < 3 ? worst_mm : worst_deg, f->rest_error[i]);
    const bool ok = f->in_position && worst_mm <= 0.005 && worst_deg <= 0.001 && f->rest_command == 0;
    std::printf("%s: from 0.2 s after the planned end at most %.1f um and %.5f deg from the target; MoveDone %.3f s "
                "after the planned end, %s; leg set-points in the %.1f s after it %s: %s\n",
                f == &mpc ? "MPC (offset-free)" : "PI", worst_mm * 1e3, worst_deg, f->after_end_s,
                f->in_position ? "in position" : "NOT in position (settling timeout)", kRestWatch,
                f->rest_command == 0 ? "all 0" : "not 0 (moving)",
                ok ? "on target (5 um, 0.001 deg)" : "not on target");
    if (f == &mpc) on_target = ok;
    result[f == &mpc ? "mpc_at_rest" : "pi_at_rest"] = {{"after_end_s", f->after_end_s},
                                                         {"in_position", f->in_position},
                                                         {"max_error_mm", worst_mm},
                                                         {"max_error_deg", worst_deg},
                                                         {"max_leg_command", f->rest_command},
                                                         {"on_target", ok}};
  }
  const CycleStatistics& st = rig.app().stats();
  std::printf("cycles %u, overruns %u, FK cold starts %u, commands %u (rejected %u), measured bus load %.1f %%\n",
              st.cycles, st.overruns, st.fk_cold_starts, st.commands, st.rejected, 100.0 * st.bus_load);

  // --- the fault table ---
  const std::vector<FaultCase> faults = {
      {"drive 4 heartbeat off (0x1017 = 0)",
       [](FirmwareRig& r) {
         r.send(canopen::sdo_request(r.image().config.node_id[3], false, canopen::kProducerHeartbeat, 0, 2, 0));
       }},
      {"drive 6 TPDO1 dropped", [](FirmwareRig& r) { r.platform().drive(5).drop_tpdo(true); }},
      {"drive 1 EMCY 0x2310", [](FirmwareRig& r) { r.platform().drive(0).inject_fault(0x2310); }},
      {"drive 2 local quick stop (no fault)", [](FirmwareRig& r) { r.platform().drive(1).local_quick_stop(); }},
      {"controller bus-off", [](FirmwareRig& r) { r.platform().controller_endpoint().force_bus_off(); }},
      {"drive 5 SDO mute at bring-up", [](FirmwareRig& r) { r.platform().drive(4).set_sdo_mute(true); }, true},
      {"encoder of leg 3 off by 0.5 m", [](FirmwareRig& r) { r.platform().drive(2).set_encoder_error(0.5); }},
      {"supervisor heartbeat stops", [](FirmwareRig& r) { r.supervisor().heartbeat = false; }},
      {"E-stop frame", [](FirmwareRig& r) {
         hal::CanFrame f;
         f.id = protocol::kIdEStop;
         r.send(f);
       }}};
  std::printf("\nFault table (each on a fresh rig, injected during the move unless noted):\n");
  std::printf("%-34s | %-7s %-26s %-24s %4s | %9s %9s %8s\n", "fault", "state", "reason", "Status fault code", "node",
              "detected", "at rest", "motion?");
  nlohmann::json table = nlohmann::json::array();
  bool all_safe = true;
  for (const FaultCase& fc : faults) {
    FirmwareRig r(image);
    double injected = 0;
    if (fc.during_bring_up) {
      fc.inject(r);
      r.launch(r.home());
    } else {
      r.launch(r.home());
      r.reach(SupervisorState::Idle, 10.0);
      r.mode(protocol::ModeCommandCode::Arm);
      r.move(target, 1);
      r.run_until([] { return false; }, 0.15);
    }
    injected = r.seconds();
    if (!fc.during_bring_up) fc.inject(r);
    const bool latched = r.run_until([&] { return r.app().supervisor().must_halt(); }, 2.0);
    const uint64_t detected_us = r.app().supervisor().last_transition().time_us;
    const double detected_ms = latched ? (double(detected_us) * 1e-6 - injected) * 1e3 : -1;
    const bool rest = r.run_until([&] { return r.platform().plant().velocities().cwiseAbs().maxCoeff() < 1e-9; }, 2.0);
    const double rest_ms = rest ? (r.seconds() - double(detected_us) * 1e-6) * 1e3 : -1;
    r.run_until([] { return false; }, 0.3);
    const bool motion = r.motion_commanded_since(detected_us);
    const char* code = fault_name(r.app().fault_code());
    all_safe = all_safe && latched && rest && !motion;
    std::printf("%-34s | %-7s %-26s %-24s %4u | %6.0f ms %6.0f ms %8s\n", fc.name,
                to_string(r.app().supervisor().state()), to_string(r.app().supervisor().reason()), code,
                unsigned(r.app().fault_node()), detected_ms, rest_ms, motion ? "YES" : "none");
    table.push_back({{"fault", fc.name},
                     {"state", to_string(r.app().supervisor().state())},
                     {"reason", to_string(r.app().supervisor().reason())},
                     {"fault_code", code},
                     {"node", r.app().fault_node()},
                     {"detected_ms", detected_ms},
                     {"at_rest_ms", rest_ms},
                     {"motion_commanded_after", motion}});
  }
  std::printf(
      "(detected: from the injection to the latched state; at rest: from detection until every leg's "
      "velocity is 0;\n motion?: any RPDO with a velocity other than 0 from the detection on)\n");
  std::printf("every fault latched, stopped the legs and commanded no motion afterwards: %s\n",
              all_safe ? "yes" : "NO");
  result["faults"] = table;
  write_file(out + "/firmware.json", result.dump(2) + "\n");
  std::printf("\nwrote %s/{firmware.json,firmware_mpc.csv,firmware_pi.csv}\n", out.c_str());
  return beats && all_safe && on_target ? 0 : 1;
}

}  // namespace sixdof
