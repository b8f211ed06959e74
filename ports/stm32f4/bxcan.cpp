#include "ports/stm32f4/bxcan.hpp"

namespace sixdof::stm32f4 {

using hal::CanResult;
using namespace bxcan;

namespace {

constexpr uint32_t kStandardIds = 0x7FFu;
constexpr uint32_t kExtendedIds = 0x1FFFFFFFu;

uint32_t data_word(const uint8_t* d) {
  return uint32_t(d[0]) | (uint32_t(d[1]) << 8) | (uint32_t(d[2]) << 16) | (uint32_t(d[3]) << 24);
}
void unpack_word(uint32_t w, uint8_t* d) {
  for (unsigned i = 0; i < 4; ++i) d[i] = uint8_t(w >> (8 * i));
}

unsigned ones(uint32_t v) {
  unsigned n = 0;
  for (; v != 0; v &= v - 1) ++n;
  return n;
}

// One acceptance filter on its identifier width; id has no bits outside mask. Priority ones go to FIFO 1.
struct Entry {
  uint32_t id;
  uint32_t mask;
  bool extended;
  bool priority;
};

uint32_t full_mask(const Entry& e) { return e.extended ? kExtendedIds : kStandardIds; }
bool exact(const Entry& e) { return e.mask == full_mask(e); }
// Identifiers the filter lets through.
uint64_t accepted(const Entry& e) { return uint64_t(1) << ((e.extended ? 29u : 11u) - ones(e.mask)); }
// a lets through everything b does, into the same FIFO
bool covers(const Entry& a, const Entry& b) {
  return a.extended == b.extended && a.priority == b.priority && (a.mask & ~b.mask) == 0 &&
         ((a.id ^ b.id) & a.mask) == 0;
}
Entry merged(const Entry& a, const Entry& b) {
  const uint32_t mask = a.mask & b.mask & ~(a.id ^ b.id);
  return Entry{a.id & mask, mask, a.extended, a.priority};
}

// 0 standard exact, 1 standard masked, 2 extended exact, 3 extended masked.
int kind_of(const Entry& e) { return (e.extended ? 2 : 0) + (exact(e) ? 0 : 1); }

// Filters of each kind per FIFO, and the banks they take (a bank serves one FIFO): standard exact 4 per
// bank (16-bit list), standard masked 2 (16-bit mask), extended exact 2 (32-bit list), extended masked
// 1 (32-bit mask).
struct Kinds {
  int count[2][4] = {};  // [priority][kind]
  void add(const Entry& e, int n) { count[e.priority ? 1 : 0][kind_of(e)] += n; }
  int banks() const {
    int b = 0;
    for (const int* k : count) b += (k[0] + 3) / 4 + (k[1] + 1) / 2 + (k[2] + 1) / 2 + k[3];
    return b;
  }
};

// Removes the entries that entry i covers (other than i); returns the new count.
size_t drop_covered(Entry* e, size_t n, size_t i) {
  size_t out = 0;
  for (size_t k = 0; k < n; ++k) {
    if (k != i && covers(e[i], e[k])) continue;
    e[out++] = e[k];
  }
  return out;
}

uint32_t half16(uint32_t standard_id) { return (standard_id << F16_STID_SHIFT) & 0xFFFFu; }
uint32_t word32(const Entry& e) { return e.extended ? (e.id << IR_EXID_SHIFT) | IR_IDE : e.id << IR_STID_SHIFT; }

// The bank registers for the filters e[0..n) (they fit): the priority filters' banks (FIFO 1) first, then
// the others' (FIFO 0), each in the order standard exact, standard masked, extended exact, extended
// masked; a bank's unused slots repeat its first filter.
FilterPlan bank_plan(const Entry* e, size_t n) {
  FilterPlan p;
  p.fm1r = p.fs1r = p.fa1r = 0;
  unsigned bank = 0;
  bool to_fifo1 = true;
  const auto emit = [&](bool list, bool scale32, uint32_t fr1, uint32_t fr2) {
    if (list) p.fm1r |= 1u << bank;
    if (scale32) p.fs1r |= 1u << bank;
    if (to_fifo1) p.ffa1r |= 1u << bank;
    p.fa1r |= 1u << bank;
    p.fr[bank][0] = fr1;
    p.fr[bank][1] = fr2;
    ++bank;
  };
  Entry group[4];
  unsigned in_group = 0;
  const auto flush = [&](int kind) {
    if (in_group == 0) return;
    const size_t slots = kind == 0 ? 4 : 2;
    for (size_t s = in_group; s < slots; ++s) group[s] = group[0];
    switch (kind) {
      case 0:  // 16-bit list: four identifiers
        emit(true, false, half16(group[0].id) | (half16(group[1].id) << 16),
             half16(group[2].id) | (half16(group[3].id) << 16));
        break;
      case 1: {  // 16-bit mask: [mask | id] twice; IDE and RTR must be 0 (standard data frames)
        const auto slot = [](const Entry& x) { return half16(x.id) | ((half16(x.mask) | F16_RTR | F16_IDE) << 16); };
        emit(false, false, slot(group[0]), slot(group[1]));
        break;
      }
      case 2:  // 32-bit list: two identifiers
        emit(true, true, word32(group[0]), word32(group[1]));
        break;
      default:  // 32-bit mask: IDE must be 1, RTR 0
        emit(false, true, word32(group[0]), (group[0].mask << IR_EXID_SHIFT) | IR_IDE | IR_RTR);
        break;
    }
    in_group = 0;
  };
  for (const bool priority : {true, false}) {
    to_fifo1 = priority;
    for (int kind = 0; kind < 4; ++kind) {
      const size_t slots = kind == 0 ? 4 : kind == 3 ? 1 : 2;
      for (size_t k = 0; k < n; ++k) {
        const Entry& x = e[k];
        if (x.priority != priority || kind_of(x) != kind) continue;
        group[in_group++] = x;
        if (in_group == slots) flush(kind);
      }
      flush(kind);
    }
  }
  p.banks = uint8_t(bank);
  return p;
}

}  // namespace

bool valid_frame(const hal::CanFrame& f) { return f.dlc <= 8 && f.id <= (f.extended ? kExtendedIds : kStandardIds); }

TxImage encode_frame(const hal::CanFrame& f) {
  TxImage m;
  m.tir = (f.extended ? (f.id << IR_EXID_SHIFT) | IR_IDE : f.id << IR_STID_SHIFT) | (f.rtr ? IR_RTR : 0u);
  m.tdtr = f.dlc & DTR_DLC_MASK;
  m.tdlr = data_word(f.data);
  m.tdhr = data_word(f.data + 4);
  return m;
}

hal::CanFrame decode_frame(const RxImage& r) {
  hal::CanFrame f;
  f.extended = (r.rir & IR_IDE) != 0;
  f.rtr = (r.rir & IR_RTR) != 0;
  f.id = f.extended ? (r.rir >> IR_EXID_SHIFT) & kExtendedIds : (r.rir >> IR_STID_SHIFT) & kStandardIds;
  const uint32_t dlc = r.rdtr & DTR_DLC_MASK;
  f.dlc = uint8_t(dlc > 8 ? 8 : dlc);
  if (!f.rtr) {
    uint8_t bytes[8];
    unpack_word(r.rdlr, bytes);
    unpack_word(r.rdhr, bytes + 4);
    for (unsigned i = 0; i < f.dlc; ++i) f.data[i] = bytes[i];
  }
  f.timestamp_us = r.timestamp_us;
  return f;
}

hal::CanBusState state_from_esr(uint32_t esr) {
  if (esr & ESR_BOFF) return hal::CanBusState::BusOff;
  if (esr & ESR_EPVF) return hal::CanBusState::ErrorPassive;
  if (esr & ESR_EWGF) return hal::CanBusState::ErrorWarning;
  return hal::CanBusState::ErrorActive;
}

CanResult plan_filters(const hal::CanFilter* filters, size_t count, FilterPlan* plan) {
  if (plan == nullptr || count > kMaxCanFilters || (count > 0 && filters == nullptr)) return CanResult::Invalid;
  *plan = FilterPlan{};  // accept everything
  if (count == 0) return CanResult::Ok;

  Entry e[kMaxCanFilters];
  size_t n = 0;
  for (size_t i = 0; i < count; ++i) {
    const hal::CanFilter& f = filters[i];
    Entry x{};
    if (f.id <= kStandardIds && f.mask <= kStandardIds) {
      x.extended = false;
      x.mask = f.mask;
    } else if (f.id <= kExtendedIds) {
      x.extended = true;
      x.mask = f.mask & kExtendedIds;
    } else {
      return CanResult::Invalid;
    }
    x.id = f.id & x.mask;
    x.priority = f.priority;
    bool redundant = false;
    for (size_t k = 0; k < n && !redundant; ++k) redundant = covers(e[k], x);
    if (redundant) continue;
    e[n] = x;
    n = drop_covered(e, n + 1, n);
  }

  // Merge until the filters fit: the pair whose merge leaves the fewest banks, then lets the fewest
  // extra identifiers through, then the first such pair.
  Kinds kinds;
  for (size_t k = 0; k < n; ++k) kinds.add(e[k], 1);
  uint8_t merges = 0;
  while (kinds.banks() > int(kCan1FilterBanks)) {
    size_t best_i = 0, best_j = 0;
    int best_banks = 0;
    int64_t best_extra = 0;
    bool found = false;
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = i + 1; j < n; ++j) {
        if (e[i].extended != e[j].extended || e[i].priority != e[j].priority) continue;
        const Entry m = merged(e[i], e[j]);
        Kinds after = kinds;
        after.add(e[i], -1);
        after.add(e[j], -1);
        after.add(m, 1);
        const int banks = after.banks();
        const int64_t extra = int64_t(accepted(m)) - int64_t(accepted(e[i])) - int64_t(accepted(e[j]));
        if (!found || banks < best_banks || (banks == best_banks && extra < best_extra)) {
          found = true;
          best_i = i;
          best_j = j;
          best_banks = banks;
          best_extra = extra;
        }
      }
    }
    if (!found) return CanResult::Error;  // cannot happen: one filter of each kind and FIFO fits in 8 banks
    e[best_i] = merged(e[best_i], e[best_j]);
    e[best_j] = e[n - 1];
    --n;  // best_i < best_j: the merged filter stays where it is
    n = drop_covered(e, n, best_i);
    kinds = Kinds{};
    for (size_t k = 0; k < n; ++k) kinds.add(e[k], 1);
    ++merges;
  }

  FilterPlan p = bank_plan(e, n);
  p.merges = merges;
  *plan = p;
  return CanResult::Ok;
}

template class BasicBxCan<BxCanRegisters>;

}  // namespace sixdof::stm32f4
