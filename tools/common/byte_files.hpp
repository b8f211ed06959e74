// Binary blobs on the host: written as files, and as C++ arrays inside generated headers (the gain
// table, the configuration block).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace sixdof {

/// Writes bytes to path as an OutputFile (complete or not at all); throws ConfigError if it cannot.
void write_binary(const std::string& path, const std::vector<uint8_t>& bytes);
/// An input file's bytes, at most `max_bytes` of them; `what` names what it should be ("a TOML file").
/// Throws ConfigError("PATH: reason") for a missing or unreadable file, a directory, a pipe, socket or
/// device (which could block for ever or never end; /dev/null reads as empty) or a larger file.
std::string read_input_file(const std::string& path, size_t max_bytes, const char* what);
/// `inline constexpr uint8_t <name>[<size>] = {...};`, 16 bytes a line, and a newline.
std::string cpp_byte_array(const std::string& name, const std::vector<uint8_t>& bytes);

}  // namespace sixdof
