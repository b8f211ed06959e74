// parse_gain_table (platform/gain_table.hpp) on arbitrary bytes, as the firmware reads its table at boot;
// and once more with the CRC field made right, so that the checks behind the CRC are reached too. A
// table it accepts must also serve the firmware: one MPC step per axis on a state and a reference window
// inside the workspace gives a finite acceleration.
#include <cmath>
#include <cstring>
#include <vector>

#include "platform/gain_table.hpp"
#include "platform/little_endian.hpp"
#include "tests/fuzz/fuzz_input.hpp"

namespace {

using namespace sixdof;

void parse_and_use(const uint8_t* data, size_t size) {
  GainTable table;
  int axis = -2;
  const GainTableError e = parse_gain_table(data, size, &table, &axis);
  fuzz::check(axis >= -1 && axis < 6, "parse_gain_table: the axis it names is out of range");
  if (e != GainTableError::None) return;
  fuzz::check(axis == -1, "parse_gain_table: an accepted table names an axis");
  float window[kMpcMaxReference];
  for (const AxisGains& a : table.axis) {
    fuzz::check(a.row.horizon >= 1 && a.row.horizon <= kMpcMaxHorizon, "an accepted horizon out of range");
    for (int i = 0; i < kMpcMaxReference; ++i) window[i] = (i % 2 == 0) ? 0.2f : -0.5f;  // 0.2 m or rad, −0.5 /s
    const float u = mpc_acceleration(a.row, 0.1f, 0.3f, window, 0.25f, 0.01f);
    fuzz::check(std::isfinite(u), "an accepted gain table gives a non-finite acceleration");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  parse_and_use(data, size);
  if (size < kGainHeaderBytes) return 0;
  std::vector<uint8_t> fixed(data, data + size);  // the same bytes with their CRC
  put_u32(fixed.data() + 20, 0);
  put_u32(fixed.data() + 20, crc32(fixed.data(), fixed.size()));
  parse_and_use(fixed.data(), fixed.size());
  return 0;
}
