#include "core/input_file.hpp"

#include <gtest/gtest.h>

#include <cerrno>
#include <fstream>
#include <string>

#include "core/file_write.hpp"

#include <sys/stat.h>
#include <unistd.h>

namespace mgtcal {
namespace {

namespace fs = std::filesystem;

class InputFileTest : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(testing::TempDir()) / ("mgtcal_input_file_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path file = dir_ / name;
    std::ofstream(file, std::ios::binary) << text;
    return file;
  }

  /// The problem of the InputFileError that `read` throws, or "" if it throws none.
  template <class Read>
  static std::string problem_of(const Read& read) {
    try {
      read();
    } catch (const InputFileError& e) {
      return e.problem();
    }
    return {};
  }

  fs::path dir_;
};

TEST_F(InputFileTest, ReadsARegularFileUpToItsLimit) {
  const std::string text(1000, 'a');
  const fs::path file = write("a.txt", text);
  EXPECT_EQ(read_input_file(file, 1000), text);
  EXPECT_EQ(problem_of([&] { read_input_file(file, 999); }), "is larger than the limit of 999 bytes");
  EXPECT_EQ(read_input_file(write("empty.txt", ""), 0), "");
}

TEST_F(InputFileTest, FollowsASymbolicLinkToARegularFile) {
  const fs::path file = write("target.txt", "x");
  fs::create_symlink(file, dir_ / "link.txt");
  EXPECT_EQ(read_input_file(dir_ / "link.txt", 10), "x");
}

TEST_F(InputFileTest, RefusesWhatIsNotARegularFile) {
  EXPECT_EQ(problem_of([&] { read_input_file(dir_, 10); }), "is a folder, not a file");
  // A device that never ends: refused before one byte is read, so this cannot grow memory.
  EXPECT_EQ(problem_of([] { read_input_file("/dev/zero", 10); }), "is not a regular file (a device, FIFO or socket)");
  // A FIFO without a writer: refused at once rather than waiting for one.
  const fs::path fifo = dir_ / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(problem_of([&] { read_input_file(fifo, 10); }), "is not a regular file (a device, FIFO or socket)");
  EXPECT_EQ(problem_of([&] { InputLines lines(fifo, 10, 10); }), "is not a regular file (a device, FIFO or socket)");
  EXPECT_EQ(problem_of([&] { read_input_file(dir_ / "missing.txt", 10); }), "cannot open: No such file or directory");
}

TEST_F(InputFileTest, MessagesNameTheFile) {
  try {
    read_input_file(dir_, 10);
    FAIL() << "a folder was read";
  } catch (const InputFileError& e) {
    EXPECT_EQ(std::string(e.what()), dir_.string() + ": is a folder, not a file");
  }
}

TEST_F(InputFileTest, ReadsLinesWithAndWithoutAFinalNewline) {
  for (const std::string& text : {std::string("one\n\nthree\n"), std::string("one\n\nthree")}) {
    InputLines lines(write("lines.txt", text), 100, 10);
    std::string line;
    std::vector<std::string> seen;
    while (lines.next(&line)) seen.push_back(line);
    EXPECT_EQ(seen, (std::vector<std::string>{"one", "", "three"})) << text;
    EXPECT_EQ(lines.line_number(), 3u);
  }
}

TEST_F(InputFileTest, LinesEndAtLfCrLfOrALoneCrAndTheByteOrderMarkGoes) {
  // A BOM only before the first line is dropped; a CR LF is one line end, a lone CR one too.
  InputLines lines(write("crlf.txt",
                         "\xEF\xBB\xBF"
                         "one\r\ntwo\rthree\n\r\n\xEF\xBB\xBF"
                         "six\r"),
                   100, 10);
  std::string line;
  std::vector<std::string> seen;
  while (lines.next(&line)) seen.push_back(line);
  EXPECT_EQ(seen, (std::vector<std::string>{"one", "two", "three", "",
                                            "\xEF\xBB\xBF"
                                            "six"}));
  EXPECT_EQ(lines.line_number(), 5u);
}

TEST_F(InputFileTest, ACrLfSplitByTheReadBufferIsOneLineEnd) {
  // The CR the last byte of the reader's first 64 kB chunk, its LF the first of the next.
  const std::string first(65535, 'a');
  InputLines lines(write("split.txt", first + "\r\nb\n"), 1 << 20, 100000);
  std::string line;
  ASSERT_TRUE(lines.next(&line));
  EXPECT_EQ(line, first);
  ASSERT_TRUE(lines.next(&line));
  EXPECT_EQ(line, "b");
  EXPECT_FALSE(lines.next(&line));
  EXPECT_EQ(lines.line_number(), 2u);
}

TEST_F(InputFileTest, LinesAcrossTheReadBufferComeBackWhole) {
  // Lines longer than the reader's 64 kB chunks, and a newline right at a chunk's end.
  const std::string first(65535, 'a');
  const std::string second(70000, 'b');
  InputLines lines(write("long.txt", first + "\n" + second + "\nc\n"), 1 << 20, 100000);
  std::string line;
  ASSERT_TRUE(lines.next(&line));
  EXPECT_EQ(line, first);
  ASSERT_TRUE(lines.next(&line));
  EXPECT_EQ(line, second);
  ASSERT_TRUE(lines.next(&line));
  EXPECT_EQ(line, "c");
  EXPECT_FALSE(lines.next(&line));
}

TEST_F(InputFileTest, StopsAtALongLineAndAtTheFileLimit) {
  std::string line;
  InputLines long_line(write("long.txt", "short\n" + std::string(11, 'x') + "\n"), 100, 10);
  EXPECT_EQ(problem_of([&] {
              while (long_line.next(&line)) {}
            }),
            "line 2 is longer than the limit of 10 bytes");
  // Refused from its size, before a byte is read.
  const fs::path large = write("large.txt", std::string(200, 'x') + "\n");
  EXPECT_EQ(problem_of([&] { InputLines lines(large, 100, 1000); }), "is larger than the limit of 100 bytes");
  EXPECT_EQ(problem_of([&] { read_input_file(large, 100); }), "is larger than the limit of 100 bytes");
  EXPECT_EQ(problem_of([&] { check_input_file(large, 100); }), "is larger than the limit of 100 bytes");
  EXPECT_EQ(problem_of([&] { check_input_file(large, 201); }), "");
  EXPECT_EQ(problem_of([&] { check_input_file(dir_, 10); }), "is a folder, not a file");
}

// A file that claims a size of 0 (as /proc's do) and then gives more is still stopped at the limit.
TEST_F(InputFileTest, StopsAtTheLimitWhateverSizeTheFileClaims) {
  const fs::path maps = "/proc/self/maps";  // a regular file of size 0 holding several lines
  ASSERT_GT(read_input_file(maps, 1 << 20).size(), 100u);
  EXPECT_EQ(problem_of([&] { read_input_file(maps, 100); }), "is larger than the limit of 100 bytes");
  std::string line;
  InputLines lines(maps, 100, 1000);
  EXPECT_EQ(problem_of([&] {
              while (lines.next(&line)) {}
            }),
            "is larger than the limit of 100 bytes");
}

// A read error is the system's failure, not the input's: IoError with its reason (exit 1 on the
// command line). Reading /proc/self/mem at offset 0, which no process maps, fails with EIO.
TEST_F(InputFileTest, AReadErrorIsAnIoErrorWithItsReason) {
  try {
    read_input_file("/proc/self/mem", 100);
    FAIL() << "/proc/self/mem was read";
  } catch (const IoError& e) {
    EXPECT_EQ(e.error_number(), EIO);
    EXPECT_EQ(std::string(e.what()), "cannot read /proc/self/mem: Input/output error");
  }
  std::string line;
  InputLines lines("/proc/self/mem", 100, 100);
  EXPECT_THROW(lines.next(&line), IoError);
}

TEST(Excerpt, KeepsShortTextAndCutsLongTextSayingHowLong) {
  EXPECT_EQ(excerpt("1.5e3x"), "1.5e3x");
  const std::string line(10 << 20, '7');
  const std::string cut = excerpt(line);
  EXPECT_LT(cut.size(), 100u);
  EXPECT_EQ(cut, std::string(60, '7') + "... (10485760 bytes)");
  // A two-byte character across the cut is left out whole, not split.
  const std::string accented = std::string(59, 'a') + "\xc3\xa9" + std::string(100, 'a');
  EXPECT_EQ(excerpt(accented), std::string(59, 'a') + "... (161 bytes)");
}

}  // namespace
}  // namespace mgtcal
