#include "core/input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "core/file_write.hpp"
#include "core/text.hpp"

namespace mgtcal {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kChunkBytes = 1 << 16;
/// A quoted input longer than this many bytes is cut; what is kept is about a line of a message.
constexpr std::size_t kMaxExcerptBytes = 80;
constexpr std::size_t kExcerptKeptBytes = 60;

/// The system's failures, as opposed to the input's: out of descriptors or memory, a device error.
bool is_io_failure(int error) { return error == EIO || error == EMFILE || error == ENFILE || error == ENOMEM; }

std::string too_large(std::size_t max_bytes) {
  return "is larger than the limit of " + std::to_string(max_bytes) + " bytes";
}

/// Opens `file` for reading if it is a regular file, its size into *size. O_NONBLOCK lets a FIFO
/// be opened (and then refused) without waiting for a writer; fstat on the descriptor checks the
/// file that was opened, not whatever the path names a moment later.
int open_regular(const fs::path& file, std::size_t* size) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) {
    const int error = errno;
    if (is_io_failure(error)) throw IoError("cannot open " + file.string(), error);
    throw InputFileError(file, std::string("cannot open: ") + std::strerror(error));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int error = errno;
    ::close(fd);
    throw IoError("cannot inspect " + file.string(), error);
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    throw InputFileError(
        file, S_ISDIR(st.st_mode) ? "is a folder, not a file" : "is not a regular file (a device, FIFO or socket)");
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  *size = static_cast<std::size_t>(st.st_size);
  return fd;
}

/// Up to `size` bytes into `data`, retrying interrupted reads; 0 at the end of the file.
std::size_t read_some(int fd, char* data, std::size_t size, const fs::path& file) {
  for (;;) {
    const ssize_t n = ::read(fd, data, size);
    if (n >= 0) return static_cast<std::size_t>(n);
    if (errno != EINTR) throw IoError("cannot read " + file.string(), errno);
  }
}

class Descriptor {
 public:
  explicit Descriptor(int fd) : fd_(fd) {}
  Descriptor(const Descriptor&) = delete;
  Descriptor& operator=(const Descriptor&) = delete;
  ~Descriptor() { ::close(fd_); }
  int get() const { return fd_; }

 private:
  int fd_;
};

}  // namespace

InputFileError::InputFileError(const fs::path& file, std::string problem)
    : std::runtime_error(file.string() + ": " + problem), problem_(std::move(problem)) {}

std::string read_input_file(const fs::path& file, std::size_t max_bytes) {
  std::size_t size = 0;  // what the file claims; it may grow while it is read
  const Descriptor fd(open_regular(file, &size));
  if (size > max_bytes) throw InputFileError(file, too_large(max_bytes));
  std::string text;
  // One byte beyond the limit tells a file at the limit from a larger one.
  for (;;) {
    const std::size_t size = text.size();
    const std::size_t want = std::min(kChunkBytes, max_bytes + 1 - size);
    text.resize(size + want);
    const std::size_t n = read_some(fd.get(), text.data() + size, want, file);
    text.resize(size + n);
    if (text.size() > max_bytes) throw InputFileError(file, too_large(max_bytes));
    if (n == 0) return text;
  }
}

void stream_input_file(const fs::path& file, std::size_t max_bytes, const std::function<void(std::string_view)>& use) {
  std::size_t size = 0;
  const Descriptor fd(open_regular(file, &size));
  if (size > max_bytes) throw InputFileError(file, too_large(max_bytes));
  std::vector<char> chunk(kChunkBytes);
  for (std::size_t total = 0;;) {
    const std::size_t n = read_some(fd.get(), chunk.data(), chunk.size(), file);
    if (n == 0) return;
    total += n;
    if (total > max_bytes) throw InputFileError(file, too_large(max_bytes));
    use(std::string_view(chunk.data(), n));
  }
}

void check_input_file(const fs::path& file, std::size_t max_bytes) {
  std::size_t size = 0;
  const Descriptor fd(open_regular(file, &size));
  if (size > max_bytes) throw InputFileError(file, too_large(max_bytes));
}

InputLines::InputLines(const fs::path& file, std::size_t max_bytes, std::size_t max_line_bytes)
    : file_(file), max_bytes_(max_bytes), max_line_bytes_(max_line_bytes), buffer_(kChunkBytes) {
  std::size_t size = 0;
  fd_ = open_regular(file, &size);
  if (size > max_bytes) {
    ::close(fd_);
    throw InputFileError(file, too_large(max_bytes));
  }
}

InputLines::~InputLines() { ::close(fd_); }

// next() has used the whole buffer when it asks for more, so the buffer starts over.
bool InputLines::fill() {
  if (at_end_) return false;
  begin_ = 0;
  end_ = read_some(fd_, buffer_.data(), buffer_.size(), file_);
  bytes_read_ += end_;
  if (bytes_read_ > max_bytes_) throw InputFileError(file_, too_large(max_bytes_));
  at_end_ = end_ == 0;
  return !at_end_;
}

bool InputLines::next(std::string* line) {
  line->clear();
  for (;;) {
    const char* first = buffer_.data() + begin_;
    const char* last = buffer_.data() + end_;
    const char* line_end = std::find_if(first, last, [](char c) { return c == '\n' || c == '\r'; });
    line->append(first, line_end);
    begin_ = static_cast<std::size_t>(line_end - buffer_.data());
    if (line->size() > max_line_bytes_) {
      throw InputFileError(file_, "line " + std::to_string(line_number_ + 1) + " is longer than the limit of " +
                                      std::to_string(max_line_bytes_) + " bytes");
    }
    if (line_end != last) {
      ++begin_;
      if (*line_end == '\r') skip_line_feed();
      return finished(line);
    }
    if (!fill()) return !line->empty() && finished(line);  // the last line may lack its end
  }
}

// After a CR: the LF of a CR LF, which may be the first byte of the next chunk.
void InputLines::skip_line_feed() {
  if (begin_ == end_ && !fill()) return;
  if (buffer_[begin_] == '\n') ++begin_;
}

bool InputLines::finished(std::string* line) {
  if (++line_number_ == 1 && std::string_view(*line).substr(0, kByteOrderMark.size()) == kByteOrderMark)
    line->erase(0, kByteOrderMark.size());
  return true;
}

std::string excerpt(std::string_view text) {
  if (text.size() <= kMaxExcerptBytes) return std::string(text);
  std::size_t kept = kExcerptKeptBytes;
  // Never cut a UTF-8 character in two: back off over continuation bytes (10xxxxxx).
  while (kept > 0 && (static_cast<unsigned char>(text[kept]) & 0xC0) == 0x80) --kept;
  return std::string(text.substr(0, kept)) + "... (" + std::to_string(text.size()) + " bytes)";
}

}  // namespace mgtcal
