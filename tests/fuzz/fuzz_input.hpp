// What the fuzz targets share: a reader that takes the fuzzer's bytes as a sequence of small fields (zeros
// once they run out), a check that aborts with a message (libFuzzer reports the abort with the input), and
// the TOML loaders' harness (an input file in a scratch folder that sees the repository's files).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

namespace sixdof::fuzz {

/// Aborts (so that libFuzzer, or the replay, reports the input) when `ok` is false.
inline void check(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "fuzz invariant violated: %s\n", what);
  std::abort();
}

class FuzzInput {
 public:
  FuzzInput(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  bool empty() const { return pos_ >= size_; }
  uint8_t u8() { return pos_ < size_ ? data_[pos_++] : 0; }
  uint16_t u16() { return uint16_t(u8() | u8() << 8); }
  void bytes(uint8_t* out, size_t n) {
    for (size_t i = 0; i < n; ++i) out[i] = u8();
  }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

/// The path of a file holding `data`, named `name`, two folders below a scratch folder whose `firmware`,
/// `ports` and `tools` link to the repository's: a path such as "../../firmware/config/default.toml" in it
/// reaches the real file, as from the repository's tools/scenarios/ or firmware/config/. Rewritten per input.
std::string input_file(const uint8_t* data, size_t size, const char* name);

/// Runs a loader on the input file: its documented errors (std::exception with a message) are fine;
/// an exception of another kind, or one without a message, aborts.
template <class Load>
void load_quietly(Load load) {
  try {
    load();
  } catch (const std::exception& e) {
    check(e.what() != nullptr && e.what()[0] != '\0', "a loader error without a message");
  } catch (...) {
    check(false, "a loader threw something that is not a std::exception");
  }
}

}  // namespace sixdof::fuzz
