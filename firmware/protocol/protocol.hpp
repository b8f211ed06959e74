// The controller's own command and telemetry protocol on classic CAN (DESIGN §6), described for
// third-party tools in firmware/protocol/sixdof.dbc. One plain struct per message, in SI units
// (m, rad, s; scales and loads as fractions 0..1); encode() and decode() convert to and from frames.
//
// Every signal's layout and scaling (start bit, width, signedness, factor, offset, range, unit,
// value table) is defined once, in the table that message_defs() returns; the encoder and decoder
// use that table and a unit test checks it against the DBC, so the two cannot drift.
//
// Rules: encode() refuses an out-of-range or non-finite value (OutOfRange) and an enum value that is
// not in its table (BadValue) instead of clamping; on any error the output frame is left untouched.
// decode() refuses a frame with another identifier, an extended or remote frame, a DLC other than
// the defined one, non-zero reserved bits, a raw value outside the signal's range or an enum value
// outside its table; on any error the output message is left untouched. Decoded values are always
// finite. Portable: no heap, no exceptions, float arithmetic only.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hal/can_bus.hpp"

namespace sixdof::protocol {

enum class Result : uint8_t {
  Ok,
  WrongId,         ///< decode: the frame carries another identifier
  WrongFrameType,  ///< decode: extended (29-bit) or remote frame
  WrongLength,     ///< decode: DLC differs from the message's DLC
  OutOfRange,      ///< a physical value outside the signal's range, or non-finite
  BadValue,        ///< an enum value outside its table, reserved bits set, or inconsistent signals
  NullArgument,    ///< a null output pointer
};

const char* to_string(Result r);

// ---------------------------------------------------------------------------------------------
// Identifiers: 0x010-0x07F, outside the CANopen predefined connection set. Lower = higher priority.

inline constexpr uint32_t kIdEStop = 0x010;
inline constexpr uint32_t kIdStreamSetpointPosition = 0x018;
inline constexpr uint32_t kIdStreamSetpointOrientation = 0x019;
inline constexpr uint32_t kIdJogCommand = 0x01A;
inline constexpr uint32_t kIdSupervisorHeartbeat = 0x020;
inline constexpr uint32_t kIdModeCommand = 0x028;
inline constexpr uint32_t kIdMoveTargetPosition = 0x029;
inline constexpr uint32_t kIdMoveTargetOrientation = 0x02A;
inline constexpr uint32_t kIdMoveExecute = 0x02B;
inline constexpr uint32_t kIdMoveCheck = 0x02C;
inline constexpr uint32_t kIdFrameSetPosition = 0x030;
inline constexpr uint32_t kIdFrameSetOrientation = 0x031;
inline constexpr uint32_t kIdSoftLimitSet = 0x032;
inline constexpr uint32_t kIdQuery = 0x033;
inline constexpr uint32_t kIdCommandAck = 0x040;
inline constexpr uint32_t kIdStatus = 0x041;
inline constexpr uint32_t kIdMoveResult = 0x042;
inline constexpr uint32_t kIdCheckResult = 0x043;
inline constexpr uint32_t kIdPoseActualXY = 0x050;
inline constexpr uint32_t kIdPoseActualZRoll = 0x051;
inline constexpr uint32_t kIdPoseActualPitchYaw = 0x052;
inline constexpr uint32_t kIdPoseReferenceXY = 0x053;
inline constexpr uint32_t kIdPoseReferenceZRoll = 0x054;
inline constexpr uint32_t kIdPoseReferencePitchYaw = 0x055;
inline constexpr uint32_t kIdFrameReportPosition = 0x058;
inline constexpr uint32_t kIdFrameReportOrientation = 0x059;
inline constexpr uint32_t kIdSoftLimitReport = 0x05A;
inline constexpr uint32_t kIdLegLengths123 = 0x05B;
inline constexpr uint32_t kIdLegLengths456 = 0x05C;
inline constexpr uint32_t kIdDriveStates = 0x05D;
inline constexpr uint32_t kIdCycleStats = 0x060;

enum class MessageKind : uint8_t {
  None,  ///< not a sixdof protocol identifier (e.g. CANopen traffic of the drives)
  EStop,
  StreamSetpointPosition,
  StreamSetpointOrientation,
  JogCommand,
  SupervisorHeartbeat,
  ModeCommand,
  MoveTargetPosition,
  MoveTargetOrientation,
  MoveExecute,
  MoveCheck,
  FrameSetPosition,
  FrameSetOrientation,
  SoftLimitSet,
  Query,
  CommandAck,
  Status,
  MoveResult,
  CheckResult,
  PoseActualXY,
  PoseActualZRoll,
  PoseActualPitchYaw,
  PoseReferenceXY,
  PoseReferenceZRoll,
  PoseReferencePitchYaw,
  FrameReportPosition,
  FrameReportOrientation,
  SoftLimitReport,
  LegLengths123,
  LegLengths456,
  DriveStates,
  CycleStats,
};

/// The message an 11-bit identifier belongs to, or None.
MessageKind classify(uint32_t id);
/// As classify(frame.id), but None for extended and remote frames.
MessageKind classify(const hal::CanFrame& frame);
/// The E-stop is acted on for any standard frame with its identifier, whether or not it decodes.
inline bool is_estop(const hal::CanFrame& frame) { return !frame.extended && frame.id == kIdEStop; }

// ---------------------------------------------------------------------------------------------
// The signal table (the single definition of the wire format).

struct ValueDef {
  int32_t raw;
  const char* name;
};

struct SignalDef {
  const char* name;
  uint8_t start;  ///< Intel (little-endian) start bit = least significant bit
  uint8_t length;
  bool is_signed;
  double factor;  ///< physical = raw * factor + offset
  double offset;
  double min;  ///< physical range, as in the DBC
  double max;
  const char* unit;
  const ValueDef* values;  ///< value table (enums), or nullptr
  uint8_t value_count;
  // Derived at compile time from the above.
  int32_t raw_min;
  int32_t raw_max;
  float factor_f;
  float offset_f;
};

struct MessageDef {
  MessageKind kind;
  const char* name;
  uint32_t id;
  uint8_t dlc;
  const char* sender;  ///< DBC node
  const char* receiver;
  const SignalDef* signals;
  uint8_t signal_count;
};

/// All messages, in identifier order.
const MessageDef* message_defs(size_t* count);
/// The definition of one message, or nullptr for MessageKind::None.
const MessageDef* message_def(MessageKind kind);
/// The name the DBC's value table gives `raw` in `signal` of `kind` (e.g. Status, "FaultCode", 10:
/// "BusOff"); "unknown" when there is none.
const char* value_name(MessageKind kind, const char* signal, int32_t raw);

// ---------------------------------------------------------------------------------------------
// Enumerations (the DBC's VAL_ tables).

enum class EStopReason : uint8_t { Unspecified = 0, OperatorButton = 1, SupervisorSoftware = 2, SafetyMonitor = 3 };

enum class ModeCommandCode : uint8_t { Arm = 1, Disarm = 2, ResetFault = 3, SelectMpc = 4, SelectPi = 5, Stop = 6 };

enum class MotionProfile : uint8_t { Trapezoid = 0, SCurve = 1 };

enum class AckReason : uint8_t {
  None = 0,
  OutOfWorkspace = 1,
  LimitExceeded = 2,
  WrongState = 3,
  Malformed = 4,
  UnknownCommand = 5,
  Busy = 6,
  NearSingularity = 7,
  MoveIdMismatch = 8,
};

enum class ControllerState : uint8_t {
  Boot = 0,
  Configuring = 1,
  Disarmed = 2,
  Arming = 3,
  Armed = 4,
  Moving = 5,
  Streaming = 6,
  Stopping = 7,
  Fault = 8,
  EStop = 9,
  Jogging = 10,
};

enum class FaultCode : uint8_t {
  None = 0,
  DriveFault = 1,
  DriveHeartbeatLost = 2,
  DriveTpdoTimeout = 3,
  SupervisorHeartbeatLost = 4,
  FkNotConverged = 5,
  NearSingularity = 6,
  LegLimit = 7,
  GainTableInvalid = 8,
  Overrun = 9,
  BusOff = 10,
  EStop = 11,
  ConfigInvalid = 12,
  HomingFailed = 13,  ///< the platform could not be brought to the home pose
  BusDown = 14,       ///< the controller's CAN interface was down or gone (reported once it is back)
};

enum class ControllerType : uint8_t { Mpc = 0, Pi = 1 };

/// The operator's coordinate systems (platform/operator_frames.hpp): the work frame (in the base frame),
/// the tool frame (in the platform frame), the pivot point (a point of the platform, in its frame).
enum class FrameId : uint8_t { Work = 0, Tool = 1, Pivot = 2 };
/// The axes of a jog velocity: the work frame's, or the tool frame's at its current orientation.
enum class JogFrame : uint8_t { Work = 0, Tool = 1 };
enum class QueryItem : uint8_t { WorkFrame = 0, ToolFrame = 1, Pivot = 2, SoftLimits = 3, LegLengths = 4, DriveStates = 5 };
/// How a move ended (MoveResult).
enum class MoveOutcome : uint8_t {
  InPosition = 0,     ///< every axis held on target
  NotInPosition = 1,  ///< the settling time after the planned end ran out first
  Stopped = 2,        ///< a stop, a fault or an E-stop ended it
  Retargeted = 3,     ///< a new MoveExecute took over (its own MoveResult follows)
};
/// Which limit a checked path (CheckResult) or a refused command runs into.
enum class LimitKind : uint8_t { None = 0, SoftLimit = 1, Workspace = 2, Leg = 3, Singularity = 4, Profile = 5 };
/// A drive's CiA 402 state as the controller last saw it (firmware/canopen.hpp DriveState).
enum class DriveState402 : uint8_t {
  NotReadyToSwitchOn = 0,
  SwitchOnDisabled = 1,
  ReadyToSwitchOn = 2,
  SwitchedOn = 3,
  OperationEnabled = 4,
  QuickStopActive = 5,
  FaultReactionActive = 6,
  Fault = 7,
  Unknown = 8,
};

// ---------------------------------------------------------------------------------------------
// Messages. Commanded positions in m (±1 m, 10 µm steps), angles in rad (±1.3 rad, 10 µrad steps);
// telemetry poses, soft limits and leg lengths in 1 µm / 1 µrad steps (±4 m, ±3.2 rad; legs 0..2.1 m).
// R = Rz(yaw)·Ry(pitch)·Rx(roll). Poses of moves, streams, jogs, soft limits and telemetry are the
// operator's (platform/operator_frames.hpp: the tool frame in the work frame, rotations about the pivot).

struct EStop {
  EStopReason reason = EStopReason::Unspecified;
  uint8_t counter = 0;
};

/// A streamed pose set-point travels in two frames paired by `sequence`.
struct StreamSetpointPosition {
  float x = 0, y = 0, z = 0;
  uint8_t sequence = 0;
};
struct StreamSetpointOrientation {
  float roll = 0, pitch = 0, yaw = 0;
  uint8_t sequence = 0;
};

struct SupervisorHeartbeat {
  uint8_t counter = 0;
};

struct ModeCommand {
  ModeCommandCode command = ModeCommandCode::Disarm;
  uint8_t counter = 0;
};

struct MoveTargetPosition {
  float x = 0, y = 0, z = 0;
  uint8_t move_id = 0;
};
struct MoveTargetOrientation {
  float roll = 0, pitch = 0, yaw = 0;
  uint8_t move_id = 0;
};

struct MoveExecute {
  uint8_t move_id = 0;
  MotionProfile profile = MotionProfile::Trapezoid;
  float velocity_scale = 1;  ///< fraction of the configured limit, [0.005, 1] in steps of 0.005
  float acceleration_scale = 1;
  float jerk_scale = 1;
};

struct CommandAck {
  uint16_t acked_id = 0;  ///< 11-bit identifier of the acknowledged message
  bool accepted = false;  ///< true exactly when reason == None
  AckReason reason = AckReason::Malformed;
  uint8_t tag = 0;  ///< counter, move id or sequence of the acknowledged message
};

struct Status {
  ControllerState state = ControllerState::Boot;
  FaultCode fault = FaultCode::None;
  ControllerType controller = ControllerType::Mpc;
  bool drives_enabled = false;
  bool move_active = false;
  bool in_position = false;
  bool limit_active = false;
  bool heartbeat_ok = false;
  uint8_t move_id = 0;
  uint8_t fault_node = 0;  ///< 0..127, 0 = none
  uint8_t counter = 0;
};

/// Telemetry poses: two axes per frame at 1 µm / 1 µrad, the three frames of a cycle paired by `cycle`.
struct PoseActualXY {
  float x = 0, y = 0;
  uint8_t cycle = 0;
};
struct PoseActualZRoll {
  float z = 0, roll = 0;
  uint8_t cycle = 0;
};
struct PoseActualPitchYaw {
  float pitch = 0, yaw = 0;
  uint8_t cycle = 0;
};
struct PoseReferenceXY {
  float x = 0, y = 0;
  uint8_t cycle = 0;
};
struct PoseReferenceZRoll {
  float z = 0, roll = 0;
  uint8_t cycle = 0;
};
struct PoseReferencePitchYaw {
  float pitch = 0, yaw = 0;
  uint8_t cycle = 0;
};

/// Jog: a velocity per axis as a fraction of the configured limit (−1..1, steps of 1/255), in the work
/// frame's or the tool frame's axes. A repeated counter does not keep the jog alive (the deadman).
struct JogCommand {
  float velocity[6] = {0, 0, 0, 0, 0, 0};
  JogFrame frame = JogFrame::Work;
  uint8_t counter = 0;
};

/// "Would this move be accepted, and where would it fail?": the targets latched with MoveId, the
/// profile and scales of a MoveExecute; nothing moves. Answered by CheckResult.
struct MoveCheck {
  uint8_t move_id = 0;
  MotionProfile profile = MotionProfile::Trapezoid;
  float velocity_scale = 1;
  float acceleration_scale = 1;
  float jerk_scale = 1;
};

/// Sets (FrameSet*) or reports (FrameReport*) one half of a frame. Orientation: Work or Tool only.
struct FrameSetPosition {
  FrameId frame = FrameId::Work;
  float x = 0, y = 0, z = 0;
};
struct FrameSetOrientation {
  FrameId frame = FrameId::Work;
  float roll = 0, pitch = 0, yaw = 0;
};
struct FrameReportPosition {
  FrameId frame = FrameId::Work;
  float x = 0, y = 0, z = 0;
};
struct FrameReportOrientation {
  FrameId frame = FrameId::Work;
  float roll = 0, pitch = 0, yaw = 0;
};

/// One axis's soft limits in the operator's coordinates (m or rad), lower <= upper.
struct SoftLimitSet {
  uint8_t axis = 0;  ///< 0..5: x, y, z, roll, pitch, yaw
  float lower = 0, upper = 0;
};
struct SoftLimitReport {
  uint8_t axis = 0;
  float lower = 0, upper = 0;
};

/// Asks for a report: a frame, the six soft limits, the leg lengths or the drives' states.
struct Query {
  QueryItem item = QueryItem::WorkFrame;
  uint8_t tag = 0;
};

/// Sent once when a move ends: how, and its final error (the largest |error| of the linear and of the
/// angular axes, operator coordinates, the last cycle).
struct MoveResult {
  uint8_t move_id = 0;
  MoveOutcome outcome = MoveOutcome::InPosition;
  float position_error = 0;     ///< m, 1 µm steps
  float orientation_error = 0;  ///< rad, 1 µrad steps
};

/// The answer to MoveCheck. reachable == (reason == None); `limit` and `index` (axis 0..5 for soft
/// limits and the workspace, leg 0..5 for leg lengths) say what the path runs into, `path_fraction` where
/// (0 = the start, 1 = the target).
struct CheckResult {
  uint8_t move_id = 0;
  bool reachable = false;
  AckReason reason = AckReason::Malformed;
  LimitKind limit = LimitKind::None;
  uint8_t index = 0;
  float path_fraction = 0;
};

struct LegLengths123 {
  float leg[3] = {0, 0, 0};  ///< m, 1 µm steps
};
struct LegLengths456 {
  float leg[3] = {0, 0, 0};
};
struct DriveStates {
  DriveState402 drive[6] = {DriveState402::Unknown, DriveState402::Unknown, DriveState402::Unknown,
                            DriveState402::Unknown, DriveState402::Unknown, DriveState402::Unknown};
};

struct CycleStats {
  float cycle_time = 0;       ///< s, [0, 0.065535] in 1 µs steps
  float compute_time = 0;     ///< s, same
  uint8_t fk_iterations = 0;  ///< 0..15
  uint16_t overruns = 0;      ///< 0..4095 (the sender saturates)
  float bus_load = 0;         ///< fraction, [0, 1] in steps of 0.005
};

// ---------------------------------------------------------------------------------------------
// Encoding and decoding.

Result encode(const EStop& m, hal::CanFrame* out);
Result encode(const StreamSetpointPosition& m, hal::CanFrame* out);
Result encode(const StreamSetpointOrientation& m, hal::CanFrame* out);
Result encode(const JogCommand& m, hal::CanFrame* out);
Result encode(const SupervisorHeartbeat& m, hal::CanFrame* out);
Result encode(const ModeCommand& m, hal::CanFrame* out);
Result encode(const MoveTargetPosition& m, hal::CanFrame* out);
Result encode(const MoveTargetOrientation& m, hal::CanFrame* out);
Result encode(const MoveExecute& m, hal::CanFrame* out);
Result encode(const MoveCheck& m, hal::CanFrame* out);
Result encode(const FrameSetPosition& m, hal::CanFrame* out);
Result encode(const FrameSetOrientation& m, hal::CanFrame* out);
Result encode(const SoftLimitSet& m, hal::CanFrame* out);
Result encode(const Query& m, hal::CanFrame* out);
Result encode(const CommandAck& m, hal::CanFrame* out);
Result encode(const Status& m, hal::CanFrame* out);
Result encode(const MoveResult& m, hal::CanFrame* out);
Result encode(const CheckResult& m, hal::CanFrame* out);
Result encode(const PoseActualXY& m, hal::CanFrame* out);
Result encode(const PoseActualZRoll& m, hal::CanFrame* out);
Result encode(const PoseActualPitchYaw& m, hal::CanFrame* out);
Result encode(const PoseReferenceXY& m, hal::CanFrame* out);
Result encode(const PoseReferenceZRoll& m, hal::CanFrame* out);
Result encode(const PoseReferencePitchYaw& m, hal::CanFrame* out);
Result encode(const FrameReportPosition& m, hal::CanFrame* out);
Result encode(const FrameReportOrientation& m, hal::CanFrame* out);
Result encode(const SoftLimitReport& m, hal::CanFrame* out);
Result encode(const LegLengths123& m, hal::CanFrame* out);
Result encode(const LegLengths456& m, hal::CanFrame* out);
Result encode(const DriveStates& m, hal::CanFrame* out);
Result encode(const CycleStats& m, hal::CanFrame* out);

Result decode(const hal::CanFrame& f, EStop* out);
Result decode(const hal::CanFrame& f, StreamSetpointPosition* out);
Result decode(const hal::CanFrame& f, StreamSetpointOrientation* out);
Result decode(const hal::CanFrame& f, JogCommand* out);
Result decode(const hal::CanFrame& f, SupervisorHeartbeat* out);
Result decode(const hal::CanFrame& f, ModeCommand* out);
Result decode(const hal::CanFrame& f, MoveTargetPosition* out);
Result decode(const hal::CanFrame& f, MoveTargetOrientation* out);
Result decode(const hal::CanFrame& f, MoveExecute* out);
Result decode(const hal::CanFrame& f, MoveCheck* out);
Result decode(const hal::CanFrame& f, FrameSetPosition* out);
Result decode(const hal::CanFrame& f, FrameSetOrientation* out);
Result decode(const hal::CanFrame& f, SoftLimitSet* out);
Result decode(const hal::CanFrame& f, Query* out);
Result decode(const hal::CanFrame& f, CommandAck* out);
Result decode(const hal::CanFrame& f, Status* out);
Result decode(const hal::CanFrame& f, MoveResult* out);
Result decode(const hal::CanFrame& f, CheckResult* out);
Result decode(const hal::CanFrame& f, PoseActualXY* out);
Result decode(const hal::CanFrame& f, PoseActualZRoll* out);
Result decode(const hal::CanFrame& f, PoseActualPitchYaw* out);
Result decode(const hal::CanFrame& f, PoseReferenceXY* out);
Result decode(const hal::CanFrame& f, PoseReferenceZRoll* out);
Result decode(const hal::CanFrame& f, PoseReferencePitchYaw* out);
Result decode(const hal::CanFrame& f, FrameReportPosition* out);
Result decode(const hal::CanFrame& f, FrameReportOrientation* out);
Result decode(const hal::CanFrame& f, SoftLimitReport* out);
Result decode(const hal::CanFrame& f, LegLengths123* out);
Result decode(const hal::CanFrame& f, LegLengths456* out);
Result decode(const hal::CanFrame& f, DriveStates* out);
Result decode(const hal::CanFrame& f, CycleStats* out);

}  // namespace sixdof::protocol
