#include "firmware/protocol/protocol.hpp"

#include <cmath>
#include <cstring>

#include "platform/round_to_int.hpp"

namespace sixdof::protocol {

namespace {

using hal::CanFrame;

// ---------------------------------------------------------------------------------------------
// The table. Every number here is also in sixdof.dbc; tests/unit/test_protocol.cpp compares them.

// Written with integers only: in the MCU builds an unsuffixed constant is a float
// (-fsingle-precision-constant), and the table must hold the same doubles there as on the host.
constexpr double ratio(int64_t numerator, int64_t denominator) { return double(numerator) / double(denominator); }

constexpr int32_t nearest_int(double x) { return static_cast<int32_t>(x >= 0 ? x + ratio(1, 2) : x - ratio(1, 2)); }

constexpr SignalDef scaled(const char* name, uint8_t start, uint8_t length, bool is_signed, double factor,
                           double offset, double min, double max, const char* unit) {
  return SignalDef{name,
                   start,
                   length,
                   is_signed,
                   factor,
                   offset,
                   min,
                   max,
                   unit,
                   nullptr,
                   0,
                   nearest_int((min - offset) / factor),
                   nearest_int((max - offset) / factor),
                   static_cast<float>(factor),
                   static_cast<float>(offset)};
}

/// An unsigned integer signal, factor 1, offset 0, range [min, max].
constexpr SignalDef integer(const char* name, uint8_t start, uint8_t length, int32_t min, int32_t max) {
  return scaled(name, start, length, false, 1, 0, min, max, "");
}

/// An enumerated signal: range from the first to the last entry of its (ascending) value table.
template <size_t N>
constexpr SignalDef enumerated(const char* name, uint8_t start, uint8_t length, const ValueDef (&values)[N]) {
  SignalDef s = integer(name, start, length, values[0].raw, values[N - 1].raw);
  s.values = values;
  s.value_count = static_cast<uint8_t>(N);
  return s;
}

// Poses: 18-bit signed, 10 µm / 10 µrad per step.
constexpr double kPoseStep = ratio(1, 100000);
constexpr double kPositionMax = 1;                 // m
constexpr double kOrientationMax = ratio(13, 10);  // rad (74.5 deg)

constexpr SignalDef position(const char* name, uint8_t start) {
  return scaled(name, start, 18, true, kPoseStep, 0, -kPositionMax, kPositionMax, "m");
}
constexpr SignalDef angle(const char* name, uint8_t start) {
  return scaled(name, start, 18, true, kPoseStep, 0, -kOrientationMax, kOrientationMax, "rad");
}
// Telemetry, soft limits, leg lengths: 1 µm / 1 µrad per step, 28-bit signed (21-bit unsigned for legs).
// Ranges of at most ±4,000,000 steps (±4 m, ±3.2 rad): decoding (raw · factor) and encoding (value /
// factor) in float round twice, a relative error of at most 2·2⁻²⁴, which stays below half a step there,
// so every raw value survives decode → encode.
constexpr double kFineStep = ratio(1, 1000000);
constexpr SignalDef fine_position(const char* name, uint8_t start) {
  return scaled(name, start, 28, true, kFineStep, 0, -4, 4, "m");
}
constexpr SignalDef fine_angle(const char* name, uint8_t start) {
  return scaled(name, start, 28, true, kFineStep, 0, -ratio(32, 10), ratio(32, 10), "rad");
}
/// A soft limit: m for x, y, z, rad for roll, pitch, yaw (the DBC's unit says both).
constexpr SignalDef fine_limit(const char* name, uint8_t start) {
  return scaled(name, start, 28, true, kFineStep, 0, -4, 4, "m|rad");
}
constexpr SignalDef leg_length(const char* name, uint8_t start) {
  return scaled(name, start, 21, false, kFineStep, 0, 0, ratio(2097151, 1000000), "m");
}
/// A jog velocity: a fraction of the configured limit, 9-bit signed, steps of 1/255.
constexpr SignalDef jog_velocity(const char* name, uint8_t start) {
  return scaled(name, start, 9, true, ratio(1, 255), 0, -1, 1, "");
}
constexpr SignalDef fraction(const char* name, uint8_t start, double min) {
  return scaled(name, start, 8, false, ratio(1, 200), 0, min, 1, "");
}

constexpr ValueDef kEStopReasonValues[] = {
    {0, "Unspecified"}, {1, "OperatorButton"}, {2, "SupervisorSoftware"}, {3, "SafetyMonitor"}};
constexpr ValueDef kModeCommandValues[] = {{1, "Arm"},       {2, "Disarm"},   {3, "ResetFault"},
                                           {4, "SelectMpc"}, {5, "SelectPi"}, {6, "Stop"}};
constexpr ValueDef kProfileValues[] = {{0, "Trapezoid"}, {1, "SCurve"}};
constexpr ValueDef kAcceptedValues[] = {{0, "Rejected"}, {1, "Accepted"}};
constexpr ValueDef kAckReasonValues[] = {{0, "None"},       {1, "OutOfWorkspace"},  {2, "LimitExceeded"},
                                         {3, "WrongState"}, {4, "Malformed"},       {5, "UnknownCommand"},
                                         {6, "Busy"},       {7, "NearSingularity"}, {8, "MoveIdMismatch"}};
constexpr ValueDef kStateValues[] = {{0, "Boot"},     {1, "Configuring"}, {2, "Disarmed"}, {3, "Arming"},
                                     {4, "Armed"},    {5, "Moving"},      {6, "Streaming"}, {7, "Stopping"},
                                     {8, "Fault"},    {9, "EStop"},       {10, "Jogging"}};
constexpr ValueDef kReachableValues[] = {{0, "Unreachable"}, {1, "Reachable"}};
constexpr ValueDef kFrameValues[] = {{0, "Work"}, {1, "Tool"}, {2, "Pivot"}};
constexpr ValueDef kOrientedFrameValues[] = {{0, "Work"}, {1, "Tool"}};  // a pivot is a point
constexpr ValueDef kAxisValues[] = {{0, "X"}, {1, "Y"}, {2, "Z"}, {3, "Roll"}, {4, "Pitch"}, {5, "Yaw"}};
constexpr ValueDef kQueryValues[] = {{0, "WorkFrame"},  {1, "ToolFrame"},  {2, "Pivot"},
                                     {3, "SoftLimits"}, {4, "LegLengths"}, {5, "DriveStates"}};
constexpr ValueDef kOutcomeValues[] = {{0, "InPosition"}, {1, "NotInPosition"}, {2, "Stopped"}, {3, "Retargeted"}};
constexpr ValueDef kLimitValues[] = {{0, "None"},      {1, "SoftLimit"},   {2, "Workspace"},
                                     {3, "Leg"}, {4, "Singularity"}, {5, "Profile"}};
constexpr ValueDef kDriveStateValues[] = {
    {0, "NotReadyToSwitchOn"}, {1, "SwitchOnDisabled"},    {2, "ReadyToSwitchOn"}, {3, "SwitchedOn"}, {4, "OperationEnabled"},
    {5, "QuickStopActive"},    {6, "FaultReactionActive"}, {7, "Fault"},           {8, "Unknown"}};
constexpr ValueDef kJogFrameValues[] = {{0, "Work"}, {1, "Tool"}};
constexpr ValueDef kFaultValues[] = {{0, "None"},
                                     {1, "DriveFault"},
                                     {2, "DriveHeartbeatLost"},
                                     {3, "DriveTpdoTimeout"},
                                     {4, "SupervisorHeartbeatLost"},
                                     {5, "FkNotConverged"},
                                     {6, "NearSingularity"},
                                     {7, "LegLimit"},
                                     {8, "GainTableInvalid"},
                                     {9, "Overrun"},
                                     {10, "BusOff"},
                                     {11, "EStop"},
                                     {12, "ConfigInvalid"},
                                     {13, "HomingFailed"},
                                     {14, "BusDown"}};
constexpr ValueDef kControllerValues[] = {{0, "Mpc"}, {1, "Pi"}};

constexpr SignalDef kEStopSignals[] = {enumerated("Reason", 0, 8, kEStopReasonValues),
                                       integer("Counter", 8, 8, 0, 255)};

constexpr SignalDef kPositionSequence[] = {position("X", 0), position("Y", 18), position("Z", 36),
                                           integer("Sequence", 56, 8, 0, 255)};
constexpr SignalDef kOrientationSequence[] = {angle("Roll", 0), angle("Pitch", 18), angle("Yaw", 36),
                                              integer("Sequence", 56, 8, 0, 255)};
constexpr SignalDef kPositionMoveId[] = {position("X", 0), position("Y", 18), position("Z", 36),
                                         integer("MoveId", 56, 8, 0, 255)};
constexpr SignalDef kOrientationMoveId[] = {angle("Roll", 0), angle("Pitch", 18), angle("Yaw", 36),
                                            integer("MoveId", 56, 8, 0, 255)};
constexpr SignalDef kPoseXY[] = {fine_position("X", 0), fine_position("Y", 28), integer("Cycle", 56, 8, 0, 255)};
constexpr SignalDef kPoseZRoll[] = {fine_position("Z", 0), fine_angle("Roll", 28), integer("Cycle", 56, 8, 0, 255)};
constexpr SignalDef kPosePitchYaw[] = {fine_angle("Pitch", 0), fine_angle("Yaw", 28), integer("Cycle", 56, 8, 0, 255)};

constexpr SignalDef kJogSignals[] = {jog_velocity("VX", 0),     jog_velocity("VY", 9),
                                     jog_velocity("VZ", 18),    jog_velocity("VRoll", 27),
                                     jog_velocity("VPitch", 36), jog_velocity("VYaw", 45),
                                     enumerated("Frame", 54, 1, kJogFrameValues), integer("Counter", 56, 8, 0, 255)};

constexpr SignalDef kFramePosition[] = {enumerated("Frame", 0, 8, kFrameValues), position("X", 8), position("Y", 26),
                                        position("Z", 44)};
constexpr SignalDef kFrameOrientation[] = {enumerated("Frame", 0, 8, kOrientedFrameValues), angle("Roll", 8),
                                           angle("Pitch", 26), angle("Yaw", 44)};
constexpr SignalDef kSoftLimitSignals[] = {enumerated("Axis", 0, 8, kAxisValues), fine_limit("Lower", 8),
                                           fine_limit("Upper", 36)};
constexpr SignalDef kQuerySignals[] = {enumerated("Item", 0, 8, kQueryValues), integer("Tag", 8, 8, 0, 255)};

constexpr SignalDef kMoveResultSignals[] = {
    integer("MoveId", 0, 8, 0, 255), enumerated("Outcome", 8, 8, kOutcomeValues),
    scaled("PositionError", 16, 24, false, kFineStep, 0, 0, 4, "m"),
    scaled("OrientationError", 40, 24, false, kFineStep, 0, 0, 4, "rad")};
constexpr SignalDef kCheckResultSignals[] = {integer("MoveId", 0, 8, 0, 255),
                                             enumerated("Reachable", 8, 1, kReachableValues),
                                             enumerated("Reason", 16, 8, kAckReasonValues),
                                             enumerated("Limit", 24, 8, kLimitValues),
                                             integer("Index", 32, 8, 0, 5),
                                             fraction("PathFraction", 40, 0)};
constexpr SignalDef kLegs123[] = {leg_length("Leg1", 0), leg_length("Leg2", 21), leg_length("Leg3", 42)};
constexpr SignalDef kLegs456[] = {leg_length("Leg4", 0), leg_length("Leg5", 21), leg_length("Leg6", 42)};
constexpr SignalDef kDriveStateSignals[] = {
    enumerated("Drive1", 0, 4, kDriveStateValues),  enumerated("Drive2", 4, 4, kDriveStateValues),
    enumerated("Drive3", 8, 4, kDriveStateValues),  enumerated("Drive4", 12, 4, kDriveStateValues),
    enumerated("Drive5", 16, 4, kDriveStateValues), enumerated("Drive6", 20, 4, kDriveStateValues)};

constexpr SignalDef kHeartbeatSignals[] = {integer("Counter", 0, 8, 0, 255)};

constexpr SignalDef kModeCommandSignals[] = {enumerated("Command", 0, 8, kModeCommandValues),
                                             integer("Counter", 8, 8, 0, 255)};

constexpr SignalDef kMoveExecuteSignals[] = {
    integer("MoveId", 0, 8, 0, 255), enumerated("Profile", 8, 2, kProfileValues),
    fraction("VelocityScale", 16, ratio(1, 200)), fraction("AccelerationScale", 24, ratio(1, 200)),
    fraction("JerkScale", 32, ratio(1, 200))};

constexpr SignalDef kCommandAckSignals[] = {
    integer("AckedId", 0, 11, 0, 2047), enumerated("Accepted", 11, 1, kAcceptedValues),
    enumerated("Reason", 16, 8, kAckReasonValues), integer("Tag", 24, 8, 0, 255)};

constexpr SignalDef kStatusSignals[] = {enumerated("State", 0, 8, kStateValues),
                                        enumerated("FaultCode", 8, 8, kFaultValues),
                                        enumerated("Controller", 16, 1, kControllerValues),
                                        integer("DrivesEnabled", 17, 1, 0, 1),
                                        integer("MoveActive", 18, 1, 0, 1),
                                        integer("InPosition", 19, 1, 0, 1),
                                        integer("LimitActive", 20, 1, 0, 1),
                                        integer("HeartbeatOk", 21, 1, 0, 1),
                                        integer("MoveId", 24, 8, 0, 255),
                                        integer("FaultNode", 32, 8, 0, 127),
                                        integer("Counter", 40, 8, 0, 255)};

constexpr SignalDef kCycleStatsSignals[] = {
    scaled("CycleTime", 0, 16, false, ratio(1, 1000000), 0, 0, ratio(65535, 1000000), "s"),
    scaled("ComputeTime", 16, 16, false, ratio(1, 1000000), 0, 0, ratio(65535, 1000000), "s"),
    integer("FkIterations", 32, 4, 0, 15), integer("Overruns", 36, 12, 0, 4095), fraction("BusLoad", 48, 0)};

template <size_t N>
constexpr MessageDef message(MessageKind kind, const char* name, uint32_t id, uint8_t dlc, const char* sender,
                             const SignalDef (&signals)[N]) {
  const bool from_supervisor = sender[0] == 'S';
  return MessageDef{
      kind, name, id, dlc, sender, from_supervisor ? "CONTROLLER" : "SUPERVISOR", signals, static_cast<uint8_t>(N)};
}

constexpr const char* kSup = "SUPERVISOR";
constexpr const char* kCtl = "CONTROLLER";

// In MessageKind order (which is identifier order).
constexpr MessageDef kMessages[] = {
    message(MessageKind::EStop, "EStop", kIdEStop, 2, kSup, kEStopSignals),
    message(MessageKind::StreamSetpointPosition, "StreamSetpointPosition", kIdStreamSetpointPosition, 8, kSup,
            kPositionSequence),
    message(MessageKind::StreamSetpointOrientation, "StreamSetpointOrientation", kIdStreamSetpointOrientation, 8, kSup,
            kOrientationSequence),
    message(MessageKind::JogCommand, "JogCommand", kIdJogCommand, 8, kSup, kJogSignals),
    message(MessageKind::SupervisorHeartbeat, "SupervisorHeartbeat", kIdSupervisorHeartbeat, 1, kSup,
            kHeartbeatSignals),
    message(MessageKind::ModeCommand, "ModeCommand", kIdModeCommand, 2, kSup, kModeCommandSignals),
    message(MessageKind::MoveTargetPosition, "MoveTargetPosition", kIdMoveTargetPosition, 8, kSup, kPositionMoveId),
    message(MessageKind::MoveTargetOrientation, "MoveTargetOrientation", kIdMoveTargetOrientation, 8, kSup,
            kOrientationMoveId),
    message(MessageKind::MoveExecute, "MoveExecute", kIdMoveExecute, 5, kSup, kMoveExecuteSignals),
    message(MessageKind::MoveCheck, "MoveCheck", kIdMoveCheck, 5, kSup, kMoveExecuteSignals),
    message(MessageKind::FrameSetPosition, "FrameSetPosition", kIdFrameSetPosition, 8, kSup, kFramePosition),
    message(MessageKind::FrameSetOrientation, "FrameSetOrientation", kIdFrameSetOrientation, 8, kSup,
            kFrameOrientation),
    message(MessageKind::SoftLimitSet, "SoftLimitSet", kIdSoftLimitSet, 8, kSup, kSoftLimitSignals),
    message(MessageKind::Query, "Query", kIdQuery, 2, kSup, kQuerySignals),
    message(MessageKind::CommandAck, "CommandAck", kIdCommandAck, 4, kCtl, kCommandAckSignals),
    message(MessageKind::Status, "Status", kIdStatus, 6, kCtl, kStatusSignals),
    message(MessageKind::MoveResult, "MoveResult", kIdMoveResult, 8, kCtl, kMoveResultSignals),
    message(MessageKind::CheckResult, "CheckResult", kIdCheckResult, 6, kCtl, kCheckResultSignals),
    message(MessageKind::PoseActualXY, "PoseActualXY", kIdPoseActualXY, 8, kCtl, kPoseXY),
    message(MessageKind::PoseActualZRoll, "PoseActualZRoll", kIdPoseActualZRoll, 8, kCtl, kPoseZRoll),
    message(MessageKind::PoseActualPitchYaw, "PoseActualPitchYaw", kIdPoseActualPitchYaw, 8, kCtl, kPosePitchYaw),
    message(MessageKind::PoseReferenceXY, "PoseReferenceXY", kIdPoseReferenceXY, 8, kCtl, kPoseXY),
    message(MessageKind::PoseReferenceZRoll, "PoseReferenceZRoll", kIdPoseReferenceZRoll, 8, kCtl, kPoseZRoll),
    message(MessageKind::PoseReferencePitchYaw, "PoseReferencePitchYaw", kIdPoseReferencePitchYaw, 8, kCtl,
            kPosePitchYaw),
    message(MessageKind::FrameReportPosition, "FrameReportPosition", kIdFrameReportPosition, 8, kCtl, kFramePosition),
    message(MessageKind::FrameReportOrientation, "FrameReportOrientation", kIdFrameReportOrientation, 8, kCtl,
            kFrameOrientation),
    message(MessageKind::SoftLimitReport, "SoftLimitReport", kIdSoftLimitReport, 8, kCtl, kSoftLimitSignals),
    message(MessageKind::LegLengths123, "LegLengths123", kIdLegLengths123, 8, kCtl, kLegs123),
    message(MessageKind::LegLengths456, "LegLengths456", kIdLegLengths456, 8, kCtl, kLegs456),
    message(MessageKind::DriveStates, "DriveStates", kIdDriveStates, 3, kCtl, kDriveStateSignals),
    message(MessageKind::CycleStats, "CycleStats", kIdCycleStats, 7, kCtl, kCycleStatsSignals),
};
constexpr size_t kMessageCount = sizeof(kMessages) / sizeof(kMessages[0]);

/// Compile-time consistency of the table: order, identifier window, DLC, signals inside the DLC and
/// not overlapping, ranges representable in their widths, value tables ascending.
constexpr bool table_is_consistent() {
  for (size_t i = 0; i < kMessageCount; ++i) {
    const MessageDef& m = kMessages[i];
    if (static_cast<size_t>(m.kind) != i + 1) return false;
    if (m.id < 0x010 || m.id > 0x07F || m.dlc > 8) return false;
    if (i > 0 && kMessages[i - 1].id >= m.id) return false;
    uint64_t used = 0;
    for (size_t j = 0; j < m.signal_count; ++j) {
      const SignalDef& s = m.signals[j];
      if (s.length == 0 || s.length > 32 || s.start + s.length > m.dlc * 8) return false;
      const uint64_t mask = ((uint64_t{1} << s.length) - 1) << s.start;
      if (used & mask) return false;
      used |= mask;
      const int64_t lo = s.is_signed ? -(int64_t{1} << (s.length - 1)) : 0;
      const int64_t hi = s.is_signed ? (int64_t{1} << (s.length - 1)) - 1 : (int64_t{1} << s.length) - 1;
      if (s.raw_min < lo || s.raw_max > hi || s.raw_min > s.raw_max) return false;
      for (size_t k = 1; k < s.value_count; ++k) {
        if (s.values[k - 1].raw >= s.values[k].raw) return false;
      }
    }
  }
  return true;
}
static_assert(table_is_consistent(), "protocol signal table is inconsistent");

// ---------------------------------------------------------------------------------------------
// Bit packing.

constexpr uint64_t low_mask(uint8_t length) { return length >= 64 ? ~uint64_t{0} : (uint64_t{1} << length) - 1; }

bool in_table(const SignalDef& s, int32_t raw) {
  for (uint8_t k = 0; k < s.value_count; ++k) {
    if (s.values[k].raw == raw) return true;
  }
  return false;
}

/// The raw value of a real signal: finite, rounded half away from zero, within the raw range; false when
/// it is out of range. The Packer and the pose-pair encoder share it.
bool raw_of(const SignalDef& s, float phys, int32_t* raw) {
  if (!std::isfinite(phys)) return false;
  const float steps = (phys - s.offset_f) / s.factor_f;
  if (!(steps > -1.0e9f && steps < 1.0e9f)) return false;
  *raw = sixdof::round_to_int(steps);  // |steps| < 1e9: checked above
  return *raw >= s.raw_min && *raw <= s.raw_max;
}

/// Writes the signals of one message in table order; the first error sticks.
class Packer {
 public:
  explicit Packer(MessageKind kind) : def_(kMessages[static_cast<size_t>(kind) - 1]) {}

  void real(float phys) {
    const SignalDef* s = next();
    if (s == nullptr) return;
    int32_t raw = 0;
    if (!raw_of(*s, phys, &raw)) return fail(Result::OutOfRange);
    put(*s, raw);
  }

  void integer(int32_t raw) {
    const SignalDef* s = next();
    if (s == nullptr) return;
    if (s->values != nullptr) {
      if (!in_table(*s, raw)) return fail(Result::BadValue);
    } else if (raw < s->raw_min || raw > s->raw_max) {
      return fail(Result::OutOfRange);
    }
    put(*s, raw);
  }

  void fail(Result r) {
    if (result_ == Result::Ok) result_ = r;
  }

  Result finish(CanFrame* out) {
    if (out == nullptr) return Result::NullArgument;
    if (next_ != def_.signal_count) fail(Result::BadValue);  // table/code mismatch (caught by the tests)
    if (result_ != Result::Ok) return result_;
    CanFrame f;
    f.id = def_.id;
    f.dlc = def_.dlc;
    f.extended = false;
    f.rtr = false;
    for (uint8_t i = 0; i < 8; ++i) f.data[i] = i < def_.dlc ? static_cast<uint8_t>(bits_ >> (8 * i)) : 0;
    *out = f;
    return Result::Ok;
  }

 private:
  const SignalDef* next() {
    if (next_ >= def_.signal_count) {
      fail(Result::BadValue);
      return nullptr;
    }
    return &def_.signals[next_++];
  }
  void put(const SignalDef& s, int32_t raw) {
    bits_ |= (static_cast<uint64_t>(static_cast<uint32_t>(raw)) & low_mask(s.length)) << s.start;
  }

  const MessageDef& def_;
  uint8_t next_ = 0;
  uint64_t bits_ = 0;
  Result result_ = Result::Ok;
};

/// Checks a frame against one message's definition and reads its signals in table order.
class Unpacker {
 public:
  Unpacker(MessageKind kind, const CanFrame& f) : def_(kMessages[static_cast<size_t>(kind) - 1]) {
    if (f.extended || f.rtr) {
      result_ = Result::WrongFrameType;
    } else if (f.id != def_.id) {
      result_ = Result::WrongId;
    } else if (f.dlc != def_.dlc) {
      result_ = Result::WrongLength;
    } else {
      for (uint8_t i = 0; i < def_.dlc; ++i) bits_ |= static_cast<uint64_t>(f.data[i]) << (8 * i);
      uint64_t used = 0;
      for (uint8_t j = 0; j < def_.signal_count; ++j) {
        used |= low_mask(def_.signals[j].length) << def_.signals[j].start;
      }
      if ((bits_ & ~used) != 0) result_ = Result::BadValue;  // reserved bits must be 0
    }
  }

  float real() {
    const SignalDef* s = next();
    if (s == nullptr) return 0.0f;
    const int32_t raw = extract(*s);
    if (raw < s->raw_min || raw > s->raw_max) {
      fail(Result::OutOfRange);
      return 0.0f;
    }
    return static_cast<float>(raw) * s->factor_f + s->offset_f;
  }

  int32_t integer() {
    const SignalDef* s = next();
    if (s == nullptr) return 0;
    const int32_t raw = extract(*s);
    if (s->values != nullptr) {
      if (!in_table(*s, raw)) fail(Result::BadValue);
    } else if (raw < s->raw_min || raw > s->raw_max) {
      fail(Result::OutOfRange);
    }
    return result_ == Result::Ok ? raw : 0;
  }

  uint8_t u8() { return static_cast<uint8_t>(integer()); }
  bool flag() { return integer() != 0; }

  void fail(Result r) {
    if (result_ == Result::Ok) result_ = r;
  }

  template <typename M>
  Result finish(const M& m, M* out) {
    if (next_ != def_.signal_count) fail(Result::BadValue);
    if (result_ == Result::Ok) *out = m;
    return result_;
  }

 private:
  const SignalDef* next() {
    if (next_ >= def_.signal_count) {
      fail(Result::BadValue);
      return nullptr;
    }
    return &def_.signals[next_++];
  }
  int32_t extract(const SignalDef& s) const {
    const uint64_t field = (bits_ >> s.start) & low_mask(s.length);
    if (s.is_signed && (field >> (s.length - 1)) != 0) {
      return static_cast<int32_t>(static_cast<int64_t>(field) - (int64_t{1} << s.length));
    }
    return static_cast<int32_t>(field);
  }

  const MessageDef& def_;
  uint8_t next_ = 0;
  uint64_t bits_ = 0;
  Result result_ = Result::Ok;
};

// The pose halves share one layout: three 18-bit axes and an 8-bit tag.
struct Triple {
  float a = 0, b = 0, c = 0;
  uint8_t tag = 0;
};

Result encode_triple(MessageKind kind, float a, float b, float c, uint8_t tag, CanFrame* out) {
  Packer p(kind);
  p.real(a);
  p.real(b);
  p.real(c);
  p.integer(tag);
  return p.finish(out);
}

Result decode_triple(MessageKind kind, const CanFrame& f, Triple* out) {
  Unpacker u(kind, f);
  Triple t;
  t.a = u.real();
  t.b = u.real();
  t.c = u.real();
  t.tag = u.u8();
  return u.finish(t, out);
}

/// All pose halves are {a, b, c, tag} aggregates.
template <typename M>
Result decode_pose(MessageKind kind, const CanFrame& f, M* out) {
  if (out == nullptr) return Result::NullArgument;
  Triple t;
  const Result r = decode_triple(kind, f, &t);
  if (r == Result::Ok) *out = M{t.a, t.b, t.c, t.tag};
  return r;
}

/// The telemetry poses: two axes and the cycle, {a, b, cycle} aggregates. The six pose frames go out
/// every telemetry period: a direct encoding of their fixed layout (two real signals, then the 8-bit
/// cycle, as kPoseXY/kPoseZRoll/kPosePitchYaw say: checked below), not the Packer's signal-by-signal
/// walk — a third of the telemetry's share of the Cortex-M4 cycle.
Result encode_pair(MessageKind kind, float a, float b, uint8_t cycle, CanFrame* out) {
  if (out == nullptr) return Result::NullArgument;
  const MessageDef& d = kMessages[static_cast<size_t>(kind) - 1];
  const SignalDef* s = d.signals;
  int32_t ra = 0, rb = 0;
  if (!raw_of(s[0], a, &ra) || !raw_of(s[1], b, &rb)) return Result::OutOfRange;
  const uint64_t bits = (static_cast<uint64_t>(static_cast<uint32_t>(ra)) & low_mask(s[0].length)) << s[0].start |
                        (static_cast<uint64_t>(static_cast<uint32_t>(rb)) & low_mask(s[1].length)) << s[1].start |
                        static_cast<uint64_t>(cycle) << s[2].start;
  CanFrame f;
  f.id = d.id;
  f.dlc = d.dlc;
  f.extended = false;
  f.rtr = false;
  for (uint8_t i = 0; i < 8; ++i) f.data[i] = static_cast<uint8_t>(bits >> (8 * i));
  *out = f;
  return Result::Ok;
}
/// encode_pair's layout assumption, for each message it encodes.
constexpr bool is_pair(const MessageDef& m) {
  return m.signal_count == 3 && m.dlc == 8 && m.signals[0].values == nullptr && m.signals[1].values == nullptr &&
         m.signals[2].length == 8 && m.signals[2].raw_min == 0 && m.signals[2].raw_max == 255;
}
static_assert(is_pair(kMessages[static_cast<size_t>(MessageKind::PoseActualXY) - 1]) &&
                  is_pair(kMessages[static_cast<size_t>(MessageKind::PoseActualZRoll) - 1]) &&
                  is_pair(kMessages[static_cast<size_t>(MessageKind::PoseActualPitchYaw) - 1]) &&
                  is_pair(kMessages[static_cast<size_t>(MessageKind::PoseReferenceXY) - 1]) &&
                  is_pair(kMessages[static_cast<size_t>(MessageKind::PoseReferenceZRoll) - 1]) &&
                  is_pair(kMessages[static_cast<size_t>(MessageKind::PoseReferencePitchYaw) - 1]),
              "encode_pair's layout");
template <typename M>
Result decode_pair(MessageKind kind, const CanFrame& f, M* out) {
  if (out == nullptr) return Result::NullArgument;
  Unpacker u(kind, f);
  const float a = u.real(), b = u.real();
  const uint8_t cycle = u.u8();
  return u.finish(M{a, b, cycle}, out);
}

/// A frame's half: which frame and three values, {frame, a, b, c} aggregates.
Result encode_frame_half(MessageKind kind, FrameId frame, float a, float b, float c, CanFrame* out) {
  Packer p(kind);
  p.integer(static_cast<int32_t>(frame));
  p.real(a);
  p.real(b);
  p.real(c);
  return p.finish(out);
}
template <typename M>
Result decode_frame_half(MessageKind kind, const CanFrame& f, M* out) {
  if (out == nullptr) return Result::NullArgument;
  Unpacker u(kind, f);
  const auto frame = static_cast<FrameId>(u.integer());
  const float a = u.real(), b = u.real(), c = u.real();
  return u.finish(M{frame, a, b, c}, out);
}

/// Soft limits: the axis, lower <= upper.
Result encode_limits(MessageKind kind, uint8_t axis, float lower, float upper, CanFrame* out) {
  Packer p(kind);
  p.integer(axis);
  p.real(lower);
  p.real(upper);
  if (!(lower <= upper)) p.fail(Result::BadValue);
  return p.finish(out);
}
template <typename M>
Result decode_limits(MessageKind kind, const CanFrame& f, M* out) {
  if (out == nullptr) return Result::NullArgument;
  Unpacker u(kind, f);
  const auto axis = u.u8();
  const float lower = u.real(), upper = u.real();
  if (!(lower <= upper)) u.fail(Result::BadValue);
  return u.finish(M{axis, lower, upper}, out);
}

/// MoveExecute and MoveCheck share their layout.
template <typename M>
Result encode_execute(MessageKind kind, const M& m, CanFrame* out) {
  Packer p(kind);
  p.integer(m.move_id);
  p.integer(static_cast<int32_t>(m.profile));
  p.real(m.velocity_scale);
  p.real(m.acceleration_scale);
  p.real(m.jerk_scale);
  return p.finish(out);
}
template <typename M>
Result decode_execute(MessageKind kind, const CanFrame& f, M* out) {
  if (out == nullptr) return Result::NullArgument;
  Unpacker u(kind, f);
  M m;
  m.move_id = u.u8();
  m.profile = static_cast<MotionProfile>(u.integer());
  m.velocity_scale = u.real();
  m.acceleration_scale = u.real();
  m.jerk_scale = u.real();
  return u.finish(m, out);
}

template <typename M>
Result encode_legs(MessageKind kind, const M& m, CanFrame* out) {
  Packer p(kind);
  for (float l : m.leg) p.real(l);
  return p.finish(out);
}
template <typename M>
Result decode_legs(MessageKind kind, const CanFrame& f, M* out) {
  if (out == nullptr) return Result::NullArgument;
  Unpacker u(kind, f);
  M m;
  for (float& l : m.leg) l = u.real();
  return u.finish(m, out);
}

}  // namespace

const char* to_string(Result r) {
  switch (r) {
    case Result::Ok:
      return "ok";
    case Result::WrongId:
      return "wrong identifier";
    case Result::WrongFrameType:
      return "wrong frame type";
    case Result::WrongLength:
      return "wrong length";
    case Result::OutOfRange:
      return "out of range";
    case Result::BadValue:
      return "bad value";
    case Result::NullArgument:
      return "null argument";
  }
  return "unknown";
}

// A switch, not a search of the table: it runs for every frame on the bus (the drives' too).
MessageKind classify(uint32_t id) {
  switch (id) {
    case kIdEStop:
      return MessageKind::EStop;
    case kIdStreamSetpointPosition:
      return MessageKind::StreamSetpointPosition;
    case kIdStreamSetpointOrientation:
      return MessageKind::StreamSetpointOrientation;
    case kIdJogCommand:
      return MessageKind::JogCommand;
    case kIdSupervisorHeartbeat:
      return MessageKind::SupervisorHeartbeat;
    case kIdModeCommand:
      return MessageKind::ModeCommand;
    case kIdMoveTargetPosition:
      return MessageKind::MoveTargetPosition;
    case kIdMoveTargetOrientation:
      return MessageKind::MoveTargetOrientation;
    case kIdMoveExecute:
      return MessageKind::MoveExecute;
    case kIdMoveCheck:
      return MessageKind::MoveCheck;
    case kIdFrameSetPosition:
      return MessageKind::FrameSetPosition;
    case kIdFrameSetOrientation:
      return MessageKind::FrameSetOrientation;
    case kIdSoftLimitSet:
      return MessageKind::SoftLimitSet;
    case kIdQuery:
      return MessageKind::Query;
    case kIdCommandAck:
      return MessageKind::CommandAck;
    case kIdStatus:
      return MessageKind::Status;
    case kIdMoveResult:
      return MessageKind::MoveResult;
    case kIdCheckResult:
      return MessageKind::CheckResult;
    case kIdPoseActualXY:
      return MessageKind::PoseActualXY;
    case kIdPoseActualZRoll:
      return MessageKind::PoseActualZRoll;
    case kIdPoseActualPitchYaw:
      return MessageKind::PoseActualPitchYaw;
    case kIdPoseReferenceXY:
      return MessageKind::PoseReferenceXY;
    case kIdPoseReferenceZRoll:
      return MessageKind::PoseReferenceZRoll;
    case kIdPoseReferencePitchYaw:
      return MessageKind::PoseReferencePitchYaw;
    case kIdFrameReportPosition:
      return MessageKind::FrameReportPosition;
    case kIdFrameReportOrientation:
      return MessageKind::FrameReportOrientation;
    case kIdSoftLimitReport:
      return MessageKind::SoftLimitReport;
    case kIdLegLengths123:
      return MessageKind::LegLengths123;
    case kIdLegLengths456:
      return MessageKind::LegLengths456;
    case kIdDriveStates:
      return MessageKind::DriveStates;
    case kIdCycleStats:
      return MessageKind::CycleStats;
    default:
      return MessageKind::None;
  }
}

MessageKind classify(const hal::CanFrame& frame) {
  return frame.extended || frame.rtr ? MessageKind::None : classify(frame.id);
}

const MessageDef* message_defs(size_t* count) {
  if (count != nullptr) *count = kMessageCount;
  return kMessages;
}

const MessageDef* message_def(MessageKind kind) {
  const size_t i = static_cast<size_t>(kind);
  return i >= 1 && i <= kMessageCount ? &kMessages[i - 1] : nullptr;
}

const char* value_name(MessageKind kind, const char* signal, int32_t raw) {
  const MessageDef* m = message_def(kind);
  for (uint8_t s = 0; m != nullptr && s < m->signal_count; ++s) {
    const SignalDef& sig = m->signals[s];
    if (std::strcmp(sig.name, signal) != 0) continue;
    for (uint8_t k = 0; k < sig.value_count; ++k) {
      if (sig.values[k].raw == raw) return sig.values[k].name;
    }
  }
  return "unknown";
}

// ---------------------------------------------------------------------------------------------

Result encode(const EStop& m, CanFrame* out) {
  Packer p(MessageKind::EStop);
  p.integer(static_cast<int32_t>(m.reason));
  p.integer(m.counter);
  return p.finish(out);
}

Result encode(const StreamSetpointPosition& m, CanFrame* out) {
  return encode_triple(MessageKind::StreamSetpointPosition, m.x, m.y, m.z, m.sequence, out);
}
Result encode(const StreamSetpointOrientation& m, CanFrame* out) {
  return encode_triple(MessageKind::StreamSetpointOrientation, m.roll, m.pitch, m.yaw, m.sequence, out);
}

Result encode(const SupervisorHeartbeat& m, CanFrame* out) {
  Packer p(MessageKind::SupervisorHeartbeat);
  p.integer(m.counter);
  return p.finish(out);
}

Result encode(const ModeCommand& m, CanFrame* out) {
  Packer p(MessageKind::ModeCommand);
  p.integer(static_cast<int32_t>(m.command));
  p.integer(m.counter);
  return p.finish(out);
}

Result encode(const MoveTargetPosition& m, CanFrame* out) {
  return encode_triple(MessageKind::MoveTargetPosition, m.x, m.y, m.z, m.move_id, out);
}
Result encode(const MoveTargetOrientation& m, CanFrame* out) {
  return encode_triple(MessageKind::MoveTargetOrientation, m.roll, m.pitch, m.yaw, m.move_id, out);
}

Result encode(const MoveExecute& m, CanFrame* out) { return encode_execute(MessageKind::MoveExecute, m, out); }
Result encode(const MoveCheck& m, CanFrame* out) { return encode_execute(MessageKind::MoveCheck, m, out); }

Result encode(const JogCommand& m, CanFrame* out) {
  Packer p(MessageKind::JogCommand);
  for (float v : m.velocity) p.real(v);
  p.integer(static_cast<int32_t>(m.frame));
  p.integer(m.counter);
  return p.finish(out);
}

Result encode(const FrameSetPosition& m, CanFrame* out) {
  return encode_frame_half(MessageKind::FrameSetPosition, m.frame, m.x, m.y, m.z, out);
}
Result encode(const FrameSetOrientation& m, CanFrame* out) {
  return encode_frame_half(MessageKind::FrameSetOrientation, m.frame, m.roll, m.pitch, m.yaw, out);
}
Result encode(const FrameReportPosition& m, CanFrame* out) {
  return encode_frame_half(MessageKind::FrameReportPosition, m.frame, m.x, m.y, m.z, out);
}
Result encode(const FrameReportOrientation& m, CanFrame* out) {
  return encode_frame_half(MessageKind::FrameReportOrientation, m.frame, m.roll, m.pitch, m.yaw, out);
}
Result encode(const SoftLimitSet& m, CanFrame* out) {
  return encode_limits(MessageKind::SoftLimitSet, m.axis, m.lower, m.upper, out);
}
Result encode(const SoftLimitReport& m, CanFrame* out) {
  return encode_limits(MessageKind::SoftLimitReport, m.axis, m.lower, m.upper, out);
}

Result encode(const Query& m, CanFrame* out) {
  Packer p(MessageKind::Query);
  p.integer(static_cast<int32_t>(m.item));
  p.integer(m.tag);
  return p.finish(out);
}

Result encode(const MoveResult& m, CanFrame* out) {
  Packer p(MessageKind::MoveResult);
  p.integer(m.move_id);
  p.integer(static_cast<int32_t>(m.outcome));
  p.real(m.position_error);
  p.real(m.orientation_error);
  return p.finish(out);
}

Result encode(const CheckResult& m, CanFrame* out) {
  Packer p(MessageKind::CheckResult);
  p.integer(m.move_id);
  p.integer(m.reachable ? 1 : 0);
  p.integer(static_cast<int32_t>(m.reason));
  p.integer(static_cast<int32_t>(m.limit));
  p.integer(m.index);
  p.real(m.path_fraction);
  if (m.reachable != (m.reason == AckReason::None)) p.fail(Result::BadValue);
  return p.finish(out);
}

Result encode(const LegLengths123& m, CanFrame* out) { return encode_legs(MessageKind::LegLengths123, m, out); }
Result encode(const LegLengths456& m, CanFrame* out) { return encode_legs(MessageKind::LegLengths456, m, out); }

Result encode(const DriveStates& m, CanFrame* out) {
  Packer p(MessageKind::DriveStates);
  for (DriveState402 d : m.drive) p.integer(static_cast<int32_t>(d));
  return p.finish(out);
}

Result encode(const CommandAck& m, CanFrame* out) {
  Packer p(MessageKind::CommandAck);
  p.integer(m.acked_id);
  p.integer(m.accepted ? 1 : 0);
  p.integer(static_cast<int32_t>(m.reason));
  p.integer(m.tag);
  if (m.accepted != (m.reason == AckReason::None)) p.fail(Result::BadValue);
  return p.finish(out);
}

Result encode(const Status& m, CanFrame* out) {
  Packer p(MessageKind::Status);
  p.integer(static_cast<int32_t>(m.state));
  p.integer(static_cast<int32_t>(m.fault));
  p.integer(static_cast<int32_t>(m.controller));
  p.integer(m.drives_enabled ? 1 : 0);
  p.integer(m.move_active ? 1 : 0);
  p.integer(m.in_position ? 1 : 0);
  p.integer(m.limit_active ? 1 : 0);
  p.integer(m.heartbeat_ok ? 1 : 0);
  p.integer(m.move_id);
  p.integer(m.fault_node);
  p.integer(m.counter);
  return p.finish(out);
}

Result encode(const PoseActualXY& m, CanFrame* out) {
  return encode_pair(MessageKind::PoseActualXY, m.x, m.y, m.cycle, out);
}
Result encode(const PoseActualZRoll& m, CanFrame* out) {
  return encode_pair(MessageKind::PoseActualZRoll, m.z, m.roll, m.cycle, out);
}
Result encode(const PoseActualPitchYaw& m, CanFrame* out) {
  return encode_pair(MessageKind::PoseActualPitchYaw, m.pitch, m.yaw, m.cycle, out);
}
Result encode(const PoseReferenceXY& m, CanFrame* out) {
  return encode_pair(MessageKind::PoseReferenceXY, m.x, m.y, m.cycle, out);
}
Result encode(const PoseReferenceZRoll& m, CanFrame* out) {
  return encode_pair(MessageKind::PoseReferenceZRoll, m.z, m.roll, m.cycle, out);
}
Result encode(const PoseReferencePitchYaw& m, CanFrame* out) {
  return encode_pair(MessageKind::PoseReferencePitchYaw, m.pitch, m.yaw, m.cycle, out);
}

Result encode(const CycleStats& m, CanFrame* out) {
  Packer p(MessageKind::CycleStats);
  p.real(m.cycle_time);
  p.real(m.compute_time);
  p.integer(m.fk_iterations);
  p.integer(m.overruns);
  p.real(m.bus_load);
  return p.finish(out);
}

// ---------------------------------------------------------------------------------------------

Result decode(const CanFrame& f, EStop* out) {
  if (out == nullptr) return Result::NullArgument;
  Unpacker u(MessageKind::EStop, f);
  EStop m;
  m.reason = static_cast<EStopReason>(u.integer());
  m.counter = u.u8();
  return u.finish(m, out);
}

Result decode(const CanFrame& f, StreamSetpointPosition* out) {
  return decode_pose(MessageKind::StreamSetpointPosition, f, out);
}
Result decode(const CanFrame& f, StreamSetpointOrientation* out) {
  return decode_pose(MessageKind::StreamSetpointOrientation, f, out);
}

Result decode(const CanFrame& f, SupervisorHeartbeat* out) {
  if (out == nullptr) return Result::NullArgument;
  Unpacker u(MessageKind::SupervisorHeartbeat, f);
  SupervisorHeartbeat m;
  m.counter = u.u8();
  return u.finish(m, out);
}

Result decode(const CanFrame& f, ModeCommand* out) {
  if (out == nullptr) return Result::NullArgument;
  Unpacker u(MessageKind::ModeCommand, f);
  ModeCommand m;
  m.command = static_cast<ModeCommandCode>(u.integer());
  m.counter = u.u8();
  return u.finish(m, out);
}

Result decode(const CanFrame& f, MoveTargetPosition* out) {
  return decode_pose(MessageKind::MoveTargetPosition, f, out);
}
Result decode(const CanFrame& f, MoveTargetOrientation* out) {
  return decode_pose(MessageKind::MoveTargetOrientation, f, out);
}

Result decode(const CanFrame& f, MoveExecute* out) { return decode_execute(MessageKind::MoveExecute, f, out); }
Result decode(const CanFrame& f, MoveCheck* out) { return decode_execute(MessageKind::MoveCheck, f, out); }

Result decode(const CanFrame& f, JogCommand* out) {
  if (out == nullptr) return Result::NullArgument;
  Unpacker u(MessageKind::JogCommand, f);
  JogCommand m;
  for (float& v : m.velocity) v = u.real();
  m.frame = static_cast<JogFrame>(u.integer());
  m.counter = u.u8();
  return u.finish(m, out);
}

Result decode(const CanFrame& f, FrameSetPosition* out) {
  return decode_frame_half(MessageKind::FrameSetPosition, f, out);
}
Result decode(const CanFrame& f, FrameSetOrientation* out) {
  return decode_frame_half(MessageKind::FrameSetOrientation, f, out);
}
Result decode(const CanFrame& f, FrameReportPosition* out) {
  return decode_frame_half(MessageKind::FrameReportPosition, f, out);
}
Result decode(const CanFrame& f, FrameReportOrientation* out) {
  return decode_frame_half(MessageKind::FrameReportOrientation, f, out);
}
Result decode(const CanFrame& f, SoftLimitSet* out) { return decode_limits(MessageKind::SoftLimitSet, f, out); }
Result decode(const CanFrame& f, SoftLimitReport* out) { return decode_limits(MessageKind::SoftLimitReport, f, out); }

Result decode(const CanFrame& f, Query* out) {
  if (out == nullptr) return Result::NullArgument;
  Unpacker u(MessageKind::Query, f);
  Query m;
  m.item = static_cast<QueryItem>(u.integer());
  m.tag = u.u8();
  return u.finish(m, out);
}

Result decode(const CanFrame& f, MoveResult* out) {
  if (out == nullptr) return Result::NullArgument;
  Unpacker u(MessageKind::MoveResult, f);
  MoveResult m;
  m.move_id = u.u8();
  m.outcome = static_cast<MoveOutcome>(u.integer());
  m.position_error = u.real();
  m.orientation_error = u.real();
  return u.finish(m, out);
}

Result decode(const CanFrame& f, CheckResult* out) {
  if (out == nullptr) return Result::NullArgument;
  Unpacker u(MessageKind::CheckResult, f);
  CheckResult m;
  m.move_id = u.u8();
  m.reachable = u.flag();
  m.reason = static_cast<AckReason>(u.integer());
  m.limit = static_cast<LimitKind>(u.integer());
  m.index = u.u8();
  m.path_fraction = u.real();
  if (m.reachable != (m.reason == AckReason::None)) u.fail(Result::BadValue);
  return u.finish(m, out);
}

Result decode(const CanFrame& f, LegLengths123* out) { return decode_legs(MessageKind::LegLengths123, f, out); }
Result decode(const CanFrame& f, LegLengths456* out) { return decode_legs(MessageKind::LegLengths456, f, out); }

Result decode(const CanFrame& f, DriveStates* out) {
  if (out == nullptr) return Result::NullArgument;
  Unpacker u(MessageKind::DriveStates, f);
  DriveStates m;
  for (DriveState402& d : m.drive) d = static_cast<DriveState402>(u.integer());
  return u.finish(m, out);
}

Result decode(const CanFrame& f, CommandAck* out) {
  if (out == nullptr) return Result::NullArgument;
  Unpacker u(MessageKind::CommandAck, f);
  CommandAck m;
  m.acked_id = static_cast<uint16_t>(u.integer());
  m.accepted = u.flag();
  m.reason = static_cast<AckReason>(u.integer());
  m.tag = u.u8();
  if (m.accepted != (m.reason == AckReason::None)) u.fail(Result::BadValue);
  return u.finish(m, out);
}

Result decode(const CanFrame& f, Status* out) {
  if (out == nullptr) return Result::NullArgument;
  Unpacker u(MessageKind::Status, f);
  Status m;
  m.state = static_cast<ControllerState>(u.integer());
  m.fault = static_cast<FaultCode>(u.integer());
  m.controller = static_cast<ControllerType>(u.integer());
  m.drives_enabled = u.flag();
  m.move_active = u.flag();
  m.in_position = u.flag();
  m.limit_active = u.flag();
  m.heartbeat_ok = u.flag();
  m.move_id = u.u8();
  m.fault_node = u.u8();
  m.counter = u.u8();
  return u.finish(m, out);
}

Result decode(const CanFrame& f, PoseActualXY* out) { return decode_pair(MessageKind::PoseActualXY, f, out); }
Result decode(const CanFrame& f, PoseActualZRoll* out) { return decode_pair(MessageKind::PoseActualZRoll, f, out); }
Result decode(const CanFrame& f, PoseActualPitchYaw* out) {
  return decode_pair(MessageKind::PoseActualPitchYaw, f, out);
}
Result decode(const CanFrame& f, PoseReferenceXY* out) { return decode_pair(MessageKind::PoseReferenceXY, f, out); }
Result decode(const CanFrame& f, PoseReferenceZRoll* out) {
  return decode_pair(MessageKind::PoseReferenceZRoll, f, out);
}
Result decode(const CanFrame& f, PoseReferencePitchYaw* out) {
  return decode_pair(MessageKind::PoseReferencePitchYaw, f, out);
}

Result decode(const CanFrame& f, CycleStats* out) {
  if (out == nullptr) return Result::NullArgument;
  Unpacker u(MessageKind::CycleStats, f);
  CycleStats m;
  m.cycle_time = u.real();
  m.compute_time = u.real();
  m.fk_iterations = u.u8();
  m.overruns = static_cast<uint16_t>(u.integer());
  m.bus_load = u.real();
  return u.finish(m, out);
}

}  // namespace sixdof::protocol
