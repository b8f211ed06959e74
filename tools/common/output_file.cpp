#include "tools/common/output_file.hpp"

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <vector>

#include "tools/common/platform_config.hpp"

namespace sixdof {
namespace {

std::string reason(int error) { return std::strerror(error); }

// The temporary files of the OutputFiles alive, removed by SIGINT, SIGTERM and SIGHUP before the
// signal ends the program as it would have (only unlink and raise in the handler: both async-signal-safe).
constexpr int kMaxTemporaries = 16;
char g_temporaries[kMaxTemporaries][4096];
volatile std::sig_atomic_t g_used[kMaxTemporaries];

extern "C" void remove_temporaries_and_die(int signal) {
  for (int i = 0; i < kMaxTemporaries; ++i) {
    if (g_used[i] != 0) ::unlink(g_temporaries[i]);
  }
  std::signal(signal, SIG_DFL);
  std::raise(signal);
}

void remember_temporary(const std::string& path) {
  static const bool installed = [] {
    for (int s : {SIGINT, SIGTERM, SIGHUP}) {
      struct sigaction old {};
      if (::sigaction(s, nullptr, &old) == 0 && old.sa_handler == SIG_DFL) std::signal(s, remove_temporaries_and_die);
    }
    return true;
  }();
  (void)installed;
  if (path.size() >= sizeof g_temporaries[0]) return;  // not removed on a signal; still never renamed
  for (int i = 0; i < kMaxTemporaries; ++i) {
    if (g_used[i] == 0) {
      std::memcpy(g_temporaries[i], path.c_str(), path.size() + 1);
      g_used[i] = 1;
      return;
    }
  }
}

void forget_temporary(const std::string& path) {
  for (int i = 0; i < kMaxTemporaries; ++i) {
    if (g_used[i] != 0 && path == g_temporaries[i]) {
      g_used[i] = 0;
      return;
    }
  }
}

/// The folder `path` lies in ("." for a bare name).
std::string folder_of(const std::string& path) {
  const std::filesystem::path p(path);
  return p.has_parent_path() ? p.parent_path().string() : std::string(".");
}

}  // namespace

OutputFile::OutputFile(std::string path) : path_(std::move(path)) {
  if (path_.empty()) throw ConfigError("an output file needs a name");
  struct stat st {};
  if (::stat(path_.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    if (S_ISDIR(st.st_mode)) throw ConfigError(path_ + ": is a directory, not a file");
    file_ = std::fopen(path_.c_str(), "wb");  // a device or FIFO (/dev/stdout on a pipe): written in place
    if (file_ == nullptr) fail("cannot open: " + reason(errno));
    return;
  }
  // A symbolic link: the file it names is replaced, not the link.
  std::string target = path_;
  struct stat link {};
  if (::lstat(path_.c_str(), &link) == 0 && S_ISLNK(link.st_mode)) {
    std::error_code e;
    target = std::filesystem::canonical(path_, e).string();
    if (e) throw ConfigError(path_ + ": a symbolic link to nothing that exists (" + e.message() + ")");
  }
  const std::string folder = folder_of(target);
  struct stat dir {};
  if (::stat(folder.c_str(), &dir) != 0) throw ConfigError(path_ + ": its folder " + folder + ": " + reason(errno));
  if (!S_ISDIR(dir.st_mode)) throw ConfigError(path_ + ": " + folder + " is not a directory");
  std::vector<char> name(target.begin(), target.end());
  const std::string suffix = ".partial-XXXXXX";
  name.insert(name.end(), suffix.begin(), suffix.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  if (fd < 0) throw ConfigError(path_ + ": cannot create a file in " + folder + ": " + reason(errno));
  temporary_ = name.data();
  target_ = target;
  remember_temporary(temporary_);
  ::fchmod(fd, 0644);
  file_ = ::fdopen(fd, "wb");
  if (file_ == nullptr) {
    ::close(fd);
    fail("cannot open: " + reason(errno));
  }
}

OutputFile::~OutputFile() {
  if (file_ != nullptr) std::fclose(file_);
  if (!committed_ && !temporary_.empty()) std::remove(temporary_.c_str());
  if (!temporary_.empty()) forget_temporary(temporary_);
}

void OutputFile::fail(const std::string& what) {
  if (file_ != nullptr) std::fclose(file_);
  file_ = nullptr;
  const bool replacing = !temporary_.empty();
  if (replacing) {
    std::remove(temporary_.c_str());
    forget_temporary(temporary_);
  }
  temporary_.clear();
  throw ConfigError(path_ + ": " + what + (replacing ? " (the previous file is unchanged)" : ""));
}

void OutputFile::write(std::string_view bytes) {
  if (file_ == nullptr) throw ConfigError(path_ + ": written after it was closed");
  if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    fail("cannot write: " + reason(errno));
}

void OutputFile::flush() {
  if (file_ != nullptr && std::fflush(file_) != 0) fail("cannot write: " + reason(errno));
}

void OutputFile::commit() {
  if (file_ == nullptr) throw ConfigError(path_ + ": committed twice");
  if (std::fflush(file_) != 0) fail("cannot write: " + reason(errno));
  if (!temporary_.empty() && ::fsync(::fileno(file_)) != 0) fail("cannot write: " + reason(errno));
  std::FILE* f = file_;
  file_ = nullptr;
  if (std::fclose(f) != 0) fail("cannot write: " + reason(errno));
  if (!temporary_.empty() && std::rename(temporary_.c_str(), target_.c_str()) != 0)
    fail("cannot replace: " + reason(errno));
  committed_ = true;
}

void write_file(const std::string& path, std::string_view content) {
  OutputFile f(path);
  f.write(content);
  f.commit();
}

void check_distinct_files(std::initializer_list<std::pair<const char*, std::string>> files) {
  std::vector<std::pair<const char*, std::filesystem::path>> seen;
  for (const auto& [what, path] : files) {
    if (path.empty()) continue;
    std::error_code e;
    const std::filesystem::path p = std::filesystem::weakly_canonical(path, e);
    for (const auto& [other, q] : seen) {
      if (!e && p == q) throw ConfigError(std::string(other) + " and " + what + " name the same file: " + path);
    }
    if (!e) seen.emplace_back(what, p);
  }
}

void prepare_output_dir(const std::string& dir) {
  if (dir.empty()) throw ConfigError("the output folder needs a name");
  std::error_code e;
  std::filesystem::create_directories(dir, e);
  if (!std::filesystem::is_directory(dir)) {
    if (std::filesystem::exists(dir)) throw ConfigError(dir + ": is not a directory (the output folder)");
    throw ConfigError(dir + ": cannot create the output folder" + (e ? ": " + e.message() : std::string()));
  }
  if (::access(dir.c_str(), W_OK | X_OK) != 0) throw ConfigError(dir + ": cannot write in it: " + reason(errno));
}

}  // namespace sixdof
