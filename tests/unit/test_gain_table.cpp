// The gain-table format as the firmware reads it: the CRC, and every corruption refused with its
// code. (Writing tables on the host and reading them back: test_gain_table_io.cpp.)
#include <cmath>
#include <cstring>
#include <iterator>
#include <vector>

#include "firmware/generated/gain_table.hpp"
#include "platform/gain_table.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;

namespace {

/// Writes a little-endian value at an offset and fixes the CRC, so that a test
/// reaches the check after the CRC.
template <class T>
void poke(std::vector<uint8_t>& b, size_t at, T v, bool fix_crc) {
  std::memcpy(b.data() + at, &v, sizeof v);  // the host is little-endian (x86-64, Cortex-M)
  if (fix_crc) {
    std::memset(b.data() + 20, 0, 4);
    const uint32_t crc = crc32(b.data(), b.size());
    std::memcpy(b.data() + 20, &crc, 4);
  }
}

GainTableError parse(const std::vector<uint8_t>& b) {
  GainTable t;
  return parse_gain_table(b.data(), b.size(), &t);
}

}  // namespace

TEST_GROUP(GainTable){};

TEST(GainTable, Crc32CheckValue) {
  const char* text = "123456789";
  CHECK_EQUAL(0xCBF43926u, crc32(reinterpret_cast<const uint8_t*>(text), 9));
}

TEST(GainTable, EveryCorruptionHasItsCode) {
  // The table the firmware compiles in; every corruption below is refused whatever its gains.
  const std::vector<uint8_t> good(std::begin(generated::kGainTableBlob), std::end(generated::kGainTableBlob));
  CHECK_TRUE(parse(good) == GainTableError::None);
  std::vector<uint8_t> b = good;
  b.pop_back();
  CHECK_TRUE(parse(b) == GainTableError::BadSize);
  CHECK_TRUE(parse_gain_table(nullptr, 0, nullptr) == GainTableError::BadSize);

  b = good;
  poke<uint32_t>(b, 0, 0x12345678u, false);
  CHECK_TRUE(parse(b) == GainTableError::BadMagic);

  b = good;
  poke<uint16_t>(b, 4, 3, false);
  CHECK_TRUE(parse(b) == GainTableError::BadVersion);
  // A table of version 1 (no law, no offset-free rows) is refused with a reason that says so, even with a
  // CRC that fits: its bytes would be misread as version 2's.
  b = good;
  poke<uint16_t>(b, 4, 1, true);
  CHECK_TRUE(parse(b) == GainTableError::OldVersion);
  STRCMP_CONTAINS("format version 1", to_string(GainTableError::OldVersion));
  STRCMP_CONTAINS("regenerate", to_string(GainTableError::OldVersion));

  b = good;
  poke<uint16_t>(b, 6, 5, false);  // axis count
  CHECK_TRUE(parse(b) == GainTableError::BadLayout);
  b = good;
  poke<uint16_t>(b, 12, 16, false);  // the generator's horizon capacity
  CHECK_TRUE(parse(b) == GainTableError::BadLayout);

  b = good;
  poke<uint32_t>(b, 16, 100, false);  // payload size
  CHECK_TRUE(parse(b) == GainTableError::BadSize);

  b = good;
  b[kGainHeaderBytes + 50] ^= 0x01;  // one flipped bit in a gain
  CHECK_TRUE(parse(b) == GainTableError::BadCrc);
  b = good;
  b[20] ^= 0x80;  // in the CRC itself
  CHECK_TRUE(parse(b) == GainTableError::BadCrc);

  b = good;
  poke<uint16_t>(b, kGainHeaderBytes + 2 * kGainAxisBytes, 0, true);  // axis 2: N = 0
  CHECK_TRUE(parse(b) == GainTableError::HorizonOutOfRange);
  b = good;
  poke<uint16_t>(b, kGainHeaderBytes, uint16_t(kMpcMaxHorizon + 1), true);
  CHECK_TRUE(parse(b) == GainTableError::HorizonOutOfRange);

  b = good;
  poke<float>(b, kGainHeaderBytes + 5 * kGainAxisBytes + 56 + 4 * 3, NAN, true);  // yaw Kr[3]
  CHECK_TRUE(parse(b) == GainTableError::NonFiniteGain);
  b = good;
  poke<float>(b, kGainHeaderBytes + 40, INFINITY, true);  // x Kx[0]
  CHECK_TRUE(parse(b) == GainTableError::NonFiniteGain);
  b = good;
  poke<float>(b, kGainHeaderBytes + 52, NAN, true);  // x Ki
  CHECK_TRUE(parse(b) == GainTableError::NonFiniteGain);

  // The law: known, and a paper row carries none of the offset-free law's weight, lag or gains.
  CHECK_TRUE(good[kGainHeaderBytes + 2] == uint8_t(MpcLaw::OffsetFree));
  b = good;
  poke<uint8_t>(b, kGainHeaderBytes + 2, 2, true);
  CHECK_TRUE(parse(b) == GainTableError::BadLaw);
  b = good;
  poke<uint8_t>(b, kGainHeaderBytes + 2, uint8_t(MpcLaw::Paper), true);  // offset-free rows read as the paper's
  CHECK_TRUE(parse(b) == GainTableError::BadLaw);
  b = good;
  poke<float>(b, kGainHeaderBytes + 28, 0.0f, true);  // x I = 0 under the offset-free law
  CHECK_TRUE(parse(b) == GainTableError::BadLaw);
  b = good;
  poke<float>(b, kGainHeaderBytes + 32, -0.01f, true);  // x tau < 0
  CHECK_TRUE(parse(b) == GainTableError::BadLaw);

  // Reserved fields and the gains past 2(N+1) are 0.
  b = good;
  poke<uint16_t>(b, 14, 1, true);
  CHECK_TRUE(parse(b) == GainTableError::BadReserved);
  b = good;
  poke<uint8_t>(b, kGainHeaderBytes + 3, 1, true);
  CHECK_TRUE(parse(b) == GainTableError::BadReserved);
  b = good;
  const int n = good[kGainHeaderBytes] | good[kGainHeaderBytes + 1] << 8;
  poke<float>(b, kGainHeaderBytes + 56 + 4 * size_t(2 * (n + 1)), 1.0f, true);  // x Kr[2(N+1)]
  CHECK_TRUE(parse(b) == GainTableError::BadReserved);
  b = good;
  poke<float>(b, kGainHeaderBytes + 4, 0.0f, true);  // x ts
  CHECK_TRUE(parse(b) == GainTableError::NonFiniteGain);

  // A refused table leaves the destination untouched.
  GainTable t;
  t.generator_version = 77;
  parse_gain_table(b.data(), b.size(), &t);
  CHECK_EQUAL(77u, t.generator_version);
  STRCMP_EQUAL("CRC mismatch", to_string(GainTableError::BadCrc));
}
