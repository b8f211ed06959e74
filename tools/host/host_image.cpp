#include "tools/host/host_image.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>

#include "firmware/default_image.hpp"
#include "tools/common/readable.hpp"
#include "tools/configgen/firmware_config_io.hpp"
#include "tools/gaingen/gain_table_io.hpp"

namespace sixdof {

namespace {

std::string percent(double fraction) {
  char s[32];
  std::snprintf(s, sizeof s, "%.1f %%", 100 * fraction);
  return s;
}

std::vector<uint8_t> read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw ImageError(path + ": cannot be read");
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) throw ImageError(path + ": read error");
  return bytes;
}

}  // namespace

void build_host_image(const HostImageOptions& o, HostImage* out) {
  const AppImage compiled = default_image();
  AppImage& image = out->image;
  image = compiled;
  const std::string config_name = o.config_path.empty() ? "the compiled-in configuration" : o.config_path;
  if (!o.config_path.empty()) {
    PlatformConfig p;
    try {
      p = load_platform_config(o.config_path);
    } catch (const std::exception& e) {
      throw ImageError(e.what());
    }
    image.config = firmware_config(p);
    out->mpr = fit_mpr(p, p.mpr);
    image.mpr = out->mpr.table();
    out->notes.push_back("MPR seed fitted for " + o.config_path + " (degree " + std::to_string(p.mpr.degree) + ", " +
                         std::to_string(p.mpr.samples) + " poses)");
  }
  if (o.rate_hz != 0) {
    if (!std::isfinite(o.rate_hz) || o.rate_hz < 1 || o.rate_hz > 10000)
      throw ImageError("--rate: must be from 1 to 10000 Hz, not " + readable(o.rate_hz));
    image.config.ts = float(1.0 / o.rate_hz);
  }
  const FirmwareConfigError e = validate(image.config);
  if (e == FirmwareConfigError::BusOverload) {
    char rate[32];
    std::snprintf(rate, sizeof rate, "%.0f Hz", 1.0 / double(image.config.ts));
    throw ImageError(config_name + ": [control] bus_load_limit: the computed bus load " +
                     percent(bus_load(image.config)) + " at " + rate + " (" +
                     std::to_string(int(bits_per_cycle(image.config))) + " bits per cycle at " +
                     std::to_string(image.config.bitrate) + " bit/s) exceeds the limit " +
                     percent(image.config.bus_load_limit));
  }
  if (e != FirmwareConfigError::None) throw ImageError(config_name + ": refused by the firmware: " + to_string(e));

  if (!o.gains_path.empty()) {
    out->gain_table = read_file(o.gains_path);
  } else {
    out->gain_table.assign(compiled.gain_table, compiled.gain_table + compiled.gain_table_bytes);
  }
  const std::string gains_name = o.gains_path.empty() ? "the compiled-in gain table" : o.gains_path;
  GainTable table;
  int axis = -1;
  const GainTableError g = parse_gain_table(out->gain_table.data(), out->gain_table.size(), &table, &axis);
  if (g != GainTableError::None)
    throw ImageError(gains_name + ": gain table refused: " + (axis >= 0 ? std::string(gain_axis_name(axis)) + ": " : "") +
                     to_string(g));
  if (std::fabs(table.axis[0].ts - image.config.ts) > 1e-5f * image.config.ts) {
    try {
      out->gain_table = serialize(remake_gain_table(table, image.config.ts));
    } catch (const std::exception& x) {
      throw ImageError(gains_name + ": its weights give no gain rows at ts = " + std::to_string(image.config.ts) +
                       " s: " + x.what());
    }
    // The recomputed rows as the firmware will check them: refused here with the axis, not at boot.
    GainTable remade;
    const GainTableError r = parse_gain_table(out->gain_table.data(), out->gain_table.size(), &remade, &axis);
    if (r != GainTableError::None)
      throw ImageError(gains_name + ": its rows recomputed for ts = " + std::to_string(image.config.ts) +
                       " s are refused: " + (axis >= 0 ? std::string(gain_axis_name(axis)) + ": " : "") + to_string(r));
    std::ostringstream note;
    note << "gain rows recomputed for ts = " << image.config.ts << " s from the weights and horizons of "
         << gains_name << " (computed for ts = " << table.axis[0].ts << " s)";
    out->notes.push_back(note.str());
  }
  image.gain_table = out->gain_table.data();
  image.gain_table_bytes = out->gain_table.size();
}

}  // namespace sixdof
