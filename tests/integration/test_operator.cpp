// Operating the platform like an industrial hexapod (issue 14), on the in-process rig (the App on the
// simulated platform): moves about a pivot in work and tool frames, re-targeting a move in motion, soft
// limits and the reachability query, jogging with its deadman, move results, queries, µm telemetry.
#include <cmath>
#include <cstdint>
#include <vector>

#include "firmware/app.hpp"
#include "firmware/default_image.hpp"
#include "platform/inverse_kinematics.hpp"
#include "platform/operator_frames.hpp"
#include "tools/rig/firmware_rig.hpp"

#include "tests/support/frame_of.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;
using protocol::AckReason;
using protocol::FrameId;
using protocol::LimitKind;
using protocol::ModeCommandCode;
using test::frame_of;

TEST_GROUP(Operator) {
  FirmwareRig rig{default_image()};
  uint8_t counter = 0;

  SupervisorState state() { return rig.app().supervisor().state(); }
  const Vector6<double>& pose() { return rig.platform().plant().pose(); }
  Vector6<double> home() const { return rig.home(); }
  void boot() {
    rig.launch(home());
    CHECK_TRUE(rig.reach(SupervisorState::Idle, 10.0));
    CHECK_TRUE(rig.mode(ModeCommandCode::Arm).accepted);
  }
  AckReason move(const Vector6<double>& target, uint8_t id, float scale = 1.0f,
                 protocol::MotionProfile profile = protocol::MotionProfile::Trapezoid) {
    const FirmwareRig::MoveAcks a = rig.move(target, id, scale, profile);
    CHECK_TRUE(a.position.accepted && a.orientation.accepted);
    return a.execute.reason;
  }
  /// A jerk-limited (S-curve) move: the targets, then MoveExecute; the execute's answer.
  AckReason move_scurve(const Vector6<double>& target, uint8_t id, float scale) {
    return move(target, id, scale, protocol::MotionProfile::SCurve);
  }
  /// MoveTargetPosition/Orientation latched under `id`, then MoveCheck: the CheckResult.
  protocol::CheckResult check(const Vector6<double>& target, uint8_t id, float scale = 1.0f) {
    const Vector6<float> t = target.cast<float>();
    CHECK_TRUE(rig.answer(protocol::MoveTargetPosition{t(0), t(1), t(2), id}).accepted);
    CHECK_TRUE(rig.answer(protocol::MoveTargetOrientation{t(3), t(4), t(5), id}).accepted);
    const uint32_t before = rig.supervisor().reports().checks;
    rig.send(protocol::MoveCheck{id, protocol::MotionProfile::SCurve, scale, scale, scale});
    rig.run_for(0.01);
    CHECK_EQUAL(before + 1, rig.supervisor().reports().checks);
    return rig.supervisor().reports().check;
  }
  AckReason frame(FrameId f, double x, double y, double z) {
    return rig.answer(protocol::FrameSetPosition{f, float(x), float(y), float(z)}).reason;
  }
  AckReason orientation(FrameId f, double roll, double pitch, double yaw) {
    return rig.answer(protocol::FrameSetOrientation{f, float(roll), float(pitch), float(yaw)}).reason;
  }
  protocol::CommandAck jog(double vx, double vy, double vz, protocol::JogFrame f = protocol::JogFrame::Work) {
    return rig.answer(protocol::JogCommand{{float(vx), float(vy), float(vz), 0, 0, 0}, f, counter++});
  }
  /// Keeps a jog alive (a fresh JogCommand every 50 ms) for `seconds`.
  void keep_jogging(double vx, double vy, double vz, double seconds,
                    protocol::JogFrame f = protocol::JogFrame::Work) {
    for (double t = 0; t < seconds; t += 0.05) {
      rig.send(protocol::JogCommand{{float(vx), float(vy), float(vz), 0, 0, 0}, f, counter++});
      rig.run_for(0.05);
    }
  }
  const protocol::MoveResult& result() { return rig.supervisor().reports().move_result; }
};

// The pivot 0.1 m above the platform origin: a rotation about it keeps its base-frame position (the IK of
// a "leg" whose platform joint is the pivot) constant to 1 µm along the reference path, the platform's
// own origin moves, and the measured pivot follows within the tracking error.
TEST(Operator, ARotationAboutThePivotKeepsThePivotFixed) {
  boot();
  CHECK_TRUE(frame(FrameId::Pivot, 0.0, 0.0, 0.1) == AckReason::None);
  const Vector6<double> start = home();  // pivot 0 rotation: operator pose = platform pose at home
  Geometry<double> pivot_leg = rig.board().geometry();
  for (auto& j : pivot_leg.platform_joints) j = Vector3<double>(0, 0, 0.1);
  auto pivot_of = [&](const Vector6<double>& p) {
    const LegVectors<double> legs(pivot_leg, p);
    return Vector3<double>(pivot_leg.base_joints[0] + legs.lengths(0) * legs.unit[0]);
  };
  const Vector3<double> fixed = pivot_of(start);
  double reference_drift = 0, measured_drift = 0, origin_moved = 0;
  rig.on_cycle = [&] {
    if (state() != SupervisorState::Running) return;
    const Vector6<double> reference = rig.app().last_cycle().reference.cast<double>();  // the platform's
    reference_drift = std::fmax(reference_drift, (pivot_of(reference) - fixed).norm());
    measured_drift = std::fmax(measured_drift, (pivot_of(pose()) - fixed).norm());
    origin_moved = std::fmax(origin_moved, (reference.head<3>() - start.head<3>()).norm());
  };
  const Vector6<double> target = start + offset(0, 0, 0, 0.08, -0.06, 0.1);
  CHECK_TRUE(move(target, 1, 0.5f) == AckReason::None);
  CHECK_TRUE(rig.reach(SupervisorState::Idle, 6.0));
  CHECK_TRUE(reference_drift < 1e-6);
  CHECK_TRUE(origin_moved > 5e-3);  // the platform's origin swings round the pivot
  CHECK_TRUE(measured_drift < 1e-3);
  CHECK_TRUE(result().outcome == protocol::MoveOutcome::InPosition);
  CHECK_TRUE(result().position_error < 5e-6 && result().orientation_error < 2e-5);
  // Telemetry is the operator's pose: the target, not the platform origin's pose.
  rig.run_for(0.05);
  const sim::TelemetryRow& row = rig.telemetry.back();
  for (int i = 0; i < 6; ++i) DOUBLES_EQUAL(target(i), row.actual[i], i < 3 ? 5e-6 : 2e-5);
}

// A work frame (translated, yawed) and a tool frame (an offset, the pivot at its origin): targets are the
// tool's pose in the work frame; the queries report what was set; the frames are refused while moving
// and beyond their bounds.
TEST(Operator, WorkAndToolFramesAreTheCoordinatesOfMovesAndTelemetry) {
  boot();
  CHECK_TRUE(frame(FrameId::Work, 0.01, -0.02, 0.3) == AckReason::None);
  CHECK_TRUE(orientation(FrameId::Work, 0, 0, 0.5) == AckReason::None);
  CHECK_TRUE(frame(FrameId::Tool, 0, 0, 0.05) == AckReason::None);
  CHECK_TRUE(frame(FrameId::Pivot, 0, 0, 0.05) == AckReason::None);
  CHECK_EQUAL(int(AckReason::LimitExceeded), int(frame(FrameId::Tool, 0, 0.6, 0)));  // beyond 0.5 m
  rig.send(protocol::Query{protocol::QueryItem::WorkFrame, 1});
  rig.run_for(0.01);
  const sim::Reports& r = rig.supervisor().reports();
  DOUBLES_EQUAL(0.3, r.frame[0][2], 1e-5);
  DOUBLES_EQUAL(0.5, r.frame[0][5], 1e-5);
  // Where the platform is, as the operator sees it: the same place, new coordinates.
  OperatorFrames<double> f;
  f.set(offset(0.01, -0.02, 0.3, 0, 0, 0.5), offset(0, 0, 0.05, 0, 0, 0), Vector3<double>(0, 0, 0.05));
  const Vector6<double> here = f.to_operator(pose());
  const Vector6<double> target = here + offset(0.02, -0.01, 0.005, 0.03, 0, -0.05);
  CHECK_TRUE(move(target, 1) == AckReason::None);
  CHECK_TRUE(frame(FrameId::Pivot, 0, 0, 0) == AckReason::WrongState);  // not while moving
  CHECK_TRUE(rig.reach(SupervisorState::Idle, 6.0));
  const Vector6<double> reached = f.to_operator(pose());
  for (int i = 0; i < 6; ++i) DOUBLES_EQUAL(target(i), reached(i), i < 3 ? 5e-6 : 2e-5);
  rig.run_for(0.05);
  for (int i = 0; i < 6; ++i) DOUBLES_EQUAL(target(i), rig.telemetry.back().actual[i], i < 3 ? 5e-6 : 2e-5);
}

// Soft limits narrow the workspace; MoveCheck says whether a move is reachable along its whole path, which
// limit stops it and where, without moving; a checked move can then be executed under the same id.
TEST(Operator, SoftLimitsAndTheReachabilityQuery) {
  boot();
  const Vector6<double> h = home();
  CHECK_TRUE(rig.answer(protocol::SoftLimitSet{0, float(h(0) - 0.01), float(h(0) + 0.01)}).accepted);
  CHECK_TRUE(rig.answer(protocol::SoftLimitSet{0, float(h(0) - 0.5), float(h(0))}).reason ==
             AckReason::LimitExceeded);  // beyond the workspace
  CHECK_TRUE(rig.answer(protocol::SoftLimitSet{1, float(h(1) + 0.01), float(h(1) + 0.02)}).reason ==
             AckReason::OutOfWorkspace);  // the platform is outside them
  protocol::CheckResult c = check(h + offset(0.02, 0, 0, 0, 0, 0), 1);
  CHECK_FALSE(c.reachable);
  CHECK_TRUE(c.reason == AckReason::OutOfWorkspace);
  CHECK_TRUE(c.limit == LimitKind::SoftLimit);
  CHECK_EQUAL(0, c.index);
  CHECK_TRUE(c.path_fraction > 0.5f && c.path_fraction <= 0.6f);  // x passes h + 0.01 half-way in time
  CHECK_TRUE(state() == SupervisorState::Idle);
  CHECK_FALSE(rig.motion_commanded_since(rig.now() - 20000));
  CHECK_TRUE(rig.answer(rig.supervisor().execute_frame(1)).reason == AckReason::OutOfWorkspace);
  // The workspace box, beyond the soft limits' axes.
  c = check(h + offset(0, 0.2, 0, 0, 0, 0), 2);
  CHECK_TRUE(c.limit == LimitKind::Workspace);
  CHECK_EQUAL(1, c.index);
  // A reachable one: checked, then executed with the same id (the targets stay latched).
  c = check(h + offset(0.008, 0.01, 0, 0.02, 0, 0), 3);
  CHECK_TRUE(c.reachable);
  CHECK_TRUE(c.limit == LimitKind::None);
  CHECK_TRUE(rig.answer(rig.supervisor().execute_frame(3)).accepted);
  CHECK_TRUE(rig.reach(SupervisorState::Idle, 5.0));
  // The query reports the limits.
  rig.send(protocol::Query{protocol::QueryItem::SoftLimits, 9});
  rig.run_for(0.01);
  DOUBLES_EQUAL(h(0) + 0.01, rig.supervisor().reports().upper[0], 1e-6);
}

// A corner of the workspace box that the legs cannot reach: the check names the leg the IK says.
TEST(Operator, TheCheckNamesTheLegThatCannotReach) {
  boot();
  const FirmwareConfig& cfg = rig.image().config;
  Vector6<double> corner = home();
  for (int i = 0; i < 6; ++i) corner(i) += (i == 2 ? -1 : 1) * cfg.workspace_half_range[i];
  CHECK_FALSE(inverse_kinematics(rig.board().geometry(), corner).reachable());
  const protocol::CheckResult c = check(corner, 1);
  CHECK_FALSE(c.reachable);
  CHECK_TRUE(c.limit == LimitKind::Leg);
  CHECK_TRUE(c.path_fraction > 0.0f && c.path_fraction < 1.0f);  // it fails on the way
  // The same plan here: at that point of the path the IK finds the leg the check named, and just before
  // it (one sample, 1/32 of the time, earlier) every leg is within its limits.
  Trajectory<float> path;
  CHECK_TRUE(path.plan(home().cast<float>(), corner.cast<float>(), planning_limits(cfg, 1, 1, 1),
                       ProfileShape::SCurve) == PlanError::None);
  auto legs_at = [&](float fraction) {
    const IkResult<float> ik = inverse_kinematics(geometry(cfg), path.at(path.duration() * fraction).position);
    uint8_t legs = 0;
    for (uint8_t v : ik.violations) legs |= v;
    return legs;
  };
  const uint8_t failing = legs_at(c.path_fraction);
  CHECK_TRUE(failing != 0);
  int first = 0;
  while (((failing >> first) & 1u) == 0) ++first;
  CHECK_EQUAL(first, c.index);
  CHECK_EQUAL(0, legs_at(c.path_fraction - 1.0f / 32));
}

// A new MoveExecute during a move continues from the reference's state: no jump in reference velocity or
// acceleration, the new target reached in position; the first move's result says Retargeted.
TEST(Operator, ReTargetingInMotionIsContinuous) {
  boot();
  const Vector6<double> h = home();
  std::vector<Vector6<double>> ref;  // the reference rate each cycle of Running
  rig.on_cycle = [&] {
    if (state() == SupervisorState::Running) ref.push_back(rig.app().last_cycle().reference_rate.cast<double>());
  };
  CHECK_TRUE(move_scurve(h + offset(0.05, 0, 0, 0, 0, 0), 1, 0.6f) == AckReason::None);
  rig.run_for(0.3);
  CHECK_TRUE(state() == SupervisorState::Running);
  const double vx = rig.app().last_cycle().reference_rate(0);
  CHECK_TRUE(vx > 0.01);
  const Vector6<double> second = h + offset(0.01, 0.03, 0.01, 0, 0, 0);  // x turns back
  CHECK_TRUE(move_scurve(second, 2, 0.6f) == AckReason::None);
  CHECK_TRUE(result().move_id == 1 && result().outcome == protocol::MoveOutcome::Retargeted);
  CHECK_TRUE(rig.reach(SupervisorState::Idle, 8.0));
  CHECK_EQUAL(2, result().move_id);
  CHECK_EQUAL(int(protocol::MoveOutcome::InPosition), int(result().outcome));
  for (int i = 0; i < 6; ++i) DOUBLES_EQUAL(second(i), pose()(i), i < 3 ? 5e-6 : 2e-5);
  // Velocity steps per period stay within the planning acceleration, acceleration steps within its jerk.
  const FirmwareConfig& c = rig.image().config;
  const double ts = c.ts;
  for (size_t k = 2; k < ref.size(); ++k) {
    for (int i = 0; i < 6; ++i) {
      const double a_max = 0.6 * kPlanAccelerationFraction * c.max_acceleration[i];
      const double j_max = 0.6 * kPlanAccelerationFraction * c.max_jerk[i];
      const double dv = std::fabs(ref[k](i) - ref[k - 1](i));
      const double da = std::fabs((ref[k](i) - ref[k - 1](i)) - (ref[k - 1](i) - ref[k - 2](i))) / ts;
      CHECK_TRUE(dv <= a_max * ts * 1.01 + 1e-7);
      CHECK_TRUE(da <= j_max * ts * 1.05 + 1e-5);
    }
  }
}

// Re-targeting refused: during a stop (Busy), and with a speed scale below the running move's velocity.
TEST(Operator, ReTargetingRules) {
  boot();
  const Vector6<double> h = home();
  CHECK_TRUE(move(h + offset(0.06, 0, 0, 0, 0, 0), 1) == AckReason::None);
  rig.run_for(0.4);
  CHECK_TRUE(move(h, 2, 0.02f) == AckReason::LimitExceeded);  // slower than the reference moves now
  CHECK_TRUE(state() == SupervisorState::Running);
  CHECK_TRUE(rig.mode(ModeCommandCode::Stop).accepted);
  CHECK_TRUE(move(h, 3) == AckReason::Busy);
  CHECK_TRUE(rig.reach(SupervisorState::Idle, 5.0));
  CHECK_TRUE(result().move_id == 1 && result().outcome == protocol::MoveOutcome::Stopped);
}

// Jogging: the velocity ramps, the platform moves at the jog speed, stops by the deadman when the commands
// stop, and stops at a soft limit; a repeated counter does not keep it alive; tool-frame axes turn with
// the tool.
TEST(Operator, JoggingWithADeadmanAndSoftLimits) {
  boot();
  const FirmwareConfig& c = rig.image().config;
  const double x0 = pose()(0);
  CHECK_TRUE(jog(0.5, 0, 0).accepted);
  CHECK_TRUE(rig.app().motion().jogging());
  keep_jogging(0.5, 0, 0, 0.5);
  // Half the planning velocity, reached after a ramp at the planning acceleration; about 0.55 s of it.
  const double speed = 0.5 * kPlanVelocityFraction * c.max_velocity[0];
  DOUBLES_EQUAL(speed, rig.app().last_cycle().pose_rate(0), 0.05 * speed);
  const double travelled = pose()(0) - x0;
  CHECK_TRUE(travelled > 0.35 * speed && travelled < 0.6 * speed);
  CHECK_EQUAL(int(protocol::ControllerState::Jogging), int(rig.supervisor().last_status().state));
  // No more commands: the deadman (0.2 s), the ramp down, Idle, holding still where the jog's reference
  // stopped.
  CHECK_TRUE(rig.reach(SupervisorState::Idle, 1.0));
  rig.run_for(0.5);
  const double stopped = pose()(0);
  DOUBLES_EQUAL(double(rig.app().last_cycle().reference(0)), stopped, 5e-6);
  rig.run_for(0.3);
  DOUBLES_EQUAL(stopped, pose()(0), 5e-6);  // the 5 µm of "in position"
  // A soft limit 5 mm ahead: the jog stops there.
  CHECK_TRUE(rig.answer(protocol::SoftLimitSet{0, float(stopped - 0.05), float(stopped + 0.005)}).accepted);
  CHECK_TRUE(jog(1, 0, 0).accepted);
  keep_jogging(1, 0, 0, 1.5);
  CHECK_TRUE(pose()(0) < stopped + 0.005 + 5e-5);
  CHECK_TRUE(pose()(0) > stopped + 0.005 - 5e-4);
  CHECK_TRUE(rig.reach(SupervisorState::Idle, 1.0));
  // A stuck sender repeats one frame: the deadman still runs out.
  const protocol::JogCommand stuck{{0, -0.3f, 0, 0, 0, 0}, protocol::JogFrame::Work, counter++};
  CHECK_TRUE(rig.answer(stuck).accepted);
  bool idle_again = false;
  for (int k = 0; k < 20 && !idle_again; ++k) {
    rig.send(stuck);
    rig.run_for(0.05);
    idle_again = state() == SupervisorState::Idle;
  }
  CHECK_TRUE(idle_again);
  // Tool frame yawed 1.2 rad: jogging along the tool's −x moves along (−cos 1.2, −sin 1.2) of the work frame
  // (away from the x limit the platform is at).
  CHECK_TRUE(orientation(FrameId::Tool, 0, 0, 1.2) == AckReason::None);
  const Vector6<double> before = pose();
  CHECK_TRUE(jog(-0.5, 0, 0, protocol::JogFrame::Tool).accepted);
  keep_jogging(-0.5, 0, 0, 0.5, protocol::JogFrame::Tool);
  CHECK_TRUE(rig.reach(SupervisorState::Idle, 1.0));
  const double dx = pose()(0) - before(0), dy = pose()(1) - before(1);
  CHECK_TRUE(dx < -0.005 && dy < -0.015);
  DOUBLES_EQUAL(std::tan(1.2), dy / dx, 0.02 * std::tan(1.2));
  DOUBLES_EQUAL(before(5), pose()(5), 5e-5);  // a translation: the orientation stays
}

// A stream or a move is not interrupted by a jog; a jog is refused while disarmed.
TEST(Operator, JogRefusals) {
  rig.launch(home());
  CHECK_TRUE(rig.reach(SupervisorState::Idle, 10.0));
  CHECK_TRUE(jog(0.5, 0, 0).reason == AckReason::WrongState);
  CHECK_TRUE(rig.mode(ModeCommandCode::Arm).accepted);
  CHECK_TRUE(move(home() + offset(0.03, 0, 0, 0, 0, 0), 1) == AckReason::None);
  CHECK_TRUE(jog(0.5, 0, 0).reason == AckReason::Busy);
}

// Queries: the measured leg lengths (those of the plant's pose, to the wire's µm) and the drives' states.
TEST(Operator, LegLengthsAndDriveStatesOnRequest) {
  boot();
  rig.send(protocol::Query{protocol::QueryItem::LegLengths, 1});
  rig.send(protocol::Query{protocol::QueryItem::DriveStates, 2});
  rig.run_for(0.01);
  const sim::Reports& r = rig.supervisor().reports();
  CHECK_EQUAL(1u, r.leg_reports);
  CHECK_EQUAL(1u, r.drive_reports);
  for (int i = 0; i < 6; ++i) {
    DOUBLES_EQUAL(rig.platform().plant().lengths()(i), r.legs[i], 2e-6);
    CHECK_TRUE(r.drives.drive[i] == protocol::DriveState402::OperationEnabled);
  }
}

// A trapezoidal move re-targeted just before its cruise (v0 near V, a0 = A: zeroing the acceleration at
// the planning jerk must pass V): accepted, the reference's x velocity exceeds the planning V by at most
// A^2/(2J) and stays below the configured limit, and the new target is reached in position.
TEST(Operator, ATrapezoidIsReTargetedJustBeforeItsCruise) {
  boot();
  const Vector6<double> h = home();
  const FirmwareConfig& c = rig.image().config;
  const double scale = 0.3;
  const double V = scale * kPlanVelocityFraction * c.max_velocity[0];
  const double A = scale * kPlanAccelerationFraction * c.max_acceleration[0];
  const double J = scale * kPlanAccelerationFraction * c.max_jerk[0];
  CHECK_TRUE(move(h + offset(0.08, 0, 0, 0, 0, 0), 1, float(scale)) == AckReason::None);
  rig.run_until([&] { return rig.app().last_cycle().reference_rate(0) > V - A * A / (2 * J) * 0.5; }, 1.0);
  const double v0 = rig.app().last_cycle().reference_rate(0);
  CHECK_TRUE(v0 < V * 0.999);  // still accelerating at A
  double peak = 0;
  rig.on_cycle = [&] { peak = std::fmax(peak, double(rig.app().last_cycle().reference_rate(0))); };
  const Vector6<double> second = h + offset(0.06, 0.02, 0, 0, 0, 0);
  CHECK_TRUE(move(second, 2, float(scale)) == AckReason::None);
  CHECK_TRUE(rig.reach(SupervisorState::Idle, 8.0));
  CHECK_TRUE(peak > V * 1.0001 && peak <= V + A * A / (2 * J) * 1.01);
  CHECK_TRUE(peak < scale * c.max_velocity[0]);
  CHECK_EQUAL(int(protocol::MoveOutcome::InPosition), int(result().outcome));
  for (int i = 0; i < 6; ++i) DOUBLES_EQUAL(second(i), pose()(i), i < 3 ? 5e-6 : 2e-5);
}
