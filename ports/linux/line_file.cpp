#include "ports/linux/line_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace sixdof::linux_port {

bool LineFile::open(const char* path) {
  close();
  fd_ = ::open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  used_ = 0;
  failed_ = false;
  return fd_ >= 0;
}

void LineFile::close() {
  if (fd_ < 0) return;
  flush();
  if (::close(fd_) != 0) failed_ = true;
  fd_ = -1;
}

char* LineFile::reserve(size_t max_bytes) {
  if (used_ + max_bytes > kBufferBytes) flush();
  return buffer_ + used_;
}

void LineFile::append(const char* text, size_t bytes) {
  if (fd_ < 0 || bytes > kBufferBytes) return;
  std::memcpy(reserve(bytes), text, bytes);
  commit(bytes);
}

void LineFile::flush() {
  if (fd_ < 0) return;
  for (size_t done = 0; done < used_;) {
    const ssize_t w = ::write(fd_, buffer_ + done, used_ - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      failed_ = true;
      break;
    }
    done += size_t(w);
  }
  used_ = 0;
}

}  // namespace sixdof::linux_port
