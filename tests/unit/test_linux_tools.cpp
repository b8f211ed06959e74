// The host-side code of the Linux programs: sixdof-drivesim's --fault and --nodes parsers
// (tools/drivesim), sixdof-ctl's stream file and its Client against the firmware App on the sim board
// (tools/ctl), and the image sixdof-host builds from files (tools/host).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "firmware/default_image.hpp"
#include "platform/gain_table.hpp"
#include "ports/sim/sim_board.hpp"
#include "tests/support/tool_fixtures.hpp"
#include "tools/ctl/client.hpp"
#include "tools/drivesim/fault_schedule.hpp"
#include "tools/host/host_image.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;
using Kind = ScheduledFault::Kind;

namespace {

/// What `f` throws as E, or a text that no expected message contains.
template <class E>
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

/// The number after " `key` " in `text`, after `from`.
double value_after(const std::string& text, const std::string& from, const std::string& key) {
  const size_t start = text.find(from);
  CHECK_TEXT(start != std::string::npos, text.c_str());
  const size_t at = text.find(" " + key + " ", start);
  CHECK_TEXT(at != std::string::npos, text.c_str());
  return std::strtod(text.c_str() + at + key.size() + 2, nullptr);
}

std::vector<StreamPoint> stream_of(const std::string& text) {
  std::istringstream in(text);
  return read_stream_csv(in, "s.csv");
}

std::string stream_error(const std::string& text) {
  return error_of<std::invalid_argument>([&] { stream_of(text); });
}

}  // namespace

// --- sixdof-drivesim: --fault, --nodes -----------------------------------------------------------

TEST_GROUP(FaultSchedule){};

TEST(FaultSchedule, EveryKindWithItsValue) {
  const struct {
    const char* text;
    Kind kind;
    const char* name;
    double value;
  } cases[] = {
      {"3:heartbeat-off@2.5", Kind::HeartbeatOff, "heartbeat-off", 0},
      {"3:heartbeat-on@2.5", Kind::HeartbeatOn, "heartbeat-on", 0},
      {"3:tpdo-off@2.5", Kind::TpdoOff, "tpdo-off", 0},
      {"3:tpdo-on@2.5", Kind::TpdoOn, "tpdo-on", 0},
      {"3:emcy=0x2310@2.5", Kind::Emcy, "emcy", 0x2310},
      {"3:quick-stop@2.5", Kind::QuickStop, "quick-stop", 0},
      {"3:noise=1e-6@2.5", Kind::Noise, "noise", 1e-6},
      {"3:silent@2.5", Kind::Silent, "silent", 0},
      {"3:online@2.5", Kind::Online, "online", 0},
  };
  for (const auto& c : cases) {
    const ScheduledFault f = parse_fault(c.text);
    STRCMP_EQUAL_TEXT(c.name, to_string(f.kind), c.text);
    CHECK_TEXT(f.kind == c.kind, c.text);
    CHECK_EQUAL(3, f.node);
    DOUBLES_EQUAL(c.value, f.value, 0);
    DOUBLES_EQUAL(2.5, f.at_s, 0);
    CHECK_FALSE(f.after_first_sync);
    CHECK_FALSE(f.done);
  }
  DOUBLES_EQUAL(65535, parse_fault("1:emcy=0xFFFF@0").value, 0);
  DOUBLES_EQUAL(1, parse_fault("1:emcy=1@0").value, 0);
  DOUBLES_EQUAL(0.01, parse_fault("1:noise=0.01@0").value, 0);
  CHECK_EQUAL(127, parse_fault("127:silent@0").node);
}

TEST(FaultSchedule, TimeSinceStartOrSinceTheFirstSync) {
  ScheduledFault f = parse_fault("2:silent@2.5s");
  DOUBLES_EQUAL(2.5, f.at_s, 0);
  CHECK_FALSE(f.after_first_sync);
  f = parse_fault("2:silent@sync+1.5s");
  DOUBLES_EQUAL(1.5, f.at_s, 0);
  CHECK_TRUE(f.after_first_sync);
  f = parse_fault("2:silent@sync+0.25");
  DOUBLES_EQUAL(0.25, f.at_s, 0);
  CHECK_TRUE(f.after_first_sync);
  DOUBLES_EQUAL(0, parse_fault("2:silent@0").at_s, 0);
}

TEST(FaultSchedule, MalformedFaultsAreRefusedSayingWhy) {
  const struct {
    const char* text;
    const char* reason;
  } cases[] = {
      {"3:silent", "expected NODE:KIND[=VALUE]@TIME"},
      {"3silent@1", "expected NODE:KIND[=VALUE]@TIME"},
      {"3@1:silent", "expected NODE:KIND[=VALUE]@TIME"},
      {"3:explode@1", "unknown kind \"explode\" (one of heartbeat-off, heartbeat-on, tpdo-off"},
      {"0:silent@1", "node \"0\" is not a node-id 1..127"},
      {"128:silent@1", "node \"128\" is not a node-id 1..127"},
      {"x:silent@1", "node \"x\" is not a node-id 1..127"},
      {"3:silent@-1", "time must not be negative"},
      {"3:silent@sync+-0.5s", "time must not be negative"},
      {"3:emcy@1", "emcy needs =VALUE"},
      {"3:emcy=@1", "emcy needs =VALUE"},
      {"3:emcy=0x10000@1", "EMCY code \"0x10000\" is not 0x0001..0xFFFF"},
      {"3:emcy=0@1", "EMCY code \"0\" is not 0x0001..0xFFFF"},
      {"3:emcy=0x23G0@1", "EMCY code \"0x23G0\" is not 0x0001..0xFFFF"},
      {"3:noise=-1e-6@1", "noise must be 0..0.01 m"},
      {"3:noise=0.02@1", "noise must be 0..0.01 m"},
      {"3:noise=abc@1", "noise \"abc\" is not a number"},
      {"3:silent=1@1", "silent takes no value"},
      {"3:silent@2.5x", "time \"2.5x\" is not a number"},
      {"3:silent@2.5ss", "time \"2.5s\" is not a number"},
      {"3:silent@", "time \"\" is not a number"},
      {"3:silent@sync+", "time \"\" is not a number"},
      {"3:silent@inf", "time \"inf\" is not a number"},
  };
  for (const auto& c : cases) {
    const std::string e = error_of<std::invalid_argument>([&] { parse_fault(c.text); });
    STRCMP_CONTAINS_TEXT(std::string("--fault ").append(c.text).append(": ").c_str(), e.c_str(), c.text);
    STRCMP_CONTAINS_TEXT(c.reason, e.c_str(), c.text);
  }
  STRCMP_CONTAINS("silent takes no value", error_of<std::invalid_argument>([] { parse_fault("3:silent=@1"); }).c_str());
}

TEST(FaultSchedule, NodeLists) {
  CHECK_TRUE(parse_nodes("1-6") == (std::vector<int>{1, 2, 3, 4, 5, 6}));
  CHECK_TRUE(parse_nodes("2") == (std::vector<int>{2}));
  CHECK_TRUE(parse_nodes("1,3,5") == (std::vector<int>{1, 3, 5}));
  CHECK_TRUE(parse_nodes("1-3,6") == (std::vector<int>{1, 2, 3, 6}));
  CHECK_TRUE(parse_nodes("127") == (std::vector<int>{127}));
  for (const char* bad : {"", "6-1", "0", "1,,2", "a", "1,", ",1", "1-", "-3", "1-128", "1-3-5"}) {
    const std::string e = error_of<std::invalid_argument>([&] { parse_nodes(bad); });
    STRCMP_CONTAINS_TEXT((std::string("--nodes ") + bad + ":").c_str(), e.c_str(), bad);
  }
  STRCMP_CONTAINS("6-1 is an empty range", error_of<std::invalid_argument>([] { parse_nodes("6-1"); }).c_str());
  STRCMP_CONTAINS("\"0\" is not a node-id 1..127", error_of<std::invalid_argument>([] { parse_nodes("0"); }).c_str());
}

// --- sixdof-ctl: the stream file -----------------------------------------------------------------

TEST_GROUP(StreamCsv){};

TEST(StreamCsv, RowsInSecondsMillimetresAndDegreesBecomeSi) {
  const std::vector<StreamPoint> p = stream_of(
      "# a set-point file\n"
      "t,x,y,z,roll,pitch,yaw\r\n"
      "0,0,0,540,0,0,0\n"
      "\n"
      "# half a second later\n"
      "0.5,10,-5.5,545,1,-2,90\r\n"
      "1.25,0,0,540,0,0,0\n");
  CHECK_EQUAL(3, int(p.size()));
  DOUBLES_EQUAL(0.0, p[0].t, 0);
  DOUBLES_EQUAL(0.54, p[0].pose[2], 1e-12);
  DOUBLES_EQUAL(0.5, p[1].t, 0);
  DOUBLES_EQUAL(0.010, p[1].pose[0], 1e-12);
  DOUBLES_EQUAL(-0.0055, p[1].pose[1], 1e-12);
  DOUBLES_EQUAL(0.545, p[1].pose[2], 1e-12);
  DOUBLES_EQUAL(M_PI / 180, p[1].pose[3], 1e-12);
  DOUBLES_EQUAL(-M_PI / 90, p[1].pose[4], 1e-12);
  DOUBLES_EQUAL(M_PI / 2, p[1].pose[5], 1e-12);
  DOUBLES_EQUAL(1.25, p[2].t, 0);
}

TEST(StreamCsv, BadFilesAreRefusedNamingTheLine) {
  const std::string h = "t,x,y,z,roll,pitch,yaw\n";
  STRCMP_EQUAL("s.csv: no header line (t,x,y,z,roll,pitch,yaw)", stream_error("").c_str());
  STRCMP_EQUAL("s.csv: no header line (t,x,y,z,roll,pitch,yaw)", stream_error("# only a comment\n").c_str());
  STRCMP_EQUAL("s.csv: no set-points", stream_error(h + "# nothing\n").c_str());
  STRCMP_EQUAL("s.csv:1: the header must be t,x,y,z,roll,pitch,yaw (s, mm, deg)",
               stream_error("t,x,y,z\n0,0,0,0\n").c_str());
  STRCMP_EQUAL("s.csv:3: times must start at 0 or later and increase",
               stream_error(h + "0,0,0,540,0,0,0\n0,1,0,540,0,0,0\n").c_str());
  STRCMP_EQUAL("s.csv:4: times must start at 0 or later and increase",
               stream_error(h + "0,0,0,540,0,0,0\n# c\n-0.1,1,0,540,0,0,0\n").c_str());
  STRCMP_EQUAL("s.csv:2: times must start at 0 or later and increase", stream_error(h + "-1,0,0,540,0,0,0\n").c_str());
  STRCMP_EQUAL("s.csv:2: 7 columns expected", stream_error(h + "0,0,0,540,0,0\n").c_str());
  STRCMP_EQUAL("s.csv:2: 7 columns expected", stream_error(h + "0,0,0,540,0,0,0,0\n").c_str());
  STRCMP_EQUAL("s.csv:2: column 2 \"abc\" is not a number", stream_error(h + "0,abc,0,540,0,0,0\n").c_str());
  STRCMP_EQUAL("s.csv:2: column 4 \"540mm\" is not a number", stream_error(h + "0,0,0,540mm,0,0,0\n").c_str());
  STRCMP_EQUAL("s.csv:2: column 3 \"\" is not a number", stream_error(h + "0,0,,540,0,0,0\n").c_str());
  STRCMP_EQUAL("s.csv:2: column 7 \"nan\" is not a number", stream_error(h + "0,0,0,540,0,0,nan\n").c_str());
  STRCMP_EQUAL("s.csv:2: 7 columns expected", stream_error(h + "0,0,0,540,0,0,0,\n").c_str());
}

// --- sixdof-ctl: the Client against the App on the sim board ---------------------------------------

TEST_GROUP(Client) {
  sim::SimBoard board{default_image()};
  std::ostringstream out, err;
  std::unique_ptr<Client> client;

  void setup() override {
    board.supervisor().heartbeat = false;  // the client is the supervising computer: one heartbeat
    // The pump: one control period of the board, then the client's node handles what it received.
    client = std::make_unique<Client>(
        *board.platform().network().attach(),
        [this](uint64_t* now) {
          step();
          *now = board.now();
          return true;
        },
        out, err, false);
    board.launch(board.geometry().home);
    for (int i = 0; i < 2500 && board.app().supervisor().state() != SupervisorState::Idle; ++i) step();
    CHECK_TRUE_TEXT(board.app().supervisor().state() == SupervisorState::Idle, "not homed in 10 s");
  }
  void step() {
    board.cycle();
    client->node().cycle(board.now());
  }
  double plant(int axis) { return board.platform().plant().pose()(axis); }
};

TEST(Client, StatusPrintsTheStateAndThePose) {
  CHECK_EQUAL(exit_code::kDone, client->status());
  STRCMP_CONTAINS("state Disarmed, fault None, controller mpc, drives enabled, in position\npose x ",
                  out.str().c_str());
  DOUBLES_EQUAL(540.0, value_after(out.str(), "pose", "z"), 0.1);  // mm
  DOUBLES_EQUAL(0.0, value_after(out.str(), "pose", "x"), 0.1);
  STRCMP_CONTAINS(" (mm, deg)\n", out.str().c_str());
  STRCMP_EQUAL("", err.str().c_str());
}

TEST(Client, ARelativeMoveArmsMovesAndReportsTheFinalError) {
  const Vector6<double> home = board.geometry().home;
  MoveRequest m;
  m.pose[0] = 0.010;  // 10 mm in x
  m.pose[5] = 0.02;   // and 0.02 rad in yaw, from the actual pose
  CHECK_EQUAL(exit_code::kDone, client->move(m));
  STRCMP_CONTAINS(", in position; final error x ", out.str().c_str());
  CHECK_TRUE(std::fabs(value_after(out.str(), "final error", "x")) < 0.5);    // mm
  CHECK_TRUE(std::fabs(value_after(out.str(), "final error", "yaw")) < 0.2);  // deg
  DOUBLES_EQUAL(home[0] + 0.010, plant(0), 1e-3);
  DOUBLES_EQUAL(home[5] + 0.02, plant(5), 3.5e-3);
  DOUBLES_EQUAL(home[2], plant(2), 1e-3);
  CHECK_TRUE(client->node().last_status().state == protocol::ControllerState::Armed);
  CHECK_EQUAL(1, client->node().last_status().move_id);
  STRCMP_EQUAL("", err.str().c_str());
}

TEST(Client, ARefusedMoveExitsOneWithTheReasonInWords) {
  MoveRequest m;
  m.pose[0] = 0.15;  // the workspace is ±0.10 m about home
  CHECK_EQUAL(exit_code::kRefused, client->move(m));
  STRCMP_CONTAINS("sixdof-ctl: refused: OutOfWorkspace (1); state Armed", err.str().c_str());
  DOUBLES_EQUAL(board.geometry().home[0], plant(0), 1e-3);
}

TEST(Client, ASpeedOutOfRangeIsBadUsage) {
  MoveRequest m;
  m.speed = 0.001;
  CHECK_EQUAL(exit_code::kUsage, client->move(m));
  STRCMP_EQUAL("sixdof-ctl: --speed must be 0.005..1\n", err.str().c_str());
}

TEST_GROUP(ClientAlone){};

TEST(ClientAlone, NoControllerOnTheBusIsATimeout) {
  sim::SimCanNetwork network;
  std::ostringstream out, err;
  uint64_t t = 0;
  int pumps = 0;
  Client* self = nullptr;
  Client client(
      *network.attach(),
      [&](uint64_t* now) {
        t += 10000;
        network.advance_to(t);
        self->node().cycle(t);
        *now = t;
        ++pumps;
        return true;
      },
      out, err, false);
  self = &client;
  CHECK_EQUAL(exit_code::kTimeout, client.status());
  STRCMP_EQUAL("sixdof-ctl: no controller answered on the bus\n", err.str().c_str());
  CHECK_TRUE(pumps >= 100 && pumps <= 102);  // answer_timeout_us = 1 s of 10 ms ticks
  STRCMP_EQUAL("", out.str().c_str());
}

// --- sixdof-host: the image from files -----------------------------------------------------------

namespace {

std::string image_error(const HostImageOptions& o) {
  return error_of<ImageError>([&] {
    HostImage h;
    build_host_image(o, &h);
  });
}

std::string random_bytes(size_t n) {
  std::mt19937 rng(7);
  std::string s(n, '\0');
  for (char& c : s) c = char(rng() & 0xFF);
  return s;
}

}  // namespace

TEST_GROUP(HostImage){};

TEST(HostImage, ARateSetsThePeriodAndRecomputesTheGainRows) {
  HostImage compiled;
  build_host_image(HostImageOptions{}, &compiled);
  CHECK_EQUAL(4000u, period_us(compiled.image.config));
  CHECK_TRUE(compiled.notes.empty());
  HostImage same;
  build_host_image(HostImageOptions{"", "", 250}, &same);
  CHECK_TRUE(same.notes.empty());  // the table's own period: nothing to recompute

  HostImage h;
  build_host_image(HostImageOptions{"", "", 200}, &h);
  CHECK_EQUAL(5000u, period_us(h.image.config));
  CHECK_EQUAL(1, int(h.notes.size()));
  STRCMP_CONTAINS("gain rows recomputed for ts = 0.005 s", h.notes[0].c_str());
  POINTERS_EQUAL(h.gain_table.data(), h.image.gain_table);
  CHECK_EQUAL(h.gain_table.size(), h.image.gain_table_bytes);
  GainTable table;
  CHECK_TRUE(parse_gain_table(h.image.gain_table, h.image.gain_table_bytes, &table) == GainTableError::None);
  for (int i = 0; i < 6; ++i) DOUBLES_EQUAL(0.005, table.axis[i].ts, 1e-9);
}

TEST(HostImage, ARateBeyondTheBusLoadLimitIsRefusedWithTheNumbers) {
  FirmwareConfig c = default_image().config;
  c.ts = float(1.0 / 400);
  char load[32];
  std::snprintf(load, sizeof load, "%.1f %%", 100 * bus_load(c));
  const std::string e = image_error(HostImageOptions{"", "", 400});
  STRCMP_CONTAINS("the compiled-in configuration: [control] bus_load_limit: the computed bus load ", e.c_str());
  STRCMP_CONTAINS((std::string(load) + " at 400 Hz (").c_str(), e.c_str());
  STRCMP_CONTAINS((std::to_string(int(bits_per_cycle(c))) + " bits per cycle at 1000000 bit/s)").c_str(), e.c_str());
  STRCMP_CONTAINS("exceeds the limit 50.0 %", e.c_str());
  CHECK_TRUE(bus_load(c) > 0.5f);
  for (double bad : {0.5, 20000.0, -250.0, double(NAN)})
    STRCMP_CONTAINS("--rate: must be from 1 to 10000 Hz, not ", image_error(HostImageOptions{"", "", bad}).c_str());
}

TEST(HostImage, BrokenConfigurationFilesAreRefusedNamingFileAndKey) {
  const std::string missing = "/nonexistent-sixdof-dir/platform.toml";
  STRCMP_CONTAINS(missing.c_str(), image_error(HostImageOptions{missing, "", 0}).c_str());

  const test::ScratchFile key(test::replaced(test::default_config_text(), "heartbeat_ms = 50", "heartbeat_ms = \"x\""));
  STRCMP_EQUAL((key.path() + ": [drives] heartbeat_ms: must be an integer from 1 to 5000").c_str(),
               image_error(HostImageOptions{key.path(), "", 0}).c_str());

  const std::string text = test::default_config_text();
  const size_t at = text.find("ts = 0.004");
  const int line = 1 + int(std::count(text.begin(), text.begin() + long(at), '\n'));
  const test::ScratchFile syntax(test::replaced(text, "ts = 0.004", "ts = = 0.004"));
  STRCMP_CONTAINS((syntax.path() + ":" + std::to_string(line) + ":").c_str(),
                  image_error(HostImageOptions{syntax.path(), "", 0}).c_str());
}

TEST(HostImage, TheConfigurationsOwnBusLoadLimitIsChecked) {
  const test::ScratchFile f(
      test::replaced(test::default_config_text(), "bus_load_limit = 0.5", "bus_load_limit = 0.3"));
  const std::string e = image_error(HostImageOptions{f.path(), "", 0});
  STRCMP_CONTAINS((f.path() + ": [control] bus_load_limit: the computed bus load ").c_str(), e.c_str());
  STRCMP_CONTAINS(" at 250 Hz (", e.c_str());
  STRCMP_CONTAINS("exceeds the limit 30.0 %", e.c_str());
}

TEST(HostImage, UnreadableOrCorruptGainTablesAreRefused) {
  const std::string missing = "/nonexistent-sixdof-dir/gains.bin";
  STRCMP_EQUAL((missing + ": cannot be read").c_str(), image_error(HostImageOptions{"", missing, 0}).c_str());
  const test::ScratchFile noise(random_bytes(kGainTableBytes), ".bin");
  STRCMP_EQUAL((noise.path() + ": gain table refused: bad magic").c_str(),
               image_error(HostImageOptions{"", noise.path(), 0}).c_str());
  const test::ScratchFile short_noise(random_bytes(100), ".bin");
  STRCMP_EQUAL((short_noise.path() + ": gain table refused: bad size").c_str(),
               image_error(HostImageOptions{"", short_noise.path(), 0}).c_str());
  const AppImage compiled = default_image();
  std::string blob(reinterpret_cast<const char*>(compiled.gain_table), compiled.gain_table_bytes);
  blob[blob.size() - 1] = char(blob.back() ^ 0x40);  // one bit of the last gain
  const test::ScratchFile flipped(blob, ".bin");
  STRCMP_EQUAL((flipped.path() + ": gain table refused: CRC mismatch").c_str(),
               image_error(HostImageOptions{"", flipped.path(), 0}).c_str());
}
