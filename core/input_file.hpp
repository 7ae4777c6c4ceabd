#pragma once
// Reading input files, bounded by construction. Every file the program reads (scenarios,
// dataset.yaml and its tables, calibration JSON, plain tables) goes through here, so that none is
// read past its limit: the file must be a regular file (after symbolic links; a directory, a
// device such as /dev/zero, a FIFO or a socket is refused before anything is read), and reading
// stops at the first byte beyond the limit, whatever size the file claims or grows to meanwhile.
// Memory is therefore at most the limit for a whole file, and at most one line (itself bounded)
// for a file read line by line.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace mgtcal {

/// A file that is not a valid input: missing, unreadable, not a regular file or too large (the
/// command line exits with 2). When the system fails instead (a read error such as EIO, out of
/// descriptors or memory) the readers here throw IoError (core/file_write.hpp: exit 1) with its
/// reason. what() is "<file>: <problem>".
class InputFileError : public std::runtime_error {
 public:
  InputFileError(const std::filesystem::path& file, std::string problem);
  const std::string& problem() const { return problem_; }

 private:
  std::string problem_;
};

/// The whole of `file`, at most `max_bytes` long. Throws InputFileError or IoError.
std::string read_input_file(const std::filesystem::path& file, std::size_t max_bytes);

/// Hands `file` to `use` in pieces of up to 64 KiB, in order: for copying a file of any size in
/// bounded memory. At most `max_bytes` are read. Throws InputFileError or IoError.
void stream_input_file(const std::filesystem::path& file, std::size_t max_bytes,
                       const std::function<void(std::string_view)>& use);

/// Checks, without reading it, that `file` is a regular file of at most `max_bytes`: for inputs
/// that a library reads itself (GeographicLib's model files). Throws InputFileError or IoError.
void check_input_file(const std::filesystem::path& file, std::size_t max_bytes);

/// A file read one line at a time, in memory of one line: for tables of any length. A line ends
/// at LF, CR LF or a lone CR (none of them part of it); the last line may lack an end, and a
/// UTF-8 byte-order mark before the first line is dropped (core/text.hpp reads whole files so).
class InputLines {
 public:
  /// Opens `file` (a regular file of at most `max_bytes`) whose lines are at most
  /// `max_line_bytes` long. Throws InputFileError or IoError.
  InputLines(const std::filesystem::path& file, std::size_t max_bytes, std::size_t max_line_bytes);
  InputLines(const InputLines&) = delete;
  InputLines& operator=(const InputLines&) = delete;
  ~InputLines();

  /// The next line into *line; false at the end of the file. Throws InputFileError for a line or
  /// a file beyond its limit, naming the line, and IoError for a read error.
  bool next(std::string* line);
  /// The 1-based number of the line next() returned last.
  std::size_t line_number() const { return line_number_; }

 private:
  bool fill();
  void skip_line_feed();
  /// Counts the line just read, without a byte-order mark if it is the first; true.
  bool finished(std::string* line);
  std::filesystem::path file_;
  int fd_ = -1;
  std::size_t max_bytes_;
  std::size_t max_line_bytes_;
  std::size_t bytes_read_ = 0;
  std::size_t line_number_ = 0;
  std::vector<char> buffer_;
  std::size_t begin_ = 0;  ///< the unread part of buffer_ is [begin_, end_)
  std::size_t end_ = 0;
  bool at_end_ = false;
};

/// Input text quoted in a message: whole if short, else its first characters and how long it
/// is, so that a message never repeats a 10 MB line.
std::string excerpt(std::string_view text);

}  // namespace mgtcal
