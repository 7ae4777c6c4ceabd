#pragma once
// Special files for the tests of what an output may replace: a FIFO, a socket and, where this
// process may make one (as root), a character device with the null device's numbers. All are
// made in the test's own folder: nothing of the machine's is ever touched.
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace mgtcal::test {

struct SpecialFile {
  std::filesystem::path path;
  std::filesystem::file_type type;
  std::string what;  ///< as the refusal names it
};

/// Makes "fifo", "socket" and, if allowed, "null" in `dir`. Throws std::runtime_error if the
/// first two cannot be made.
inline std::vector<SpecialFile> make_special_files(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::vector<SpecialFile> files;
  const fs::path fifo = dir / "fifo";
  if (::mkfifo(fifo.c_str(), 0644) != 0) throw std::runtime_error("mkfifo: " + std::string(std::strerror(errno)));
  files.push_back({fifo, fs::file_type::fifo, "a FIFO"});
  const fs::path socket = dir / "socket";
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (socket.string().size() >= sizeof address.sun_path) throw std::runtime_error("socket path too long");
  std::strcpy(address.sun_path, socket.c_str());
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  const bool bound = fd >= 0 && ::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0;
  if (fd >= 0) ::close(fd);  // the socket file stays
  if (!bound) throw std::runtime_error("socket: " + std::string(std::strerror(errno)));
  files.push_back({socket, fs::file_type::socket, "a socket"});
  const fs::path device = dir / "null";
  if (::mknod(device.c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0) {
    files.push_back({device, fs::file_type::character, "a character device"});
  }
  return files;
}

}  // namespace mgtcal::test
