// Unit tests of the command/telemetry protocol (firmware/protocol): the C++ signal table against
// sixdof.dbc, frames computed by hand from the DBC, round trips, malformed frames, refused encodes,
// classify().
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "firmware/protocol/protocol.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof::protocol;
using sixdof::hal::CanFrame;

namespace {

/// Deterministic 64-bit generator (splitmix64), so failures reproduce.
struct Rng {
  uint64_t s;
  uint64_t next() {
    uint64_t z = (s += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    return z ^ (z >> 31);
  }
  /// Uniform integer in [lo, hi].
  int64_t range(int64_t lo, int64_t hi) {
    return lo + static_cast<int64_t>(next() % static_cast<uint64_t>(hi - lo + 1));
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53; }
};

std::vector<const MessageDef*> all_messages() {
  size_t n = 0;
  const MessageDef* defs = message_defs(&n);
  std::vector<const MessageDef*> v;
  for (size_t i = 0; i < n; ++i) v.push_back(&defs[i]);
  return v;
}

CanFrame frame(uint32_t id, std::initializer_list<uint8_t> bytes) {
  CanFrame f;
  f.id = id;
  f.dlc = static_cast<uint8_t>(bytes.size());
  size_t i = 0;
  for (uint8_t b : bytes) f.data[i++] = b;
  return f;
}

void check_bytes(const CanFrame& f, uint32_t id, std::initializer_list<uint8_t> bytes) {
  UNSIGNED_LONGS_EQUAL(id, f.id);
  UNSIGNED_LONGS_EQUAL(bytes.size(), f.dlc);
  CHECK_FALSE(f.extended);
  CHECK_FALSE(f.rtr);
  size_t i = 0;
  for (uint8_t b : bytes) {
    if (f.data[i] != b) {
      char msg[64];
      std::snprintf(msg, sizeof msg, "id 0x%03X byte %zu: 0x%02X, expected 0x%02X", static_cast<unsigned>(id), i,
                    f.data[i], b);
      FAIL(msg);
    }
    ++i;
  }
  for (; i < 8; ++i) UNSIGNED_LONGS_EQUAL(0, f.data[i]);
}

/// Frame bytes from raw signal values, packed by the test itself (independent of the library).
CanFrame pack_raw(const MessageDef& m, const std::vector<int64_t>& raws) {
  uint64_t bits = 0;
  for (size_t j = 0; j < m.signal_count; ++j) {
    const SignalDef& s = m.signals[j];
    const uint64_t mask = (uint64_t{1} << s.length) - 1;
    bits |= (static_cast<uint64_t>(raws[j]) & mask) << s.start;
  }
  CanFrame f;
  f.id = m.id;
  f.dlc = m.dlc;
  for (int i = 0; i < m.dlc; ++i) f.data[i] = static_cast<uint8_t>(bits >> (8 * i));
  return f;
}

/// A valid raw value for each signal: random in range, or a random table entry for enums.
std::vector<int64_t> random_raws(const MessageDef& m, Rng& rng) {
  std::vector<int64_t> raws;
  for (size_t j = 0; j < m.signal_count; ++j) {
    const SignalDef& s = m.signals[j];
    if (s.values != nullptr) {
      raws.push_back(s.values[rng.range(0, s.value_count - 1)].raw);
    } else {
      raws.push_back(rng.range(s.raw_min, s.raw_max));
    }
  }
  return raws;
}

/// Typed decode, then encode, for any message kind: the generic test path.
template <typename M>
Result decode_encode_as(const CanFrame& in, CanFrame* out) {
  M m;
  const Result r = decode(in, &m);
  if (r != Result::Ok) return r;
  return encode(m, out);
}

Result decode_encode(MessageKind kind, const CanFrame& in, CanFrame* out) {
  switch (kind) {
    case MessageKind::EStop:
      return decode_encode_as<EStop>(in, out);
    case MessageKind::StreamSetpointPosition:
      return decode_encode_as<StreamSetpointPosition>(in, out);
    case MessageKind::StreamSetpointOrientation:
      return decode_encode_as<StreamSetpointOrientation>(in, out);
    case MessageKind::JogCommand:
      return decode_encode_as<JogCommand>(in, out);
    case MessageKind::SupervisorHeartbeat:
      return decode_encode_as<SupervisorHeartbeat>(in, out);
    case MessageKind::ModeCommand:
      return decode_encode_as<ModeCommand>(in, out);
    case MessageKind::MoveTargetPosition:
      return decode_encode_as<MoveTargetPosition>(in, out);
    case MessageKind::MoveTargetOrientation:
      return decode_encode_as<MoveTargetOrientation>(in, out);
    case MessageKind::MoveExecute:
      return decode_encode_as<MoveExecute>(in, out);
    case MessageKind::MoveCheck:
      return decode_encode_as<MoveCheck>(in, out);
    case MessageKind::FrameSetPosition:
      return decode_encode_as<FrameSetPosition>(in, out);
    case MessageKind::FrameSetOrientation:
      return decode_encode_as<FrameSetOrientation>(in, out);
    case MessageKind::SoftLimitSet:
      return decode_encode_as<SoftLimitSet>(in, out);
    case MessageKind::Query:
      return decode_encode_as<Query>(in, out);
    case MessageKind::CommandAck:
      return decode_encode_as<CommandAck>(in, out);
    case MessageKind::Status:
      return decode_encode_as<Status>(in, out);
    case MessageKind::MoveResult:
      return decode_encode_as<MoveResult>(in, out);
    case MessageKind::CheckResult:
      return decode_encode_as<CheckResult>(in, out);
    case MessageKind::PoseActualXY:
      return decode_encode_as<PoseActualXY>(in, out);
    case MessageKind::PoseActualZRoll:
      return decode_encode_as<PoseActualZRoll>(in, out);
    case MessageKind::PoseActualPitchYaw:
      return decode_encode_as<PoseActualPitchYaw>(in, out);
    case MessageKind::PoseReferenceXY:
      return decode_encode_as<PoseReferenceXY>(in, out);
    case MessageKind::PoseReferenceZRoll:
      return decode_encode_as<PoseReferenceZRoll>(in, out);
    case MessageKind::PoseReferencePitchYaw:
      return decode_encode_as<PoseReferencePitchYaw>(in, out);
    case MessageKind::FrameReportPosition:
      return decode_encode_as<FrameReportPosition>(in, out);
    case MessageKind::FrameReportOrientation:
      return decode_encode_as<FrameReportOrientation>(in, out);
    case MessageKind::SoftLimitReport:
      return decode_encode_as<SoftLimitReport>(in, out);
    case MessageKind::LegLengths123:
      return decode_encode_as<LegLengths123>(in, out);
    case MessageKind::LegLengths456:
      return decode_encode_as<LegLengths456>(in, out);
    case MessageKind::DriveStates:
      return decode_encode_as<DriveStates>(in, out);
    case MessageKind::CycleStats:
      return decode_encode_as<CycleStats>(in, out);
    case MessageKind::None:
      break;
  }
  return Result::WrongId;
}

/// CommandAck requires Accepted == (Reason == None), CheckResult Reachable == (Reason == None), soft limits
/// Lower <= Upper; fix random raws up accordingly.
void make_consistent(const MessageDef& m, std::vector<int64_t>& raws) {
  if (m.kind == MessageKind::CommandAck || m.kind == MessageKind::CheckResult) raws[1] = raws[2] == 0 ? 1 : 0;
  if ((m.kind == MessageKind::SoftLimitSet || m.kind == MessageKind::SoftLimitReport) && raws[1] > raws[2])
    std::swap(raws[1], raws[2]);
}

// ---------------------------------------------------------------------------------------------
// A small DBC reader: BO_, SG_, VAL_, CM_.

struct DbcSignal {
  std::string name;
  int start = 0, length = 0;
  char order = 0, sign = 0;
  double factor = 0, offset = 0, min = 0, max = 0;
  std::string unit, receiver;
};
struct DbcMessage {
  uint32_t id = 0;
  std::string name, sender;
  int dlc = 0;
  std::vector<DbcSignal> signals;
};
struct Dbc {
  std::vector<std::string> nodes;
  std::map<uint32_t, DbcMessage> messages;
  std::map<std::pair<uint32_t, std::string>, std::vector<std::pair<int, std::string>>> values;
  std::set<uint32_t> message_comments;
  std::set<std::pair<uint32_t, std::string>> signal_comments;
  int unparsed_sg = 0;
};

const Dbc& dbc() {
  static const Dbc parsed = [] {
    Dbc d;
    std::ifstream in(SIXDOF_DBC_PATH);
    if (!in) FAIL("cannot open " SIXDOF_DBC_PATH);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    std::istringstream lines(text);
    // A line-by-line reader (sscanf; std::regex trips GCC 12's -Wmaybe-uninitialized under ASan).
    std::string line;
    uint32_t current = 0;
    while (std::getline(lines, line)) {
      const char* l = line.c_str();
      unsigned id = 0;
      char name[64] = {}, sender[64] = {};
      int dlc = 0, n = 0;
      if (line.rfind("BO_ ", 0) == 0) {
        if (std::sscanf(l, "BO_ %u %63[^:]: %d %63s", &id, name, &dlc, sender) != 4) FAIL(l);
        current = id;
        DbcMessage msg;
        msg.id = id;
        msg.name = name;
        msg.dlc = dlc;
        msg.sender = sender;
        d.messages[current] = msg;
      } else if (line.rfind(" SG_ ", 0) == 0) {
        DbcSignal s;
        char order = 0, sign = 0;
        if (std::sscanf(l, " SG_ %63s : %d|%d@%c%c (%lf,%lf) [%lf|%lf] %n", name, &s.start, &s.length, &order, &sign,
                        &s.factor, &s.offset, &s.min, &s.max, &n) != 9 ||
            l[n] != '"') {
          ++d.unparsed_sg;
          continue;
        }
        const char* close = std::strchr(l + n + 1, '"');
        char receiver[64] = {};
        if (close == nullptr || std::sscanf(close + 1, " %63s", receiver) != 1) {
          ++d.unparsed_sg;
          continue;
        }
        s.name = name;
        s.order = order;
        s.sign = sign;
        s.unit.assign(l + n + 1, close);
        s.receiver = receiver;
        d.messages[current].signals.push_back(s);
      } else if (line.rfind("BU_:", 0) == 0) {
        std::istringstream names(line.substr(4));
        std::string node;
        while (names >> node) d.nodes.push_back(node);
      } else if (std::sscanf(l, "CM_ BO_ %u \"%n", &id, &n) == 1 && n > 0) {
        d.message_comments.insert(id);
      } else if (std::sscanf(l, "CM_ SG_ %u %63s \"%n", &id, name, &n) == 2 && n > 0) {
        d.signal_comments.insert({id, name});
      } else if (std::sscanf(l, "VAL_ %u %63s %n", &id, name, &n) == 2) {
        auto& entries = d.values[{id, name}];
        const char* p = l + n;
        int raw = 0, used = 0;
        char value[64] = {};
        while (std::sscanf(p, "%d \"%63[^\"]\" %n", &raw, value, &used) == 2) {
          entries.push_back({raw, value});
          p += used;
        }
        if (*p != ';') FAIL(l);
      }
    }
    return d;
  }();
  return parsed;
}

void doubles_exact(double expected, double actual, const std::string& what) {
  if (expected != actual) {
    char msg[256];
    std::snprintf(msg, sizeof msg, "%s: DBC %.17g, C++ %.17g", what.c_str(), expected, actual);
    FAIL(msg);
  }
}

}  // namespace

// =============================================================================================

TEST_GROUP(ProtocolDbc){};

TEST(ProtocolDbc, NodesAndMessageSetMatch) {
  const Dbc& d = dbc();
  CHECK(d.nodes == (std::vector<std::string>{"SUPERVISOR", "CONTROLLER"}));
  LONGS_EQUAL(0, d.unparsed_sg);
  const auto msgs = all_messages();
  LONGS_EQUAL(31, msgs.size());
  LONGS_EQUAL(msgs.size(), d.messages.size());
  for (const MessageDef* m : msgs) {
    const auto it = d.messages.find(m->id);
    CHECK_TEXT(it != d.messages.end(), m->name);
    STRCMP_EQUAL(m->name, it->second.name.c_str());
    LONGS_EQUAL(m->dlc, it->second.dlc);
    STRCMP_EQUAL(m->sender, it->second.sender.c_str());
    CHECK_TEXT(d.message_comments.count(m->id) == 1, m->name);
  }
}

TEST(ProtocolDbc, EverySignalMatchesTheCppTable) {
  const Dbc& d = dbc();
  int checked = 0;
  for (const MessageDef* m : all_messages()) {
    const DbcMessage& dm = d.messages.at(m->id);
    LONGS_EQUAL_TEXT(m->signal_count, dm.signals.size(), m->name);
    for (size_t j = 0; j < m->signal_count; ++j) {
      const SignalDef& s = m->signals[j];
      const DbcSignal& ds = dm.signals[j];
      const std::string what = std::string(m->name) + "." + s.name;
      STRCMP_EQUAL_TEXT(s.name, ds.name.c_str(), what.c_str());
      LONGS_EQUAL_TEXT(s.start, ds.start, what.c_str());
      LONGS_EQUAL_TEXT(s.length, ds.length, what.c_str());
      LONGS_EQUAL_TEXT('1', ds.order, what.c_str());  // Intel
      LONGS_EQUAL_TEXT(s.is_signed ? '-' : '+', ds.sign, what.c_str());
      doubles_exact(ds.factor, s.factor, what + " factor");
      doubles_exact(ds.offset, s.offset, what + " offset");
      doubles_exact(ds.min, s.min, what + " min");
      doubles_exact(ds.max, s.max, what + " max");
      STRCMP_EQUAL_TEXT(s.unit, ds.unit.c_str(), what.c_str());
      STRCMP_EQUAL_TEXT(m->receiver, ds.receiver.c_str(), what.c_str());
      CHECK_TEXT(d.signal_comments.count({m->id, s.name}) == 1, ("no CM_ for " + what).c_str());
      // The derived raw range is the DBC range in steps.
      DOUBLES_EQUAL(ds.min, s.raw_min * ds.factor + ds.offset, 1e-12);
      DOUBLES_EQUAL(ds.max, s.raw_max * ds.factor + ds.offset, 1e-12);
      // Value tables: same entries, same names, and nothing else in the DBC.
      const auto vt = d.values.find({m->id, s.name});
      if (s.values == nullptr) {
        CHECK_TEXT(vt == d.values.end(), ("VAL_ without C++ enum: " + what).c_str());
      } else {
        CHECK_TEXT(vt != d.values.end(), ("no VAL_ for " + what).c_str());
        LONGS_EQUAL_TEXT(s.value_count, vt->second.size(), what.c_str());
        for (size_t k = 0; k < s.value_count; ++k) {
          LONGS_EQUAL_TEXT(s.values[k].raw, vt->second[k].first, what.c_str());
          STRCMP_EQUAL_TEXT(s.values[k].name, vt->second[k].second.c_str(), what.c_str());
        }
      }
      ++checked;
    }
  }
  LONGS_EQUAL(123, checked);
  // No VAL_ table for a signal the C++ does not know.
  for (const auto& [key, entries] : d.values) {
    const MessageDef* m = message_def(classify(key.first));
    CHECK(m != nullptr);
    bool found = false;
    for (size_t j = 0; j < m->signal_count; ++j) found = found || key.second == m->signals[j].name;
    CHECK_TEXT(found, key.second.c_str());
  }
}

TEST(ProtocolDbc, IdentifiersDlcsAndEnumsMatchTheHeader) {
  // Header enumerators against the table values (the table is checked against the DBC above).
  const MessageDef* ack = message_def(MessageKind::CommandAck);
  LONGS_EQUAL(static_cast<int>(AckReason::MoveIdMismatch), ack->signals[2].raw_max);
  LONGS_EQUAL(static_cast<int>(ControllerState::Jogging), message_def(MessageKind::Status)->signals[0].raw_max);
  LONGS_EQUAL(static_cast<int>(FaultCode::BusDown), message_def(MessageKind::Status)->signals[1].raw_max);
  LONGS_EQUAL(static_cast<int>(ModeCommandCode::Stop), message_def(MessageKind::ModeCommand)->signals[0].raw_max);
  LONGS_EQUAL(static_cast<int>(ModeCommandCode::Arm), message_def(MessageKind::ModeCommand)->signals[0].raw_min);
  LONGS_EQUAL(static_cast<int>(QueryItem::DriveStates), message_def(MessageKind::Query)->signals[0].raw_max);
  LONGS_EQUAL(static_cast<int>(MoveOutcome::Retargeted), message_def(MessageKind::MoveResult)->signals[1].raw_max);
  LONGS_EQUAL(static_cast<int>(LimitKind::Profile), message_def(MessageKind::CheckResult)->signals[3].raw_max);
  LONGS_EQUAL(static_cast<int>(DriveState402::Unknown), message_def(MessageKind::DriveStates)->signals[5].raw_max);
  LONGS_EQUAL(static_cast<int>(FrameId::Pivot), message_def(MessageKind::FrameSetPosition)->signals[0].raw_max);
  LONGS_EQUAL(static_cast<int>(FrameId::Tool), message_def(MessageKind::FrameSetOrientation)->signals[0].raw_max);
  LONGS_EQUAL(static_cast<int>(JogFrame::Tool), message_def(MessageKind::JogCommand)->signals[6].raw_max);
  // E-stop has the lowest identifier of all (highest priority), all inside 0x010-0x07F.
  for (const MessageDef* m : all_messages()) {
    CHECK(m->id >= 0x010 && m->id <= 0x07F);
    CHECK(m->dlc <= 8);
    CHECK(m->id >= kIdEStop);
    CHECK(message_def(m->kind) == m);
  }
  CHECK(message_def(MessageKind::None) == nullptr);
}

// =============================================================================================
// Frames computed by hand from the DBC definition.

TEST_GROUP(ProtocolBytes) { CanFrame f; };

TEST(ProtocolBytes, HeartbeatEStopModeCommand) {
  LONGS_EQUAL(Result::Ok, encode(SupervisorHeartbeat{0xA5}, &f));
  check_bytes(f, 0x020, {0xA5});
  LONGS_EQUAL(Result::Ok, encode(EStop{EStopReason::OperatorButton, 7}, &f));
  check_bytes(f, 0x010, {0x01, 0x07});
  LONGS_EQUAL(Result::Ok, encode(ModeCommand{ModeCommandCode::SelectPi, 0x3C}, &f));
  check_bytes(f, 0x028, {0x05, 0x3C});
}

TEST(ProtocolBytes, MoveTargetPosition) {
  // x = 0.1 m -> 10000 = 0x02710; y = -0.2 m -> -20000 -> 2^18 - 20000 = 0x3B1E0; z = 0.54 m -> 54000 = 0x0D2F0;
  // 0x42 << 56 | 0x0D2F0 << 36 | 0x3B1E0 << 18 | 0x02710 = 0x420D2F0EC7802710.
  LONGS_EQUAL(Result::Ok, encode(MoveTargetPosition{0.1f, -0.2f, 0.54f, 0x42}, &f));
  check_bytes(f, 0x029, {0x10, 0x27, 0x80, 0xC7, 0x0E, 0x2F, 0x0D, 0x42});
  MoveTargetPosition m;
  LONGS_EQUAL(Result::Ok, decode(f, &m));
  DOUBLES_EQUAL(0.1, m.x, 1e-7);
  DOUBLES_EQUAL(-0.2, m.y, 1e-7);
  DOUBLES_EQUAL(0.54, m.z, 1e-7);
  LONGS_EQUAL(0x42, m.move_id);
}

TEST(ProtocolBytes, OrientationAtTheLimits) {
  // roll = -1.3 rad -> -130000 -> 2^18 - 130000 = 0x20430; pitch 0; yaw 1.3 -> 130000 = 0x1FBD0; tag 0xFF:
  // 0xFF << 56 | 0x1FBD0 << 36 | 0x20430 = 0xFF1FBD0000020430.
  LONGS_EQUAL(Result::Ok, encode(MoveTargetOrientation{-1.3f, 0.0f, 1.3f, 0xFF}, &f));
  check_bytes(f, 0x02A, {0x30, 0x04, 0x02, 0x00, 0x00, 0xBD, 0x1F, 0xFF});
}

TEST(ProtocolBytes, TelemetryPoseAtMicroradians) {
  // pitch = -1.3 rad -> -1300000 µrad -> 2^28 - 1300000 = 0xFEC29E0; yaw 3.2 rad -> 3200000 = 0x30D400 at
  // bit 28; cycle 0xFF at bit 56: 0xFF030D400FEC29E0.
  LONGS_EQUAL(Result::Ok, encode(PoseActualPitchYaw{-1.3f, 3.2f, 0xFF}, &f));
  check_bytes(f, 0x052, {0xE0, 0x29, 0xEC, 0x0F, 0x40, 0x0D, 0x03, 0xFF});
  PoseActualPitchYaw d;
  LONGS_EQUAL(Result::Ok, decode(f, &d));
  DOUBLES_EQUAL(-1.3, d.pitch, 1e-7);
  DOUBLES_EQUAL(3.2, d.yaw, 1e-7);
  // One micrometre is one step: 0.123457 m and 0.123458 m differ by one raw count.
  LONGS_EQUAL(Result::Ok, encode(PoseReferenceXY{0.123457f, 0.123458f, 1}, &f));
  const uint64_t bits = [&] {
    uint64_t b = 0;
    for (int i = 0; i < 8; ++i) b |= uint64_t(f.data[i]) << (8 * i);
    return b;
  }();
  UNSIGNED_LONGS_EQUAL(123457, bits & 0xFFFFFFF);
  UNSIGNED_LONGS_EQUAL(123458, (bits >> 28) & 0xFFFFFFF);
}

TEST(ProtocolBytes, JogCommand) {
  // vx 1 -> 255; vy -1 -> -255 = 2^9 - 255 = 257; vz 0.2 -> 51; frame Tool (bit 54); counter 9 (bit 56).
  LONGS_EQUAL(Result::Ok, encode(JogCommand{{1.0f, -1.0f, 0.2f, 0, 0, 0}, JogFrame::Tool, 9}, &f));
  check_bytes(f, 0x01A, {0xFF, 0x02, 0xCE, 0x00, 0x00, 0x00, 0x40, 0x09});
}

TEST(ProtocolBytes, SoftLimitsAndChecks) {
  // axis 2 (z), lower -0.005 m -> -5000 -> 2^28 - 5000 = 0xFFFEC78 at bit 8, upper 0.02 -> 20000 = 0x4E20 at 36.
  LONGS_EQUAL(Result::Ok, encode(SoftLimitSet{2, -0.005f, 0.02f}, &f));
  check_bytes(f, 0x032, {0x02, 0x78, 0xEC, 0xFF, 0x0F, 0xE2, 0x04, 0x00});
  LONGS_EQUAL(Result::BadValue, encode(SoftLimitSet{2, 0.02f, -0.005f}, &f));  // lower > upper
  SoftLimitSet l;
  LONGS_EQUAL(Result::BadValue, decode(frame(0x032, {0x02, 0x20, 0x4E, 0x00, 0x80, 0xC7, 0xFE, 0xFF}), &l));
  // CheckResult: move 5, unreachable, OutOfWorkspace, SoftLimit on axis 1, at 0.5 of the path (100).
  LONGS_EQUAL(Result::Ok, encode(CheckResult{5, false, AckReason::OutOfWorkspace, LimitKind::SoftLimit, 1, 0.5f}, &f));
  check_bytes(f, 0x043, {0x05, 0x00, 0x01, 0x01, 0x01, 0x64});
  LONGS_EQUAL(Result::BadValue, encode(CheckResult{5, true, AckReason::OutOfWorkspace, LimitKind::SoftLimit, 1, 0.5f}, &f));
}

TEST(ProtocolBytes, MoveExecute) {
  // id 0x42, S-curve (1), 0.5 -> 100, 0.25 -> 50, 1.0 -> 200 (steps of 0.005).
  LONGS_EQUAL(Result::Ok, encode(MoveExecute{0x42, MotionProfile::SCurve, 0.5f, 0.25f, 1.0f}, &f));
  check_bytes(f, 0x02B, {0x42, 0x01, 0x64, 0x32, 0xC8});
}

TEST(ProtocolBytes, CommandAck) {
  // Rejected: AckedId 0x02B in bits 0-10, Accepted 0 (bit 11), Reason 1 (byte 2), Tag 9 (byte 3).
  LONGS_EQUAL(Result::Ok, encode(CommandAck{0x02B, false, AckReason::OutOfWorkspace, 9}, &f));
  check_bytes(f, 0x040, {0x2B, 0x00, 0x01, 0x09});
  // Accepted: 0x028 | 1 << 11 = 0x0828.
  LONGS_EQUAL(Result::Ok, encode(CommandAck{0x028, true, AckReason::None, 0x3C}, &f));
  check_bytes(f, 0x040, {0x28, 0x08, 0x00, 0x3C});
  // The largest identifier: 0x7FF | 1 << 11 = 0x0FFF.
  LONGS_EQUAL(Result::Ok, encode(CommandAck{0x7FF, true, AckReason::None, 0}, &f));
  check_bytes(f, 0x040, {0xFF, 0x0F, 0x00, 0x00});
}

TEST(ProtocolBytes, Status) {
  // Moving (5), no fault, PI (bit 16), drives enabled (17), move active (18), heartbeat ok (21) -> byte 2 = 0x27.
  Status s;
  s.state = ControllerState::Moving;
  s.controller = ControllerType::Pi;
  s.drives_enabled = true;
  s.move_active = true;
  s.heartbeat_ok = true;
  s.move_id = 0x42;
  s.counter = 0x80;
  LONGS_EQUAL(Result::Ok, encode(s, &f));
  check_bytes(f, 0x041, {0x05, 0x00, 0x27, 0x42, 0x00, 0x80});
  s = Status{};
  s.state = ControllerState::Fault;
  s.fault = FaultCode::DriveFault;
  s.fault_node = 4;
  s.in_position = true;   // bit 19
  s.limit_active = true;  // bit 20
  LONGS_EQUAL(Result::Ok, encode(s, &f));
  check_bytes(f, 0x041, {0x08, 0x01, 0x18, 0x00, 0x04, 0x00});
}

TEST(ProtocolBytes, CycleStats) {
  // 4000 µs = 0x0FA0, 51 µs = 0x0033, FK 3 (bits 32-35), overruns 0x123 (bits 36-47), load 0.4 -> 80 = 0x50.
  LONGS_EQUAL(Result::Ok, encode(CycleStats{0.004f, 0.000051f, 3, 0x123, 0.4f}, &f));
  check_bytes(f, 0x060, {0xA0, 0x0F, 0x33, 0x00, 0x33, 0x12, 0x50});
  CycleStats c;
  LONGS_EQUAL(Result::Ok, decode(f, &c));
  DOUBLES_EQUAL(0.004, c.cycle_time, 1e-9);
  DOUBLES_EQUAL(0.000051, c.compute_time, 1e-10);
  LONGS_EQUAL(3, c.fk_iterations);
  LONGS_EQUAL(0x123, c.overruns);
  DOUBLES_EQUAL(0.4, c.bus_load, 1e-7);
}

// =============================================================================================
// Round trips.

TEST_GROUP(ProtocolRoundTrip){};

TEST(ProtocolRoundTrip, EveryValidRawValueOfEveryMessageSurvivesDecodeEncode) {
  // For each message: every signal at its raw minimum, maximum and zero (or every enum entry), and
  // 2000 random frames; decode then encode must give back the same bytes.
  Rng rng{0x5EED};
  for (const MessageDef* m : all_messages()) {
    std::vector<std::vector<int64_t>> cases;
    for (int corner = 0; corner < 3; ++corner) {
      std::vector<int64_t> raws;
      for (size_t j = 0; j < m->signal_count; ++j) {
        const SignalDef& s = m->signals[j];
        if (s.values != nullptr) {
          raws.push_back(corner == 0 ? s.values[0].raw : s.values[s.value_count - 1].raw);
        } else {
          raws.push_back(corner == 0 ? s.raw_min : corner == 1 ? s.raw_max : std::max<int64_t>(s.raw_min, 0));
        }
      }
      cases.push_back(raws);
    }
    for (size_t j = 0; j < m->signal_count; ++j) {  // each enum entry once
      const SignalDef& s = m->signals[j];
      for (size_t k = 0; k < s.value_count; ++k) {
        auto raws = cases[0];
        raws[j] = s.values[k].raw;
        cases.push_back(raws);
      }
    }
    for (int i = 0; i < 2000; ++i) cases.push_back(random_raws(*m, rng));
    for (auto& raws : cases) {
      make_consistent(*m, raws);
      const CanFrame in = pack_raw(*m, raws);
      CanFrame out;
      LONGS_EQUAL_TEXT(Result::Ok, decode_encode(m->kind, in, &out), m->name);
      UNSIGNED_LONGS_EQUAL(in.id, out.id);
      UNSIGNED_LONGS_EQUAL(in.dlc, out.dlc);
      MEMCMP_EQUAL(in.data, out.data, 8);
    }
  }
}

TEST(ProtocolRoundTrip, PhysicalPoseValuesWithinHalfAStep) {
  Rng rng{42};
  for (int i = 0; i < 5000; ++i) {
    const float x = static_cast<float>(rng.uniform(-1.0, 1.0));
    const float y = static_cast<float>(rng.uniform(-1.0, 1.0));
    const float z = static_cast<float>(rng.uniform(-1.0, 1.0));
    const float a = static_cast<float>(rng.uniform(-1.3, 1.3));
    const float b = static_cast<float>(rng.uniform(-1.3, 1.3));
    const float c = static_cast<float>(rng.uniform(-1.3, 1.3));
    const auto tag = static_cast<uint8_t>(rng.next());
    const double tol = 0.5e-5 + 1e-7;  // half a step plus float rounding
    CanFrame f;
    {
      LONGS_EQUAL(Result::Ok, encode(StreamSetpointPosition{x, y, z, tag}, &f));
      StreamSetpointPosition d;
      LONGS_EQUAL(Result::Ok, decode(f, &d));
      DOUBLES_EQUAL(x, d.x, tol);
      DOUBLES_EQUAL(y, d.y, tol);
      DOUBLES_EQUAL(z, d.z, tol);
      LONGS_EQUAL(tag, d.sequence);
    }
    {
      LONGS_EQUAL(Result::Ok, encode(StreamSetpointOrientation{a, b, c, tag}, &f));
      StreamSetpointOrientation d;
      LONGS_EQUAL(Result::Ok, decode(f, &d));
      DOUBLES_EQUAL(a, d.roll, tol);
      DOUBLES_EQUAL(b, d.pitch, tol);
      DOUBLES_EQUAL(c, d.yaw, tol);
      LONGS_EQUAL(tag, d.sequence);
    }
    {
      LONGS_EQUAL(Result::Ok, encode(MoveTargetOrientation{a, b, c, tag}, &f));
      MoveTargetOrientation d;
      LONGS_EQUAL(Result::Ok, decode(f, &d));
      DOUBLES_EQUAL(c, d.yaw, tol);
      LONGS_EQUAL(tag, d.move_id);
    }
    {
      LONGS_EQUAL(Result::Ok, encode(PoseReferenceZRoll{z, a, tag}, &f));
      PoseReferenceZRoll d;
      LONGS_EQUAL(Result::Ok, decode(f, &d));
      DOUBLES_EQUAL(z, d.z, 0.5e-6 + 1e-7);  // telemetry: half a µm step
      DOUBLES_EQUAL(a, d.roll, 0.5e-6 + 1e-7);
      LONGS_EQUAL(tag, d.cycle);
    }
    {
      LONGS_EQUAL(Result::Ok, encode(PoseActualPitchYaw{b, c, tag}, &f));
      PoseActualPitchYaw d;
      LONGS_EQUAL(Result::Ok, decode(f, &d));
      DOUBLES_EQUAL(b, d.pitch, 0.5e-6 + 1e-7);
      DOUBLES_EQUAL(c, d.yaw, 0.5e-6 + 1e-7);
      LONGS_EQUAL(tag, d.cycle);
    }
  }
}

TEST(ProtocolRoundTrip, ExtremesOfEveryPhysicalSignal) {
  CanFrame f;
  for (float v : {-1.0f, 1.0f, 0.0f, -0.00001f, 0.00001f}) {
    PoseActualXY d;
    LONGS_EQUAL(Result::Ok, encode(PoseActualXY{v, -v, 0}, &f));
    LONGS_EQUAL(Result::Ok, decode(f, &d));
    DOUBLES_EQUAL(v, d.x, 1e-7);
    DOUBLES_EQUAL(-v, d.y, 1e-7);
  }
  for (float v : {-1.3f, 1.3f}) {
    MoveTargetOrientation d;
    LONGS_EQUAL(Result::Ok, encode(MoveTargetOrientation{v, v, v, 255}, &f));
    LONGS_EQUAL(Result::Ok, decode(f, &d));
    DOUBLES_EQUAL(v, d.pitch, 1e-7);
  }
  for (float v : {0.005f, 1.0f, 0.5f}) {
    MoveExecute d;
    LONGS_EQUAL(Result::Ok, encode(MoveExecute{255, MotionProfile::Trapezoid, v, v, v}, &f));
    LONGS_EQUAL(Result::Ok, decode(f, &d));
    DOUBLES_EQUAL(v, d.velocity_scale, 1e-7);
    DOUBLES_EQUAL(v, d.acceleration_scale, 1e-7);
    DOUBLES_EQUAL(v, d.jerk_scale, 1e-7);
    LONGS_EQUAL(MotionProfile::Trapezoid, d.profile);
  }
  CycleStats c;
  LONGS_EQUAL(Result::Ok, encode(CycleStats{0.065535f, 0.0f, 15, 4095, 1.0f}, &f));
  check_bytes(f, 0x060, {0xFF, 0xFF, 0x00, 0x00, 0xFF, 0xFF, 0xC8});
  LONGS_EQUAL(Result::Ok, decode(f, &c));
  DOUBLES_EQUAL(0.065535, c.cycle_time, 1e-8);
  LONGS_EQUAL(15, c.fk_iterations);
  LONGS_EQUAL(4095, c.overruns);
  DOUBLES_EQUAL(1.0, c.bus_load, 1e-7);
  // Values within half a step of the range round onto it (quantisation, not clamping).
  LONGS_EQUAL(Result::Ok, encode(MoveTargetPosition{1.000004f, 0, 0, 0}, &f));
  MoveTargetPosition p;
  LONGS_EQUAL(Result::Ok, decode(f, &p));
  DOUBLES_EQUAL(1.0, p.x, 1e-7);
}

TEST(ProtocolRoundTrip, EnumsAndFlags) {
  CanFrame f;
  for (int r = 0; r <= 3; ++r) {
    EStop d;
    LONGS_EQUAL(Result::Ok, encode(EStop{static_cast<EStopReason>(r), static_cast<uint8_t>(r * 60)}, &f));
    LONGS_EQUAL(Result::Ok, decode(f, &d));
    LONGS_EQUAL(r, static_cast<int>(d.reason));
    LONGS_EQUAL(r * 60, d.counter);
  }
  for (int c = 1; c <= 6; ++c) {
    ModeCommand d;
    LONGS_EQUAL(Result::Ok, encode(ModeCommand{static_cast<ModeCommandCode>(c), 255}, &f));
    LONGS_EQUAL(Result::Ok, decode(f, &d));
    LONGS_EQUAL(c, static_cast<int>(d.command));
  }
  for (int r = 1; r <= 8; ++r) {
    CommandAck d;
    LONGS_EQUAL(Result::Ok, encode(CommandAck{0x02B, false, static_cast<AckReason>(r), 7}, &f));
    LONGS_EQUAL(Result::Ok, decode(f, &d));
    CHECK_FALSE(d.accepted);
    LONGS_EQUAL(r, static_cast<int>(d.reason));
    LONGS_EQUAL(0x02B, d.acked_id);
  }
  for (int st = 0; st <= 9; ++st) {
    for (int fc = 0; fc <= 13; ++fc) {
      Status s;
      s.state = static_cast<ControllerState>(st);
      s.fault = static_cast<FaultCode>(fc);
      s.controller = static_cast<ControllerType>((st + fc) % 2);
      s.drives_enabled = st & 1;
      s.move_active = fc & 1;
      s.in_position = st & 2;
      s.limit_active = fc & 2;
      s.heartbeat_ok = fc & 4;
      s.move_id = static_cast<uint8_t>(st * 25);
      s.fault_node = static_cast<uint8_t>(fc * 9);
      s.counter = static_cast<uint8_t>(st * fc);
      Status d;
      LONGS_EQUAL(Result::Ok, encode(s, &f));
      LONGS_EQUAL(Result::Ok, decode(f, &d));
      CHECK(d.state == s.state && d.fault == s.fault && d.controller == s.controller);
      CHECK(d.drives_enabled == s.drives_enabled && d.move_active == s.move_active);
      CHECK(d.in_position == s.in_position && d.limit_active == s.limit_active && d.heartbeat_ok == s.heartbeat_ok);
      CHECK(d.move_id == s.move_id && d.fault_node == s.fault_node && d.counter == s.counter);
    }
  }
}

// =============================================================================================
// Malformed frames.

TEST_GROUP(ProtocolMalformed){};

TEST(ProtocolMalformed, WrongIdLengthFrameTypeForEveryMessage) {
  Rng rng{7};
  for (const MessageDef* m : all_messages()) {
    auto raws = random_raws(*m, rng);
    make_consistent(*m, raws);
    const CanFrame good = pack_raw(*m, raws);
    CanFrame out;
    LONGS_EQUAL(Result::Ok, decode_encode(m->kind, good, &out));
    for (const MessageDef* other : all_messages()) {  // every other identifier
      if (other == m) continue;
      CanFrame f = good;
      f.id = other->id;
      LONGS_EQUAL_TEXT(Result::WrongId, decode_encode(m->kind, f, &out), m->name);
    }
    for (uint8_t dlc = 0; dlc <= 8; ++dlc) {
      if (dlc == m->dlc) continue;
      CanFrame f = good;
      f.dlc = dlc;
      LONGS_EQUAL_TEXT(Result::WrongLength, decode_encode(m->kind, f, &out), m->name);
    }
    CanFrame f = good;
    f.extended = true;
    LONGS_EQUAL_TEXT(Result::WrongFrameType, decode_encode(m->kind, f, &out), m->name);
    f = good;
    f.rtr = true;
    LONGS_EQUAL_TEXT(Result::WrongFrameType, decode_encode(m->kind, f, &out), m->name);
    // Bytes beyond the DLC are not part of the frame and are ignored.
    f = good;
    for (int i = m->dlc; i < 8; ++i) f.data[i] = 0xEE;
    LONGS_EQUAL_TEXT(Result::Ok, decode_encode(m->kind, f, &out), m->name);
  }
}

TEST(ProtocolMalformed, EveryReservedBitIsRejected) {
  int reserved_bits = 0;
  for (const MessageDef* m : all_messages()) {
    std::vector<int64_t> raws(m->signal_count, 0);
    for (size_t j = 0; j < m->signal_count; ++j) {
      const SignalDef& s = m->signals[j];
      raws[j] = s.values ? s.values[0].raw : s.raw_min < 0 ? 0 : s.raw_min;
    }
    make_consistent(*m, raws);
    const CanFrame good = pack_raw(*m, raws);
    uint64_t used = 0;
    for (size_t j = 0; j < m->signal_count; ++j)
      used |= ((uint64_t{1} << m->signals[j].length) - 1) << m->signals[j].start;
    for (int bit = 0; bit < m->dlc * 8; ++bit) {
      if (used >> bit & 1) continue;
      CanFrame f = good;
      f.data[bit / 8] = static_cast<uint8_t>(f.data[bit / 8] | (1u << (bit % 8)));
      CanFrame out;
      LONGS_EQUAL_TEXT(Result::BadValue, decode_encode(m->kind, f, &out), m->name);
      ++reserved_bits;
    }
  }
  // MoveExecute and MoveCheck 6 each (bits 10-15), CommandAck 4 (12-15), Status 2 (22-23), the four command pose
  // halves 2 each (54-55), JogCommand 1 (55), the four frame halves 2 each (62-63), CheckResult 7 (9-15), the two
  // leg-length frames 1 each (63).
  LONGS_EQUAL(6 * 2 + 4 + 2 + 4 * 2 + 1 + 4 * 2 + 7 + 2, reserved_bits);
}

TEST(ProtocolMalformed, EnumValuesOutsideTheirTables) {
  for (const MessageDef* m : all_messages()) {
    for (size_t j = 0; j < m->signal_count; ++j) {
      const SignalDef& s = m->signals[j];
      if (s.values == nullptr) continue;
      // Every raw value the field can carry that is not in the table.
      for (int64_t raw = 0; raw < (int64_t{1} << s.length); ++raw) {
        bool listed = false;
        for (size_t k = 0; k < s.value_count; ++k) listed = listed || s.values[k].raw == raw;
        if (listed) continue;
        std::vector<int64_t> raws(m->signal_count, 0);
        for (size_t i = 0; i < m->signal_count; ++i) {
          const SignalDef& t = m->signals[i];
          raws[i] = t.values ? t.values[0].raw : std::max<int64_t>(t.raw_min, 0);
        }
        make_consistent(*m, raws);
        raws[j] = raw;
        CanFrame out;
        LONGS_EQUAL_TEXT(Result::BadValue, decode_encode(m->kind, pack_raw(*m, raws), &out),
                         (std::string(m->name) + "." + s.name).c_str());
      }
    }
  }
}

TEST(ProtocolMalformed, RawValuesOutsideTheRange) {
  CanFrame out;
  MoveTargetPosition p;
  const MessageDef& mp = *message_def(MessageKind::MoveTargetPosition);
  for (int64_t raw : {100001, -100001, 131071, -131072}) {
    for (size_t axis = 0; axis < 3; ++axis) {
      std::vector<int64_t> raws{0, 0, 0, 5};
      raws[axis] = raw;
      p.move_id = 99;
      LONGS_EQUAL(Result::OutOfRange, decode(pack_raw(mp, raws), &p));
      LONGS_EQUAL(99, p.move_id);  // untouched
    }
  }
  const MessageDef& mo = *message_def(MessageKind::MoveTargetOrientation);
  for (int64_t raw : {130001, -130001}) {
    LONGS_EQUAL(Result::OutOfRange,
                decode_encode(MessageKind::MoveTargetOrientation, pack_raw(mo, {0, raw, 0, 0}), &out));
  }
  const MessageDef& mt = *message_def(MessageKind::PoseActualZRoll);
  for (int64_t raw : {3200001, -3200001}) {
    LONGS_EQUAL(Result::OutOfRange, decode_encode(MessageKind::PoseActualZRoll, pack_raw(mt, {0, raw, 0}), &out));
  }
  for (int64_t raw : {4000001, -4000001}) {
    LONGS_EQUAL(Result::OutOfRange, decode_encode(MessageKind::PoseActualZRoll, pack_raw(mt, {raw, 0, 0}), &out));
  }
  const MessageDef& me = *message_def(MessageKind::MoveExecute);
  for (int64_t raw : {0, 201, 255}) {
    for (size_t i = 2; i < 5; ++i) {
      std::vector<int64_t> raws{1, 0, 200, 200, 200};
      raws[i] = raw;
      LONGS_EQUAL(Result::OutOfRange, decode_encode(MessageKind::MoveExecute, pack_raw(me, raws), &out));
    }
  }
  const MessageDef& ms = *message_def(MessageKind::Status);
  LONGS_EQUAL(Result::OutOfRange,
              decode_encode(MessageKind::Status, pack_raw(ms, {0, 0, 0, 0, 0, 0, 0, 0, 0, 128, 0}), &out));
  const MessageDef& mc = *message_def(MessageKind::CycleStats);
  LONGS_EQUAL(Result::OutOfRange, decode_encode(MessageKind::CycleStats, pack_raw(mc, {0, 0, 0, 0, 201}), &out));
}

TEST(ProtocolMalformed, InconsistentAck) {
  const MessageDef& m = *message_def(MessageKind::CommandAck);
  CommandAck a;
  a.tag = 77;
  LONGS_EQUAL(Result::BadValue, decode(pack_raw(m, {0x28, 1, 3, 0}), &a));  // accepted with a reason
  LONGS_EQUAL(Result::BadValue, decode(pack_raw(m, {0x28, 0, 0, 0}), &a));  // rejected without one
  LONGS_EQUAL(77, a.tag);
}

TEST(ProtocolMalformed, NullOutputsAndUntouchedOutputs) {
  CanFrame f;
  LONGS_EQUAL(Result::Ok, encode(SupervisorHeartbeat{1}, &f));
  LONGS_EQUAL(Result::NullArgument, decode(f, static_cast<SupervisorHeartbeat*>(nullptr)));
  LONGS_EQUAL(Result::NullArgument, decode(f, static_cast<PoseActualXY*>(nullptr)));
  LONGS_EQUAL(Result::NullArgument, decode(f, static_cast<Status*>(nullptr)));
  LONGS_EQUAL(Result::NullArgument, encode(SupervisorHeartbeat{1}, nullptr));
  LONGS_EQUAL(Result::NullArgument, encode(PoseActualXY{}, nullptr));
  // A heartbeat frame is not a status frame: the output keeps its values.
  Status s;
  s.counter = 9;
  LONGS_EQUAL(Result::WrongId, decode(f, &s));
  LONGS_EQUAL(9, s.counter);
  // Decoded values are never NaN: every raw pattern of a pose frame decodes to finite values or fails.
  Rng rng{3};
  for (int i = 0; i < 20000; ++i) {
    CanFrame g;
    g.id = kIdPoseActualXY;
    g.dlc = 8;
    const uint64_t bits = rng.next();
    for (int b = 0; b < 8; ++b) g.data[b] = static_cast<uint8_t>(bits >> (8 * b));
    PoseActualXY p;
    if (decode(g, &p) == Result::Ok) CHECK(std::isfinite(p.x) && std::isfinite(p.y));
  }
}

// =============================================================================================
// Encoding refuses what it cannot represent.

TEST_GROUP(ProtocolEncodeRange) {
  CanFrame f;
  void setup() override { f = frame(0x123, {1, 2, 3}); }
  void untouched() {
    UNSIGNED_LONGS_EQUAL(0x123, f.id);
    UNSIGNED_LONGS_EQUAL(3, f.dlc);
    LONGS_EQUAL(1, f.data[0]);
  }
};

TEST(ProtocolEncodeRange, PositionsAndAngles) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  for (float bad : {1.00001f, -1.00001f, 2.0f, -100.0f, 1e30f, nan, inf, -inf}) {
    LONGS_EQUAL(Result::OutOfRange, encode(MoveTargetPosition{bad, 0, 0, 0}, &f));
    LONGS_EQUAL(Result::OutOfRange, encode(StreamSetpointPosition{0, bad, 0, 0}, &f));
    LONGS_EQUAL(Result::OutOfRange, encode(FrameSetPosition{FrameId::Tool, 0, bad, 0}, &f));
    untouched();
  }
  for (float bad : {1.30001f, -1.30001f, 3.1416f, nan, inf}) {
    LONGS_EQUAL(Result::OutOfRange, encode(MoveTargetOrientation{bad, 0, 0, 0}, &f));
    LONGS_EQUAL(Result::OutOfRange, encode(StreamSetpointOrientation{0, bad, 0, 0}, &f));
    LONGS_EQUAL(Result::OutOfRange, encode(FrameSetOrientation{FrameId::Work, 0, bad, 0}, &f));
    untouched();
  }
  for (float bad : {4.000001f, -4.000001f, 16.0f, nan, inf}) {
    LONGS_EQUAL(Result::OutOfRange, encode(PoseActualXY{bad, 0, 0}, &f));
    LONGS_EQUAL(Result::OutOfRange, encode(SoftLimitSet{0, bad, 20.0f}, &f));
    untouched();
  }
  for (float bad : {3.200002f, -3.200002f, 6.3f, nan}) {
    LONGS_EQUAL(Result::OutOfRange, encode(PoseReferencePitchYaw{0, bad, 0}, &f));
    untouched();
  }
}

TEST(ProtocolEncodeRange, ScalesStatsAndIntegers) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (float bad : {0.0f, 0.002f, 1.003f, -0.5f, nan}) {
    LONGS_EQUAL(Result::OutOfRange, encode(MoveExecute{1, MotionProfile::Trapezoid, bad, 1, 1}, &f));
    LONGS_EQUAL(Result::OutOfRange, encode(MoveExecute{1, MotionProfile::Trapezoid, 1, bad, 1}, &f));
    LONGS_EQUAL(Result::OutOfRange, encode(MoveExecute{1, MotionProfile::Trapezoid, 1, 1, bad}, &f));
  }
  LONGS_EQUAL(Result::OutOfRange, encode(CycleStats{0.0656f, 0, 0, 0, 0}, &f));
  LONGS_EQUAL(Result::OutOfRange, encode(CycleStats{-0.001f, 0, 0, 0, 0}, &f));
  LONGS_EQUAL(Result::OutOfRange, encode(CycleStats{0, 0, 16, 0, 0}, &f));
  LONGS_EQUAL(Result::OutOfRange, encode(CycleStats{0, 0, 0, 4096, 0}, &f));
  LONGS_EQUAL(Result::OutOfRange, encode(CycleStats{0, 0, 0, 0, 1.01f}, &f));
  LONGS_EQUAL(Result::OutOfRange, encode(CommandAck{0x800, true, AckReason::None, 0}, &f));
  Status s;
  s.fault_node = 128;
  LONGS_EQUAL(Result::OutOfRange, encode(s, &f));
  untouched();
}

TEST(ProtocolEncodeRange, EnumsOutsideTheirTablesAndInconsistentAck) {
  LONGS_EQUAL(Result::BadValue, encode(EStop{static_cast<EStopReason>(4), 0}, &f));
  LONGS_EQUAL(Result::BadValue, encode(ModeCommand{static_cast<ModeCommandCode>(0), 0}, &f));
  LONGS_EQUAL(Result::BadValue, encode(ModeCommand{static_cast<ModeCommandCode>(7), 0}, &f));
  LONGS_EQUAL(Result::BadValue, encode(MoveExecute{0, static_cast<MotionProfile>(2), 1, 1, 1}, &f));
  LONGS_EQUAL(Result::BadValue, encode(CommandAck{0x28, false, static_cast<AckReason>(9), 0}, &f));
  LONGS_EQUAL(Result::BadValue, encode(CommandAck{0x28, true, AckReason::Busy, 0}, &f));
  LONGS_EQUAL(Result::BadValue, encode(CommandAck{0x28, false, AckReason::None, 0}, &f));
  Status s;
  s.state = static_cast<ControllerState>(11);
  LONGS_EQUAL(Result::BadValue, encode(s, &f));
  s = Status{};
  s.fault = static_cast<FaultCode>(15);
  LONGS_EQUAL(Result::BadValue, encode(s, &f));
  s = Status{};
  s.controller = static_cast<ControllerType>(2);
  LONGS_EQUAL(Result::BadValue, encode(s, &f));
  LONGS_EQUAL(Result::BadValue, encode(FrameSetOrientation{FrameId::Pivot, 0, 0, 0}, &f));  // a pivot is a point
  LONGS_EQUAL(Result::BadValue, encode(SoftLimitSet{6, 0, 0}, &f));
  LONGS_EQUAL(Result::BadValue, encode(Query{static_cast<QueryItem>(6), 0}, &f));
  LONGS_EQUAL(Result::BadValue, encode(JogCommand{{0, 0, 0, 0, 0, 0}, static_cast<JogFrame>(2), 0}, &f));
  DriveStates d;
  d.drive[3] = static_cast<DriveState402>(9);
  LONGS_EQUAL(Result::BadValue, encode(d, &f));
  untouched();
}

// =============================================================================================

TEST_GROUP(ProtocolClassify){};

TEST(ProtocolClassify, EveryOwnIdentifier) {
  LONGS_EQUAL(MessageKind::EStop, classify(0x010u));
  LONGS_EQUAL(MessageKind::StreamSetpointPosition, classify(0x018u));
  LONGS_EQUAL(MessageKind::StreamSetpointOrientation, classify(0x019u));
  LONGS_EQUAL(MessageKind::SupervisorHeartbeat, classify(0x020u));
  LONGS_EQUAL(MessageKind::ModeCommand, classify(0x028u));
  LONGS_EQUAL(MessageKind::MoveTargetPosition, classify(0x029u));
  LONGS_EQUAL(MessageKind::MoveTargetOrientation, classify(0x02Au));
  LONGS_EQUAL(MessageKind::MoveExecute, classify(0x02Bu));
  LONGS_EQUAL(MessageKind::CommandAck, classify(0x040u));
  LONGS_EQUAL(MessageKind::Status, classify(0x041u));
  LONGS_EQUAL(MessageKind::JogCommand, classify(0x01Au));
  LONGS_EQUAL(MessageKind::MoveCheck, classify(0x02Cu));
  LONGS_EQUAL(MessageKind::FrameSetPosition, classify(0x030u));
  LONGS_EQUAL(MessageKind::FrameSetOrientation, classify(0x031u));
  LONGS_EQUAL(MessageKind::SoftLimitSet, classify(0x032u));
  LONGS_EQUAL(MessageKind::Query, classify(0x033u));
  LONGS_EQUAL(MessageKind::MoveResult, classify(0x042u));
  LONGS_EQUAL(MessageKind::CheckResult, classify(0x043u));
  LONGS_EQUAL(MessageKind::PoseActualXY, classify(0x050u));
  LONGS_EQUAL(MessageKind::PoseActualZRoll, classify(0x051u));
  LONGS_EQUAL(MessageKind::PoseActualPitchYaw, classify(0x052u));
  LONGS_EQUAL(MessageKind::PoseReferenceXY, classify(0x053u));
  LONGS_EQUAL(MessageKind::PoseReferenceZRoll, classify(0x054u));
  LONGS_EQUAL(MessageKind::PoseReferencePitchYaw, classify(0x055u));
  LONGS_EQUAL(MessageKind::FrameReportPosition, classify(0x058u));
  LONGS_EQUAL(MessageKind::FrameReportOrientation, classify(0x059u));
  LONGS_EQUAL(MessageKind::SoftLimitReport, classify(0x05Au));
  LONGS_EQUAL(MessageKind::LegLengths123, classify(0x05Bu));
  LONGS_EQUAL(MessageKind::LegLengths456, classify(0x05Cu));
  LONGS_EQUAL(MessageKind::DriveStates, classify(0x05Du));
  LONGS_EQUAL(MessageKind::CycleStats, classify(0x060u));
  for (const MessageDef* m : all_messages()) LONGS_EQUAL(m->kind, classify(m->id));
}

TEST(ProtocolClassify, CanopenAndEverythingElseIsNotOurs) {
  int ours = 0;
  for (uint32_t id = 0; id <= 0x7FF; ++id) {
    const MessageKind k = classify(id);
    if (k != MessageKind::None) {
      ++ours;
      CHECK(id >= 0x010 && id <= 0x07F);
      LONGS_EQUAL(id, message_def(k)->id);
    }
  }
  LONGS_EQUAL(31, ours);
  // The CANopen predefined connection set for node-ids 1..127.
  LONGS_EQUAL(MessageKind::None, classify(0x000u));  // NMT
  LONGS_EQUAL(MessageKind::None, classify(0x080u));  // SYNC
  LONGS_EQUAL(MessageKind::None, classify(0x100u));  // TIME
  LONGS_EQUAL(MessageKind::None, classify(0x7E4u));  // LSS
  LONGS_EQUAL(MessageKind::None, classify(0x7E5u));
  for (uint32_t node = 1; node <= 127; ++node) {
    for (uint32_t base :
         {0x080u, 0x180u, 0x200u, 0x280u, 0x300u, 0x380u, 0x400u, 0x480u, 0x500u, 0x580u, 0x600u, 0x700u}) {
      LONGS_EQUAL(MessageKind::None, classify(base + node));
    }
  }
  // Out-of-range and extended identifiers.
  LONGS_EQUAL(MessageKind::None, classify(0x800u));
  LONGS_EQUAL(MessageKind::None, classify(0x10010u));
  CanFrame f = frame(kIdEStop, {0, 0});
  LONGS_EQUAL(MessageKind::EStop, classify(f));
  CHECK(is_estop(f));
  f.extended = true;
  LONGS_EQUAL(MessageKind::None, classify(f));
  CHECK_FALSE(is_estop(f));
  f.extended = false;
  f.rtr = true;
  LONGS_EQUAL(MessageKind::None, classify(f));
  // An E-stop frame that does not decode is still an E-stop.
  f = frame(kIdEStop, {0xFF});
  EStop e;
  LONGS_EQUAL(Result::WrongLength, decode(f, &e));
  CHECK(is_estop(f));
}

TEST(ProtocolClassify, ResultNames) {
  STRCMP_EQUAL("ok", to_string(Result::Ok));
  STRCMP_EQUAL("wrong identifier", to_string(Result::WrongId));
  STRCMP_EQUAL("wrong frame type", to_string(Result::WrongFrameType));
  STRCMP_EQUAL("wrong length", to_string(Result::WrongLength));
  STRCMP_EQUAL("out of range", to_string(Result::OutOfRange));
  STRCMP_EQUAL("bad value", to_string(Result::BadValue));
  STRCMP_EQUAL("null argument", to_string(Result::NullArgument));
}
