// load_scenario (tools/sim/scenario.hpp) on arbitrary text, read from a file like every tool reads it: ConfigError or
// another std::exception with a message is the loader's answer; a crash, a hang, a sanitizer report or another kind of
// exception is a defect. Relative paths in it reach the repository's files (fuzz_input.hpp).
#include "tests/fuzz/fuzz_input.hpp"
#include "tools/sim/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = sixdof::fuzz::input_file(data, size, "scenario.toml");
  sixdof::fuzz::load_quietly([&] { (void)sixdof::load_scenario(path); });
  return 0;
}
