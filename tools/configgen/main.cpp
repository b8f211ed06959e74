// sixdof-configgen: compiles a platform file (firmware/config/*.toml) into the firmware's configuration
// header and/or its binary configuration block (firmware/config_block.hpp: what a board flashes, e.g.
// the STM32F4's sector 10). Refuses a file the firmware would refuse (including a control rate whose
// computed bus load exceeds its limit). Exit 0: written; 2: bad input (usage, file, values).
//   sixdof-configgen --out firmware/generated/firmware_config.hpp --block firmware/generated/config_block.bin
//   sixdof-configgen --config my_platform.toml --block my_platform.bin
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "tools/common/output_file.hpp"
#include "tools/common/tool_main.hpp"
#include "tools/configgen/firmware_config_io.hpp"

using namespace sixdof;

int main(int argc, char** argv) {
  CLI::App app{"sixdof-configgen: the firmware configuration header and block from a platform file",
               "sixdof-configgen"};
  std::string config_path = default_config_path(), out, block;
  app.add_option("--config", config_path, "platform TOML");  // its reader says what is wrong with it
  app.add_option("--out", out, "header to write (firmware/generated/firmware_config.hpp)");
  app.add_option("--block", block, "configuration block to write (firmware/generated/config_block.bin)");
  return run_tool(app, argc, argv, [&] {
    if (out.empty() && block.empty()) throw ConfigError("nothing to write: give --out, --block or both");
    const FirmwareConfig c = firmware_config(load_platform_config(config_path));
    const FirmwareConfigError e = validate(c);
    if (e != FirmwareConfigError::None) {
      std::string why = config_path + ": " + to_string(e);
      if (e == FirmwareConfigError::BusOverload)
        why = config_path + ": [control] bus_load_limit: " + to_string(e) + " (" + readable(100 * bus_load(c)) +
              " % at ts = " + readable(c.ts) + " s, limit " + readable(100 * c.bus_load_limit) + " %)";
      throw ConfigError(why);
    }
    check_distinct_files({{"--config", config_path}, {"--out", out}, {"--block", block}});
    // Both outputs are opened before either is written, and each replaces its file only when complete.
    std::unique_ptr<OutputFile> header, bin;
    if (!out.empty()) header = std::make_unique<OutputFile>(out);
    if (!block.empty()) bin = std::make_unique<OutputFile>(block);
    if (header) *header << firmware_config_header(c, std::filesystem::path(config_path).filename().string());
    if (bin) {
      const std::vector<uint8_t> bytes = config_block(c);
      *bin << std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    }
    if (header) header->commit();
    if (bin) bin->commit();
    std::cout << nlohmann::json{{"out", out}, {"block", block}, {"bus_load", bus_load(c)}}.dump() << "\n";
    return kExitDone;
  });
}
