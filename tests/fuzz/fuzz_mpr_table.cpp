// parse_mpr_json (tools/common/mpr_fit.hpp), the reader of `sixdof-kin fk --mpr`, on arbitrary text:
// ConfigError (or another std::exception with a message) is its answer. A table it accepts must be usable
// as the FK seed: as many coefficients as its degree has terms, and the seed loads and evaluates.
#include <string>

#include "platform/mpr_seed.hpp"
#include "tests/fuzz/fuzz_input.hpp"
#include "tools/common/mpr_fit.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace sixdof;
  const std::string text(reinterpret_cast<const char*>(data), size);
  fuzz::load_quietly([&] {
    const MprFit fit = parse_mpr_json(text, "fuzz.json");
    fuzz::check(fit.degree >= 0 && fit.degree <= kMprMaxDegree, "an accepted degree beyond the seed's capacity");
    fuzz::check(fit.coefficients.size() == size_t(6 * mpr_term_count(fit.degree)),
                "an accepted table with a coefficient count that is not its degree's");
    MprSeed<double> seed;
    fuzz::check(seed.load(fit.table()), "an accepted table the seed does not load");
    Vector6<double> lengths;
    for (int i = 0; i < 6; ++i) lengths(i) = fit.centre[size_t(i)];
    (void)seed(lengths);
  });
  return 0;
}
