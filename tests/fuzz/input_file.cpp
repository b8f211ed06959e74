// fuzz_input.hpp: input_file(), the TOML targets' scratch folder.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "tests/fuzz/fuzz_input.hpp"

namespace sixdof::fuzz {

namespace {

std::filesystem::path scratch_folder() {
  namespace fs = std::filesystem;
  char pattern[] = "/tmp/sixdof-fuzz-XXXXXX";
  const char* made = mkdtemp(pattern);
  check(made != nullptr, "mkdtemp failed");
  const fs::path root = made;
  for (const char* part : {"firmware", "ports", "tools"})
    fs::create_directory_symlink(fs::path(SIXDOF_SOURCE_DIR) / part, root / part);
  fs::create_directories(root / "in" / "put");
  // Removed at exit (the links, not what they point at).
  static const fs::path removed = root;
  std::atexit([] {
    std::error_code ignored;
    fs::remove_all(removed, ignored);
  });
  return root / "in" / "put";
}

}  // namespace

std::string input_file(const uint8_t* data, size_t size, const char* name) {
  static const std::filesystem::path folder = scratch_folder();
  const std::string path = (folder / name).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  check(bool(out.flush()), "cannot write the input file");
  return path;
}

}  // namespace sixdof::fuzz
