// Writes the seed corpora of the CAN targets (protocol, drive_master, sdo_server) from a real bring-up:
// the App with its image on the simulated platform (ports/sim/sim_board.hpp), brought up, armed, moved,
// streamed and stopped; what its bus carried becomes records in each target's format (see the targets).
//   build/host/tests/fuzz/fuzz_make_seeds tests/fuzz/corpus
#include <cstdio>
#include <string>
#include <vector>

#include "firmware/canopen.hpp"
#include "firmware/default_image.hpp"
#include "ports/sim/sim_board.hpp"

namespace {

using namespace sixdof;
using Bytes = std::vector<uint8_t>;
constexpr size_t kSeedBytes = 16000;  ///< run_fuzzers.sh's -max_len is 16384

struct Recorder final : sim::SimBoard::Listener {
  struct Heard {
    hal::CanFrame frame;
    uint64_t period;
  };
  std::vector<Heard> heard;
  uint64_t period = 0;
  void on_frame(const hal::CanFrame& f) override { heard.push_back({f, period}); }
};

void write(const std::string& path, const Bytes& b) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) {
    std::perror(path.c_str());
    return;
  }
  std::fwrite(b.data(), 1, b.size(), f);
  std::fclose(f);
}

/// A protocol record: [choice, dlc, 8 bytes, periods].
void protocol_record(Bytes& out, uint8_t choice, const hal::CanFrame& f, uint8_t periods) {
  out.push_back(choice);
  out.push_back(f.dlc);
  out.insert(out.end(), f.data, f.data + 8);
  out.push_back(periods);
}

template <class M>
hal::CanFrame frame_of(const M& m) {
  hal::CanFrame f;
  protocol::encode(m, &f);
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_FOLDER\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  static sim::SimBoard board(default_image());
  Recorder rec;
  board.set_listener(&rec);
  board.launch(board.geometry().home);
  const FirmwareConfig& c = board.image().config;
  const Vector6<double> home = board.geometry().home;
  auto run = [&](int periods) {
    for (int i = 0; i < periods; ++i, ++rec.period) board.cycle();
  };
  run(700);  // bring-up and homing: Idle
  const size_t bring_up_frames = rec.heard.size();
  board.supervisor().send(board.supervisor().mode_frame(protocol::ModeCommandCode::Arm));
  run(10);
  board.supervisor().send(protocol::MoveTargetPosition{float(home(0)), float(home(1)), float(home(2) + 0.01), 1});
  board.supervisor().send(protocol::MoveTargetOrientation{float(home(3)), float(home(4)), float(home(5)), 1});
  board.supervisor().send(board.supervisor().execute_frame(1, 0.5f));
  run(150);
  std::printf("state after the seed's move: %s\n", to_string(board.app().supervisor().state()));

  // protocol: commands from the supervising computer, from Idle.
  const uint8_t kMode = 4, kMovePosition = 5, kMoveOrientation = 6, kExecute = 7, kStreamPosition = 1,
                kStreamOrientation = 2, kEStop = 0;
  {
    Bytes b;
    protocol_record(b, kMode, board.supervisor().mode_frame(protocol::ModeCommandCode::Arm), 10);
    protocol_record(
        b, kMovePosition,
        frame_of(protocol::MoveTargetPosition{float(home(0) + 0.01), float(home(1)), float(home(2) + 0.01), 7}), 1);
    protocol_record(b, kMoveOrientation, frame_of(protocol::MoveTargetOrientation{0.02f, 0.0f, float(home(5)), 7}), 1);
    protocol_record(b, kExecute, board.supervisor().execute_frame(7, 1.0f), 63);
    protocol_record(b, kMode, board.supervisor().mode_frame(protocol::ModeCommandCode::Stop), 63);
    write(dir + "/protocol/arm_move_stop", b);
  }
  {
    Bytes b;
    protocol_record(b, kMode, board.supervisor().mode_frame(protocol::ModeCommandCode::Arm), 10);
    for (uint8_t k = 0; k < 20; ++k) {
      const float z = float(home(2)) + 0.0005f * k;
      protocol_record(b, kStreamPosition,
                      frame_of(protocol::StreamSetpointPosition{float(home(0)), float(home(1)), z, k}), 0);
      protocol_record(b, kStreamOrientation, frame_of(protocol::StreamSetpointOrientation{0, 0, float(home(5)), k}), 1);
    }
    protocol_record(b, kMode, board.supervisor().mode_frame(protocol::ModeCommandCode::Disarm), 20);
    write(dir + "/protocol/arm_stream_disarm", b);
  }
  {
    Bytes b;
    protocol_record(b, kMode, board.supervisor().mode_frame(protocol::ModeCommandCode::Arm), 10);
    protocol_record(b, kEStop, frame_of(protocol::EStop{protocol::EStopReason::OperatorButton, 1}), 20);
    protocol_record(b, kMode, board.supervisor().mode_frame(protocol::ModeCommandCode::ResetFault), 63);
    protocol_record(b, kMode, board.supervisor().mode_frame(protocol::ModeCommandCode::SelectPi), 5);
    write(dir + "/protocol/estop_reset", b);
  }

  // drive_master: the drives' frames of the bring-up (and of the move), [kind, drive, dlc, 8 bytes, steps].
  // sdo_server: the master's frames to its third drive, [kind, dlc, 8 bytes, ms].
  Bytes master, drive;
  const uint8_t node = uint8_t(c.node_id[2]);
  uint64_t last_master = 0, last_drive = 0;
  for (size_t i = 0; i < rec.heard.size(); ++i) {
    const hal::CanFrame& f = rec.heard[i].frame;
    const uint64_t period = rec.heard[i].period;
    const uint32_t base = f.id & 0x780, n = f.id & 0x7F;
    int kind = -1;
    if (base == canopen::kSdoTxBase) kind = 0;
    if (base == canopen::kTpdo1Base) kind = 1;
    if (base == canopen::kTpdo2Base) kind = 2;
    if (base == canopen::kEmcyBase && n != 0) kind = 3;
    if (base == canopen::kHeartbeatBase && n != 0x7F) kind = 4;
    if (kind >= 0 && n >= uint32_t(c.node_id[0]) && n < uint32_t(c.node_id[0]) + 6 && master.size() < kSeedBytes) {
      if (!master.empty()) master.back() = uint8_t(period - last_master > 15 ? 15 : period - last_master);
      last_master = period;
      master.push_back(uint8_t(kind));
      master.push_back(uint8_t(n - uint32_t(c.node_id[0])));
      master.push_back(f.dlc);
      master.insert(master.end(), f.data, f.data + 8);
      master.push_back(0);
    }
    int to_drive = -1;
    if (f.id == canopen::kNmt) to_drive = 0;
    if (f.id == canopen::kSync) to_drive = 1;
    if (f.id == canopen::kSdoRxBase + node) to_drive = 2;
    if (f.id == canopen::kRpdo1Base + node) to_drive = 3;
    if (f.id == 0x300u + node) to_drive = 4;
    if (f.id == canopen::kHeartbeatBase + 0x7F) to_drive = 5;
    if (to_drive >= 0 && drive.size() < kSeedBytes) {
      const uint64_t ms = (period - last_drive) * board.period_us() / 1000;
      drive.push_back(uint8_t(to_drive));
      drive.push_back(f.dlc);
      drive.insert(drive.end(), f.data, f.data + 8);
      drive.push_back(uint8_t(ms > 255 ? 255 : ms));
      last_drive = period;
    }
    if (i + 1 == bring_up_frames) {  // the next seed: the arm and the move, from Idle
      write(dir + "/drive_master/bring_up", master);
      write(dir + "/sdo_server/bring_up", drive);
      master.clear();
      drive.clear();
    }
  }
  // (no drive_master seed of the move alone: without the bring-up before it the master stays in WaitBoot)
  write(dir + "/sdo_server/arm_and_move", drive);
  std::printf("%zu frames heard; drive_master %zu bytes, sdo_server %zu bytes\n", rec.heard.size(), master.size(),
              drive.size());
  return 0;
}
