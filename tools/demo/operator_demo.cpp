// Part 3 of the demo: operating the firmware like a positioning hexapod (README "Operating the
// platform"). On the in-process rig (the App with its real image on six simulated CiA 402 drives), a
// supervising computer sets a pivot 100 mm above the platform's origin and rotates about it, then
// changes a move's target while the platform is moving. What is printed is measured on the rig:
// how far the pivot moved (through the IK), how far the platform's origin swung, the MoveResults, and
// how smooth the re-targeted reference is against the planning limits.
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "firmware/app.hpp"
#include "firmware/default_image.hpp"
#include "platform/inverse_kinematics.hpp"
#include "tools/common/output_file.hpp"
#include "tools/demo/demos.hpp"
#include "tools/rig/firmware_rig.hpp"

namespace sixdof {
namespace {

using protocol::AckReason;
using protocol::FrameId;
using protocol::MoveOutcome;

constexpr double kPivotHeight = 0.1;  ///< m above the platform frame's origin
constexpr float kScale = 0.6f;        ///< the re-targeted moves' velocity, acceleration and jerk scale
constexpr double kRetargetAfter = 0.3;  ///< s into the first move

const char* outcome_name(MoveOutcome o) {
  return protocol::value_name(protocol::MessageKind::MoveResult, "Outcome", int32_t(o));
}

/// A MoveResult as the supervisor decoded it (its errors at the wire's 1 um / 1 urad); a replaced move's
/// errors are its distance from a target it no longer goes to, so they are left out.
void print_result(const char* what, const protocol::MoveResult& r) {
  std::printf("  %s: MoveResult of move %u: %s", what, unsigned(r.move_id), outcome_name(r.outcome));
  if (r.outcome != MoveOutcome::Retargeted)
    std::printf(", final error %.0f um, %.0f urad", double(r.position_error) * 1e6, double(r.orientation_error) * 1e6);
  std::printf("\n");
}

/// A rotation of 4.6, -3.4, 5.7 deg about a pivot 100 mm above the platform origin. True when the pivot
/// stayed within 1 um on the reference and the move ended in position.
bool pivot_move(FirmwareRig& rig, const std::string& out, nlohmann::json* json) {
  if (rig.answer(protocol::FrameSetPosition{FrameId::Pivot, 0, 0, float(kPivotHeight)}).reason != AckReason::None)
    return false;
  // The pivot is where a leg whose platform joint is the pivot would end: the IK gives its base position.
  Geometry<double> pivot_leg = rig.board().geometry();
  for (auto& j : pivot_leg.platform_joints) j = Vector3<double>(0, 0, kPivotHeight);
  auto pivot_of = [&](const Vector6<double>& p) {
    const LegVectors<double> legs(pivot_leg, p);
    return Vector3<double>(pivot_leg.base_joints[0] + legs.lengths(0) * legs.unit[0]);
  };
  const Vector6<double> start = rig.platform().plant().pose();  // the operator pose at home (no rotation yet)
  const Vector3<double> fixed = pivot_of(start);
  double reference_drift = 0, measured_drift = 0, origin_swing = 0;
  rig.on_cycle = [&] {
    if (rig.app().supervisor().state() != SupervisorState::Running) return;
    const Vector6<double> reference = rig.app().last_cycle().reference.cast<double>();  // the platform's
    reference_drift = std::fmax(reference_drift, (pivot_of(reference) - fixed).norm());
    measured_drift = std::fmax(measured_drift, (pivot_of(rig.platform().plant().pose()) - fixed).norm());
    origin_swing = std::fmax(origin_swing, (reference.head<3>() - start.head<3>()).norm());
  };
  const double from = rig.seconds();
  const Vector6<double> target = start + offset(0, 0, 0, 0.08, -0.06, 0.10);
  const bool sent = rig.move(target, 1).execute.reason == AckReason::None;
  const bool done = sent && rig.reach(SupervisorState::Idle, 6.0);
  rig.on_cycle = nullptr;
  write_telemetry_csv(out + "/firmware_pivot.csv", rig.telemetry, from, HUGE_VAL);  // operator coordinates
  const protocol::MoveResult r = rig.supervisor().reports().move_result;
  std::printf("A rotation of (4.6, -3.4, 5.7) deg about a pivot %.0f mm above the platform's origin, in %.2f s:\n",
              kPivotHeight * 1e3, rig.seconds() - from);
  std::printf("  the pivot's base-frame position (IK) moved at most %.3f um on the reference, %.1f um measured;\n"
              "  the platform's origin swung %.1f mm round it\n",
              reference_drift * 1e6, measured_drift * 1e6, origin_swing * 1e3);
  print_result("the rotation", r);
  (*json)["pivot"] = {{"reference_drift_um", reference_drift * 1e6}, {"measured_drift_um", measured_drift * 1e6},
                      {"origin_swing_mm", origin_swing * 1e3},     {"outcome", outcome_name(r.outcome)},
                      {"final_error_um", r.position_error * 1e6}, {"final_error_urad", r.orientation_error * 1e6}};
  const bool ok = done && reference_drift < 1e-6 && r.outcome == MoveOutcome::InPosition;
  // Back to the platform's origin as the centre of rotation, and home, for what follows.
  rig.move(start, 2);
  rig.reach(SupervisorState::Idle, 6.0);
  return ok && rig.answer(protocol::FrameSetPosition{FrameId::Pivot, 0, 0, 0}).accepted;
}

/// An S-curve move 50 mm along x; 0.3 s into it a new target (x back to 10 mm, 30 mm y, 10 mm z, 2.9 deg
/// yaw). True when the reference stayed within the planning acceleration and jerk through the change,
/// the first MoveResult said Retargeted and the second InPosition.
bool retargeted_move(FirmwareRig& rig, const std::string& out, nlohmann::json* json) {
  const Vector6<double> h = rig.home();
  const Vector6<double> first = h + offset(0.05, 0, 0, 0, 0, 0);
  const Vector6<double> second = h + offset(0.01, 0.03, 0.01, 0, 0, 0.05);
  const FirmwareConfig& c = rig.image().config;
  std::vector<Vector6<double>> rate;  // the reference rate of every period while Running
  rig.on_cycle = [&] {
    if (rig.app().supervisor().state() == SupervisorState::Running)
      rate.push_back(rig.app().last_cycle().reference_rate.cast<double>());
  };
  const double from = rig.seconds();
  bool ok = rig.move(first, 3, kScale, protocol::MotionProfile::SCurve).execute.reason == AckReason::None;
  rig.run_for(kRetargetAfter);
  const double speed = rig.app().last_cycle().reference_rate(0);
  ok = ok && rig.move(second, 4, kScale, protocol::MotionProfile::SCurve).execute.reason == AckReason::None;
  const protocol::MoveResult replaced = rig.supervisor().reports().move_result;
  const double planned_end = rig.seconds() - from + double(rig.app().trajectory().duration());
  ok = ok && rig.reach(SupervisorState::Idle, 8.0);
  const double idle = rig.seconds() - from;
  rig.on_cycle = nullptr;
  write_telemetry_csv(out + "/firmware_retarget.csv", rig.telemetry, from, HUGE_VAL);
  const protocol::MoveResult r = rig.supervisor().reports().move_result;
  // The largest step of the reference's velocity per period against a_max·ts, and of its acceleration
  // against j_max·ts, over all axes: at most 1 is within the planning limits, through the re-target too.
  const double ts = c.ts;
  double dv = 0, da = 0;
  for (size_t k = 2; k < rate.size(); ++k)
    for (int i = 0; i < 6; ++i) {
      const double a_max = kScale * kPlanAccelerationFraction * c.max_acceleration[i];
      const double j_max = kScale * kPlanAccelerationFraction * c.max_jerk[i];
      dv = std::fmax(dv, std::fabs(rate[k](i) - rate[k - 1](i)) / (a_max * ts));
      da = std::fmax(da, std::fabs(rate[k](i) - 2 * rate[k - 1](i) + rate[k - 2](i)) / (j_max * ts * ts));
    }
  // What waiting would have cost: the first move to its end, then the second from rest there.
  Trajectory<float> one, two;
  const auto limits = planning_limits(c, kScale, kScale, kScale);
  one.plan(h.cast<float>(), first.cast<float>(), limits, ProfileShape::SCurve);
  two.plan(first.cast<float>(), second.cast<float>(), limits, ProfileShape::SCurve);
  const double sequential = double(one.duration()) + double(two.duration());
  std::printf("A move 50 mm along x (S-curve, scale %.1f) re-targeted %.1f s in, at %.0f mm/s, to (10, 30, 10) mm "
              "and 2.9 deg yaw:\n", double(kScale), kRetargetAfter, speed * 1e3);
  print_result("the first move", replaced);
  print_result("the new target", r);
  std::printf("  planned end %.2f s after the first MoveExecute, Idle at %.2f s; one move after the other would end at "
              "%.2f s\n", planned_end, idle, sequential);
  std::printf("  largest reference velocity step %.2f x a_max*ts, acceleration step %.2f x j_max*ts (<= 1: "
              "continuous within the planning limits)\n", dv, da);
  (*json)["retarget"] = {{"speed_at_change_mm_s", speed * 1e3}, {"first_outcome", outcome_name(replaced.outcome)},
                         {"outcome", outcome_name(r.outcome)},  {"final_error_um", r.position_error * 1e6},
                         {"planned_end_s", planned_end},        {"idle_s", idle},
                         {"sequential_end_s", sequential},      {"velocity_step_ratio", dv},
                         {"acceleration_step_ratio", da}};
  return ok && replaced.move_id == 3 && replaced.outcome == MoveOutcome::Retargeted && r.move_id == 4 &&
         r.outcome == MoveOutcome::InPosition && dv <= 1.01 && da <= 1.05;
}

}  // namespace

int run_operator_demo(const std::string& out) {
  std::printf("\n== Part 3: operating it like a positioning hexapod (README \"Operating the platform\")\n");
  FirmwareRig rig(default_image());
  rig.launch(rig.home());
  if (!rig.reach(SupervisorState::Idle, 10.0) || !rig.mode(protocol::ModeCommandCode::Arm).accepted) {
    std::printf("bring-up failed: %s\n", to_string(rig.app().supervisor().reason()));
    return 1;
  }
  nlohmann::json json;
  const bool pivot = pivot_move(rig, out, &json);
  const bool retarget = retargeted_move(rig, out, &json);
  write_file(out + "/operator.json", json.dump(2) + "\n");
  std::printf("the pivot stayed within 1 um and the rotation ended in position: %s; the re-target was continuous "
              "and ended in position: %s\nwrote %s/{operator.json,firmware_pivot.csv,firmware_retarget.csv}\n",
              pivot ? "yes" : "NO", retarget ? "yes" : "NO", out.c_str());
  return pivot && retarget ? 0 : 1;
}

}  // namespace sixdof
