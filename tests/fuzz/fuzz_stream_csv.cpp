// read_stream_csv (tools/ctl/client.hpp), the stream file of `sixdof-ctl stream`, on arbitrary text:
// std::invalid_argument (or another std::exception with a message) is its answer. What it accepts is what
// it documents: times increasing, every value finite.
#include <cmath>
#include <sstream>
#include <string>

#include "tests/fuzz/fuzz_input.hpp"
#include "tools/ctl/client.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace sixdof;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  fuzz::load_quietly([&] {
    const std::vector<StreamPoint> points = read_stream_csv(in, "fuzz.csv");
    for (size_t i = 0; i < points.size(); ++i) {
      fuzz::check(std::isfinite(points[i].t) && points[i].pose.allFinite(), "an accepted non-finite value");
      fuzz::check(i == 0 || points[i].t > points[i - 1].t, "accepted times that do not increase");
    }
  });
  return 0;
}
