#pragma once
// Writing files so that a failure says why: every error carries the operating system's reason
// (errno), so that "No space left on device" or "Read-only file system" reaches the user rather
// than "write error".
#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace mgtcal {

/// A file operation failed for the machine's reason (a full disk, a read-only folder, a read
/// error): never the input's fault (the command line exits with 1). what() is the operation and the
/// file, then the reason; error_number() is the errno.
class IoError : public std::runtime_error {
 public:
  IoError(const std::string& operation, int error_number);
  int error_number() const { return error_number_; }

 private:
  int error_number_;
};

/// Writes all `size` bytes to `fd`, retrying short writes; 0, or the errno of the failure.
int write_all(int fd, const char* data, std::size_t size);

/// fsync of a file or a folder, so that what a later rename or marker announces is on disk.
void sync_to_disk(const std::filesystem::path& path);

/// Creates or truncates `file` and writes `text` to it. Throws IoError.
void write_text_file(const std::filesystem::path& file, const std::string& text);

}  // namespace mgtcal
