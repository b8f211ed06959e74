#include "ports/sim/can_network.hpp"

namespace sixdof::sim {

using hal::CanBusState;
using hal::CanBusStatus;
using hal::CanFilter;
using hal::CanFrame;
using hal::CanResult;

namespace {

constexpr uint16_t kBusOffTec = 256;
constexpr uint16_t kCounterMax = 255;

bool valid(const CanFrame& f) {
  if (f.dlc > 8) return false;
  return f.extended ? f.id <= 0x1FFFFFFFu : f.id <= 0x7FFu;
}

uint8_t saturate(uint16_t v) { return v > kCounterMax ? uint8_t(kCounterMax) : uint8_t(v); }

}  // namespace

// ---------------------------------------------------------------- endpoint

CanResult SimCanEndpoint::send(const CanFrame& frame) {
  if (!valid(frame)) return CanResult::Invalid;
  if (bus_off_) return CanResult::BusOff;
  return net_->transmit(*this, frame);
}

CanResult SimCanEndpoint::receive(CanFrame* frame) {
  if (frame == nullptr) return CanResult::Invalid;
  if (count_ == 0) return CanResult::Empty;
  *frame = queue_[head_];
  head_ = (head_ + 1) % kRxQueueDepth;
  --count_;
  return CanResult::Ok;
}

bool SimCanEndpoint::peek(CanFrame* frame) const {
  if (count_ == 0) return false;
  *frame = queue_[head_];
  return true;
}

CanBusStatus SimCanEndpoint::status() const {
  CanBusStatus s;
  s.state = bus_off_                     ? CanBusState::BusOff
            : tec_ >= 128 || rec_ >= 128 ? CanBusState::ErrorPassive
            : tec_ >= 96 || rec_ >= 96   ? CanBusState::ErrorWarning
                                         : CanBusState::ErrorActive;
  s.tx_errors = saturate(tec_);
  s.rx_errors = saturate(rec_);
  s.rx_overruns = uint32_t(stats_.rx_overflows);
  return s;
}

CanResult SimCanEndpoint::set_filters(const CanFilter* filters, size_t count) {
  if (count > kMaxCanFilters || (count > 0 && filters == nullptr)) return CanResult::Invalid;
  for (size_t i = 0; i < count; ++i) filters_[i] = filters[i];
  filter_count_ = count;
  return CanResult::Ok;
}

CanResult SimCanEndpoint::recover() {
  if (!bus_off_ || recovering_) return CanResult::Ok;
  recovering_ = true;
  recovered_at_us_ = net_->now_us() + net_->recovery_time_us();
  return CanResult::Ok;
}

void SimCanEndpoint::force_bus_off() {
  tec_ = kBusOffTec;
  bus_off_ = true;
  recovering_ = false;
}

bool SimCanEndpoint::accepts(const CanFrame& frame) const {
  if (filter_count_ == 0) return true;
  for (size_t i = 0; i < filter_count_; ++i) {
    if ((frame.id & filters_[i].mask) == (filters_[i].id & filters_[i].mask)) return true;
  }
  return false;
}

void SimCanEndpoint::enqueue(const CanFrame& frame, uint64_t timestamp_us) {
  if (count_ == kRxQueueDepth) {
    ++stats_.rx_overflows;
    ++net_->stats_.rx_overflows;
    return;
  }
  CanFrame& slot = queue_[(head_ + count_) % kRxQueueDepth];
  slot = frame;
  slot.timestamp_us = timestamp_us;
  ++count_;
  ++stats_.rx_frames;
  ++net_->stats_.deliveries;
}

void SimCanEndpoint::rx_success() {
  if (rec_ > 0) --rec_;
}

void SimCanEndpoint::rx_error() {
  if (rec_ < kCounterMax) ++rec_;
}

// ----------------------------------------------------------------- network

SimCanNetwork::SimCanNetwork(const SimCanConfig& config) : config_(config), rng_(config.seed) {
  for (size_t i = 0; i < kMaxEndpoints; ++i) {
    endpoints_[i].net_ = this;
    endpoints_[i].index_ = i;
  }
}

SimCanEndpoint* SimCanNetwork::attach() {
  if (used_ == kMaxEndpoints) return nullptr;
  return &endpoints_[used_++];
}

uint64_t SimCanNetwork::recovery_time_us() const {
  const uint64_t bits = uint64_t{128} * 11u;
  const uint64_t rate = config_.bitrate == 0 ? 1u : config_.bitrate;
  return (bits * 1000000u + rate - 1u) / rate;
}

uint64_t SimCanNetwork::take_interval_bits() {
  const uint64_t b = interval_bits_;
  interval_bits_ = 0;
  return b;
}

double SimCanNetwork::load(uint64_t bits, uint64_t interval_us) const {
  if (interval_us == 0) return 0.0;
  return double(bits) / (double(config_.bitrate) * double(interval_us) * 1e-6);
}

CanResult SimCanNetwork::transmit(SimCanEndpoint& from, const CanFrame& frame) {
  if (config_.latency_us > 0 && flight_count_ == kInFlightDepth) return CanResult::Full;
  const uint32_t bits = hal::can_frame_bits(frame);
  for (;;) {
    ++stats_.frames_sent;
    stats_.bits += bits;
    interval_bits_ += bits;
    const bool corrupted = config_.corrupt_probability > 0.0 && rng_.uniform() < config_.corrupt_probability;
    if (!corrupted) break;
    ++stats_.frames_corrupted;
    ++from.stats_.tx_errors;
    from.tec_ = uint16_t(from.tec_ + 8);
    for (size_t i = 0; i < used_; ++i) {
      if (i != from.index_ && !endpoints_[i].bus_off_) endpoints_[i].rx_error();
    }
    if (from.tec_ > kCounterMax) {
      from.tec_ = kBusOffTec;
      from.bus_off_ = true;
      from.recovering_ = false;
      return CanResult::Ok;  // accepted; the node went bus-off while sending it
    }
    if (!config_.auto_retransmit) return CanResult::Ok;  // one-shot: the frame is lost
  }
  if (from.tec_ > 0) --from.tec_;
  ++from.stats_.tx_frames;
  for (size_t i = 0; i < used_; ++i) {
    if (i != from.index_ && !endpoints_[i].bus_off_) endpoints_[i].rx_success();
  }
  if (config_.drop_probability > 0.0 && rng_.uniform() < config_.drop_probability) {
    ++stats_.frames_dropped;
    return CanResult::Ok;
  }
  const uint64_t due = now_us_ + config_.latency_us;
  if (config_.latency_us == 0) {
    deliver(frame, from.index_, due);
  } else {
    InFlight& f = flight_[(flight_head_ + flight_count_) % kInFlightDepth];
    f.frame = frame;
    f.due_us = due;
    f.from = uint8_t(from.index_);
    ++flight_count_;
  }
  return CanResult::Ok;
}

void SimCanNetwork::deliver(const CanFrame& frame, size_t from, uint64_t timestamp_us) {
  for (size_t i = 0; i < used_; ++i) {
    SimCanEndpoint& e = endpoints_[i];
    if (i == from || e.bus_off_ || !e.accepts(frame)) continue;
    e.enqueue(frame, timestamp_us);
  }
}

void SimCanNetwork::advance_to(uint64_t now_us) {
  if (now_us > now_us_) now_us_ = now_us;
  while (flight_count_ > 0 && flight_[flight_head_].due_us <= now_us_) {
    const InFlight& f = flight_[flight_head_];
    deliver(f.frame, f.from, f.due_us);
    flight_head_ = (flight_head_ + 1) % kInFlightDepth;
    --flight_count_;
  }
  for (size_t i = 0; i < used_; ++i) {
    SimCanEndpoint& e = endpoints_[i];
    if (e.recovering_ && now_us_ >= e.recovered_at_us_) {
      e.recovering_ = false;
      e.bus_off_ = false;
      e.tec_ = 0;
      e.rec_ = 0;
    }
  }
}

}  // namespace sixdof::sim
