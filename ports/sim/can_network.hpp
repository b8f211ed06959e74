// An in-memory classic CAN bus for the simulation: up to kMaxEndpoints nodes,
// each a sixdof::hal::CanBus. Portable (no heap, no exceptions, fixed sizes),
// deterministic from a seed. Runs on the host and in the Cortex-M4 QEMU image.
//
// Delivery: a frame sent by one endpoint reaches every other endpoint (never
// the sender) that is not bus-off and whose acceptance filters pass it. Its
// receive timestamp is the network's simulated time at sending plus the
// configured latency. With latency 0 the frame is queued at the receivers
// during send(); otherwise it is held in flight (kInFlightDepth frames, FIFO)
// and delivered by advance_to() once its time has come. The network's time
// only moves by advance_to(now_us) and never goes back. Bus arbitration and
// transmission time are not modelled: frames are delivered in send order.
//
// Receive queues: kRxQueueDepth frames per endpoint. When a queue is full the
// ARRIVING frame is discarded (like SocketCAN's full socket buffer or a locked
// bxCAN FIFO) and the endpoint's rx_overflows counter counts it (reported as
// CanBusStatus::rx_overruns); the frames already queued stay in order.
//
// Faults (from SimCanConfig, changeable at run time):
//   drop       with drop_probability a frame is lost for every receiver
//              without any error signalling (the sender counts a success).
//   corruption with corrupt_probability a frame is destroyed on the wire, like
//              a CRC/stuff error: no endpoint receives it, the sender's TEC
//              rises by 8 and every other active endpoint's REC by 1. There is
//              no automatic retransmission unless auto_retransmit is set (then
//              the sender retries at once until success or bus-off, as a real
//              controller does; each attempt occupies the bus).
//   bus-off    Endpoint::force_bus_off() puts one node bus-off on demand.
// Error counters (ISO 11898-1, simplified): TEC +8 per transmit error, −1 per
// successful transmission; REC +1 per receive error, −1 per successfully
// received frame (any frame on the bus, whatever the filters). State: bus-off
// when TEC > 255; else error-passive when TEC or REC ≥ 128; else error-warning
// when either ≥ 96; else error-active. A bus-off endpoint neither sends
// (CanResult::BusOff) nor receives; recover() starts recovery, which completes
// 128 × 11 bit times later (1.408 ms at 1 Mbit/s) in advance_to(), resetting
// both counters to 0. Counters are reported saturated to 255.
//
// Bus load: every frame put on the wire (delivered, dropped or corrupted)
// adds hal::can_frame_bits(): the classic CAN frame with worst-case bit
// stuffing and the interframe space; error frames are not counted.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hal/can_bus.hpp"
#include "platform/random.hpp"

namespace sixdof::sim {

constexpr size_t kMaxEndpoints = 16;   ///< nodes on one network
constexpr size_t kRxQueueDepth = 64;   ///< receive queue per endpoint, frames
constexpr size_t kMaxCanFilters = 64;  ///< acceptance filters per endpoint (the App asks for 38, a drive bank 30)
constexpr size_t kInFlightDepth = 64;  ///< frames waiting for their latency to pass

struct SimCanConfig {
  uint32_t bitrate = 1000000;        ///< bit/s; sets the bus-off recovery time
  uint32_t latency_us = 0;           ///< from send() to the receive timestamp
  double drop_probability = 0.0;     ///< per frame, [0, 1]
  double corrupt_probability = 0.0;  ///< per frame (per attempt with auto_retransmit), [0, 1]
  bool auto_retransmit = false;      ///< retry corrupted frames at once (real controllers do)
  uint64_t seed = 1;                 ///< fault-injection RNG
};

/// Network-wide counters since construction.
struct SimCanStats {
  uint64_t frames_sent = 0;       ///< accepted by send() (each attempt counted once)
  uint64_t frames_dropped = 0;    ///< lost by drop_probability
  uint64_t frames_corrupted = 0;  ///< destroyed by corrupt_probability (each attempt)
  uint64_t deliveries = 0;        ///< frame copies queued at receivers
  uint64_t rx_overflows = 0;      ///< copies discarded at full receive queues (all endpoints)
  uint64_t bits = 0;              ///< total bits on the wire
};

class SimCanNetwork;

class SimCanEndpoint final : public hal::CanBus {
 public:
  struct Stats {
    uint64_t tx_frames = 0;     ///< transmitted without a wire error (dropped ones included)
    uint64_t tx_errors = 0;     ///< corrupted transmissions
    uint64_t rx_frames = 0;     ///< queued here
    uint64_t rx_overflows = 0;  ///< discarded because the queue was full
  };

  hal::CanResult send(const hal::CanFrame& frame) override;
  hal::CanResult receive(hal::CanFrame* frame) override;
  hal::CanBusStatus status() const override;
  hal::CanResult set_filters(const hal::CanFilter* filters, size_t count) override;
  hal::CanResult recover() override;

  /// The oldest queued frame without taking it; false when empty.
  bool peek(hal::CanFrame* frame) const;
  size_t pending() const { return count_; }
  /// Bus-off now (TEC = 256); cancels a recovery in progress.
  void force_bus_off();
  bool recovering() const { return recovering_; }
  const Stats& stats() const { return stats_; }
  size_t index() const { return index_; }

 private:
  friend class SimCanNetwork;
  bool accepts(const hal::CanFrame& frame) const;
  void enqueue(const hal::CanFrame& frame, uint64_t timestamp_us);
  void rx_success();
  void rx_error();

  SimCanNetwork* net_ = nullptr;
  size_t index_ = 0;
  hal::CanFrame queue_[kRxQueueDepth] = {};
  size_t head_ = 0, count_ = 0;
  hal::CanFilter filters_[kMaxCanFilters] = {};
  size_t filter_count_ = 0;
  uint16_t tec_ = 0, rec_ = 0;
  bool bus_off_ = false;
  bool recovering_ = false;
  uint64_t recovered_at_us_ = 0;
  Stats stats_{};
};

class SimCanNetwork {
 public:
  explicit SimCanNetwork(const SimCanConfig& config = SimCanConfig{});
  SimCanNetwork(const SimCanNetwork&) = delete;  // endpoints point back at their network
  SimCanNetwork& operator=(const SimCanNetwork&) = delete;
  ~SimCanNetwork() = default;

  /// The next free endpoint (filters: accept all), or nullptr when all kMaxEndpoints are taken.
  SimCanEndpoint* attach();
  SimCanEndpoint& endpoint(size_t i) { return endpoints_[i]; }
  size_t endpoint_count() const { return used_; }

  /// Moves simulated time forward (earlier times are ignored), delivers the
  /// frames whose latency has passed and completes due bus-off recoveries.
  void advance_to(uint64_t now_us);
  uint64_t now_us() const { return now_us_; }

  void set_latency_us(uint32_t latency_us) { config_.latency_us = latency_us; }
  void set_drop_probability(double p) { config_.drop_probability = p; }
  void set_corrupt_probability(double p) { config_.corrupt_probability = p; }
  void set_auto_retransmit(bool on) { config_.auto_retransmit = on; }
  const SimCanConfig& config() const { return config_; }

  const SimCanStats& stats() const { return stats_; }
  /// Bits on the wire since the previous call (or construction); restarts the interval.
  uint64_t take_interval_bits();
  /// Bus load of `bits` over `interval_us` at the configured bitrate, 0..1+.
  double load(uint64_t bits, uint64_t interval_us) const;
  /// Time a bus-off recovery takes: 128 × 11 bit times, rounded up to whole µs.
  uint64_t recovery_time_us() const;
  size_t in_flight() const { return flight_count_; }

 private:
  friend class SimCanEndpoint;
  struct InFlight {
    hal::CanFrame frame;
    uint64_t due_us = 0;
    uint8_t from = 0;
  };
  hal::CanResult transmit(SimCanEndpoint& from, const hal::CanFrame& frame);
  void deliver(const hal::CanFrame& frame, size_t from, uint64_t timestamp_us);

  SimCanConfig config_;
  Rng rng_;
  SimCanEndpoint endpoints_[kMaxEndpoints];
  size_t used_ = 0;
  InFlight flight_[kInFlightDepth] = {};
  size_t flight_head_ = 0, flight_count_ = 0;
  uint64_t now_us_ = 0;
  uint64_t interval_bits_ = 0;
  SimCanStats stats_{};
};

}  // namespace sixdof::sim
