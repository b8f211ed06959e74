#include "tools/common/byte_files.hpp"

#include <cstdio>
#include <fstream>
#include <iterator>

#include <sys/stat.h>

#include <cerrno>
#include <cstring>

#include "tools/common/output_file.hpp"
#include "tools/common/platform_config.hpp"

namespace sixdof {

void write_binary(const std::string& path, const std::vector<uint8_t>& bytes) {
  write_file(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

std::string read_input_file(const std::string& path, size_t max_bytes, const char* what) {
  if (path.empty()) throw ConfigError(std::string(what) + " needs a name");
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw ConfigError(path + ": cannot open: " + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw ConfigError(path + ": is a directory, not " + what);
  if (!S_ISREG(st.st_mode) && path != "/dev/null")
    throw ConfigError(path + ": is not a regular file (a pipe or a device): give " + what);
  std::ifstream f(path, std::ios::binary);
  if (!f) throw ConfigError(path + ": cannot open: " + std::strerror(errno));
  std::string text;
  char buffer[65536];
  while (f && text.size() <= max_bytes) {
    f.read(buffer, sizeof buffer);
    text.append(buffer, size_t(f.gcount()));
  }
  if (f.bad()) throw ConfigError(path + ": cannot read: " + std::strerror(errno));
  if (text.size() > max_bytes)
    throw ConfigError(path + ": is larger than " +
                      (max_bytes % (1u << 20) == 0 ? std::to_string(max_bytes >> 20) + " MiB"
                                                   : std::to_string(max_bytes) + " bytes") +
                      ": not " + what);
  return text;
}

std::string cpp_byte_array(const std::string& name, const std::vector<uint8_t>& bytes) {
  std::string o = "inline constexpr uint8_t " + name + "[" + std::to_string(bytes.size()) + "] = {";
  char item[16];
  for (size_t i = 0; i < bytes.size(); ++i) {
    std::snprintf(item, sizeof item, "%s0x%02x,", i % 16 == 0 ? "\n    " : " ", bytes[i]);
    o += item;
  }
  return o + "\n};\n";
}

}  // namespace sixdof
