// Outputs of the host tools that appear complete or not at all (tables, headers, reports, logs, CSVs).
#pragma once

#include <cstdio>
#include <initializer_list>
#include <utility>
#include <string>
#include <string_view>

namespace sixdof {

/// A file written into a temporary file beside `path` (PATH.partial-XXXXXX); commit() checks that
/// every write succeeded, flushes it to the disk and renames it over `path`. So an interrupted, failed
/// or out-of-space run leaves the previous file exactly as it was. A `path` that exists and is not a
/// regular file (/dev/null, a FIFO, a terminal) is written in place; a directory is refused; through a
/// symbolic link the file it names is replaced. SIGINT, SIGTERM and SIGHUP remove the temporary. Every
/// failure throws ConfigError("PATH: reason"); an OutputFile destroyed before commit() removes its
/// temporary file.
class OutputFile {
 public:
  explicit OutputFile(std::string path);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  void write(std::string_view bytes);
  OutputFile& operator<<(std::string_view text) {
    write(text);
    return *this;
  }
  /// Flushes what was written so far to the file (a log read while it grows); the rename waits for commit().
  void flush();
  void commit();
  const std::string& path() const { return path_; }

 private:
  [[noreturn]] void fail(const std::string& what);
  std::string path_, temporary_, target_;  ///< target_: path_ with a symbolic link resolved
  std::FILE* file_ = nullptr;
  bool committed_ = false;
};

/// Writes `content` to `path` through an OutputFile.
void write_file(const std::string& path, std::string_view content);

/// Throws ConfigError("--a and --b name the same file: PATH") when two of the (option, path) pairs name
/// one file (an output over an input, or two outputs over each other); empty paths are skipped.
void check_distinct_files(std::initializer_list<std::pair<const char*, std::string>> files);

/// Creates the output folder `dir` (and its parents) before any long computation, and checks that a
/// file can be made in it; throws ConfigError("DIR: reason") when it names a file, lies under one, or
/// is not writable.
void prepare_output_dir(const std::string& dir);

}  // namespace sixdof
