#include "core/file_write.hpp"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <unistd.h>

namespace mgtcal {

IoError::IoError(const std::string& operation, int error_number)
    : std::runtime_error(operation + ": " + std::strerror(error_number)), error_number_(error_number) {}

int write_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t written = ::write(fd, data, size);
    if (written < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    data += written;
    size -= static_cast<std::size_t>(written);
  }
  return 0;
}

void sync_to_disk(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw IoError("cannot open " + path.string() + " to flush it to disk", errno);
  const int result = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  if (result != 0) throw IoError("cannot flush " + path.string() + " to disk", error);
}

void write_text_file(const std::filesystem::path& file, const std::string& text) {
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) throw IoError("cannot create " + file.string(), errno);
  const int error = write_all(fd, text.data(), text.size());
  // close() reports what a file system defers (NFS, quotas): it counts as a write error too.
  const int closed = ::close(fd);
  if (error != 0) throw IoError("cannot write " + file.string(), error);
  if (closed != 0) throw IoError("cannot write " + file.string(), errno);
}

}  // namespace mgtcal
