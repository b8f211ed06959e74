// OutputFile (tools/common/output_file.hpp): an output appears complete or not at all.
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "tools/common/output_file.hpp"
#include "tools/common/platform_config.hpp"

#include <CppUTest/TestHarness.h>

namespace {

using namespace sixdof;
namespace fs = std::filesystem;

std::string content(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

/// Files in `dir` other than `keep`.
int others(const fs::path& dir, const fs::path& keep) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path() != keep;
  return n;
}

struct Folder {
  fs::path dir = fs::temp_directory_path() / ("sixdof-output-" + std::to_string(::getpid()));
  fs::path file = dir / "out.txt";
  Folder() {
    fs::create_directories(dir);
    std::ofstream(file) << "previous";
  }
  ~Folder() { fs::remove_all(dir); }
};

}  // namespace

TEST_GROUP(OutputFile){};

TEST(OutputFile, ReplacesThePreviousFileOnlyOnCommit) {
  Folder f;
  {
    OutputFile o(f.file.string());
    o << "new ";
    o.flush();
    o << "content";
    CHECK_EQUAL(std::string("previous"), content(f.file));  // until commit, the old file is what is there
    CHECK_EQUAL(1, others(f.dir, f.file));                  // and the new one is a temporary beside it
    o.commit();
  }
  CHECK_EQUAL(std::string("new content"), content(f.file));
  CHECK_EQUAL(0, others(f.dir, f.file));
}

TEST(OutputFile, WithoutCommitNothingChangesAndNothingIsLeft) {
  Folder f;
  {
    OutputFile o(f.file.string());
    o << "half of it";
  }  // as when a later step throws
  CHECK_EQUAL(std::string("previous"), content(f.file));
  CHECK_EQUAL(0, others(f.dir, f.file));
}

TEST(OutputFile, AWriteErrorIsAnErrorWithThePath) {
  try {
    write_file("/dev/full", std::string(1 << 16, 'x'));  // ENOSPC, as on a full disk
    FAIL("a full disk must be reported");
  } catch (const ConfigError& e) {
    STRCMP_CONTAINS("/dev/full: cannot write", e.what());
  }
}

TEST(OutputFile, ADirectoryOrAMissingFolderIsRefusedBeforeAnythingIsWritten) {
  Folder f;
  CHECK_THROWS(ConfigError, OutputFile(f.dir.string()));
  CHECK_THROWS(ConfigError, OutputFile((f.dir / "no" / "x.txt").string()));
  CHECK_THROWS(ConfigError, OutputFile((f.file / "x.txt").string()));  // under a file
  CHECK_THROWS(ConfigError, prepare_output_dir(f.file.string()));
  CHECK_THROWS(ConfigError, prepare_output_dir((f.file / "sub").string()));
  prepare_output_dir((f.dir / "a" / "b").string());
  CHECK_TRUE(fs::is_directory(f.dir / "a" / "b"));
}

TEST(OutputFile, ADeviceIsWrittenInPlace) {
  write_file("/dev/null", "discarded");  // not replaced by a regular file
  struct stat st {};
  CHECK_EQUAL(0, ::stat("/dev/null", &st));
  CHECK_TRUE(S_ISCHR(st.st_mode));
}
