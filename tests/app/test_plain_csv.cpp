// The plain table reader takes the files people have and refuses, naming the line, what it
// cannot read.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "app/plain_csv.hpp"
#include "core/dataset_io.hpp"

namespace mgtcal::app {
namespace {

namespace fs = std::filesystem;

fs::path file_with(const std::string& name, const std::string& text) {
  const fs::path path = fs::path(testing::TempDir()) / ("mgtcal_plain_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(path) << text;
  return path;
}

/// The message of the DatasetError that reading throws, or "" if it reads.
std::string error_of(const fs::path& path, const std::vector<std::string>& columns = {}) {
  try {
    read_plain_readings(path, columns);
  } catch (const DatasetError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(PlainCsv, EverySeparatorCommentsHeaderAndLeadingPlus) {
  const std::string rows[] = {"x,y,z\n1,+2,3\n4,5,-6e1\n", "# recorded by hand\nx;y;z\n1;+2;3\n\n4;5;-6e1\n",
                              "1\t+2\t3\n# a pause\n4\t5\t-6e1\n", "  1 +2   3\n4 5 -6e1\n",
                              "x, y, z\n1, +2, 3\n4, 5, -6e1\n"};
  for (const std::string& text : rows) {
    const PlainReadings r = read_plain_readings(file_with("sep.csv", text));
    ASSERT_EQ(r.xyz.size(), 2u) << text;
    EXPECT_EQ(r.xyz[0], Vec3(1, 2, 3)) << text;
    EXPECT_EQ(r.xyz[1], Vec3(4, 5, -60)) << text;
    EXPECT_EQ(r.columns, std::vector<int>({1, 2, 3}));
  }
  const PlainReadings r = read_plain_readings(file_with("lines.csv", "# c\nx;y;z\n1;2;3\n\n4;5;6\n"));
  EXPECT_EQ(r.line, std::vector<int>({3, 5}));  // file lines, for the report of rejected rows
  EXPECT_EQ(r.names, std::vector<std::string>({"x", "y", "z"}));
}

TEST(PlainCsv, MoreThanThreeColumnsNeedColumnsAndTheMessageNamesTheLine) {
  const fs::path path = file_with("txyz.csv", "t,mx,my,mz\n0.0,1,2,3\n0.1,4,5,6\n");
  const std::string error = error_of(path);
  EXPECT_TRUE(contains(error, path.string() + ":2")) << error;
  EXPECT_TRUE(contains(error, "--columns")) << error;
  EXPECT_TRUE(contains(error, "t,mx,my,mz")) << error;
  const PlainReadings by_name = read_plain_readings(path, {"MX", "my", "mz"});
  EXPECT_EQ(by_name.xyz[1], Vec3(4, 5, 6));
  EXPECT_EQ(by_name.columns, std::vector<int>({2, 3, 4}));
  EXPECT_EQ(read_plain_readings(path, {"4", "3", "2"}).xyz[0], Vec3(3, 2, 1));  // positions from 1
  EXPECT_TRUE(contains(error_of(path, {"x", "y", "z"}), "no column 'x'"));
  EXPECT_TRUE(contains(error_of(path, {"0", "1", "2"}), "no column '0'"));
  EXPECT_TRUE(contains(error_of(path, {"mx", "my"}), "three columns"));
  EXPECT_TRUE(contains(error_of(file_with("four.csv", "1 2 3 4\n")), "4 columns"));
}

TEST(PlainCsv, BadRowsAreRefusedNamingTheLine) {
  const fs::path ragged = file_with("ragged.csv", "1,2,3\n4,5\n");
  EXPECT_TRUE(contains(error_of(ragged), ragged.string() + ":2: 2 cells, expected 3")) << error_of(ragged);
  const fs::path word = file_with("word.csv", "x,y,z\n1,2,3\n1,two,3\n");
  EXPECT_TRUE(contains(error_of(word), word.string() + ":3: 'two'")) << error_of(word);
  const fs::path empty_cell = file_with("empty.csv", "1,,3\n");
  EXPECT_TRUE(contains(error_of(empty_cell), ":1: '' in column 2")) << error_of(empty_cell);
  const fs::path not_finite = file_with("inf.csv", "1,2,3\n1,nan,3\n");
  EXPECT_TRUE(contains(error_of(not_finite), ":2: 'nan'")) << error_of(not_finite);
  const fs::path header_width = file_with("hw.csv", "x,y\n1,2,3\n");
  EXPECT_TRUE(contains(error_of(header_width), "the header has 2")) << error_of(header_width);
  EXPECT_TRUE(contains(error_of(file_with("none.csv", "# nothing\nx,y,z\n")), "no readings"));
  EXPECT_TRUE(contains(error_of(fs::path(testing::TempDir()) / "no_such_file.csv"), "cannot open"));
}

TEST(PlainCsv, QuotedCellsByteOrderMarkAndEveryLineEnd) {
  // As spreadsheets and old editors write: quoted cells (a comma inside one, a quote doubled), a
  // UTF-8 byte-order mark, CR LF and lone CR line ends; the same readings as the plain file.
  const std::string files[] = {"\xEF\xBB\xBFx,y,z\n1,2,3\n4,5,-60\n",
                               "\"x\",\"y\",\"z\"\r\n\"1\",\"+2\",3\r\n4, \"5\" ,-6e1\r\n", "x;y;z\r1;2;3\r\r4;5;-60\r",
                               "\xEF\xBB\xBF\"x axis\" \"y axis\" z\r1 \"2\" 3\n4 5 -60",
                               "\"t, s\";\"x\"\"\";y;z\r0;1;2;3\r0;4;5;-60\r"};
  for (const std::string& text : files) {
    const fs::path path = file_with("quoted.csv", text);
    const std::vector<std::string> columns =
        text.find("t, s") == std::string::npos ? std::vector<std::string>{} : std::vector<std::string>{"x\"", "y", "z"};
    const PlainReadings r = read_plain_readings(path, columns);
    ASSERT_EQ(r.xyz.size(), 2u) << text;
    EXPECT_EQ(r.xyz[0], Vec3(1, 2, 3)) << text;
    EXPECT_EQ(r.xyz[1], Vec3(4, 5, -60)) << text;
  }
  const PlainReadings lines = read_plain_readings(file_with("cr.csv", "# c\rx;y;z\r1;2;3\r\r4;5;6\r"));
  EXPECT_EQ(lines.line, std::vector<int>({3, 5}));  // a lone CR ends a line
  const fs::path open_quote = file_with("open.csv", "x,y,z\r1,\"2,3\r");
  EXPECT_TRUE(contains(error_of(open_quote), open_quote.string() + ":2: the quote opened in column 3 does not close"))
      << error_of(open_quote);
}

TEST(PlainCsv, ColumnsMustBeThreeDifferentOnes) {
  const fs::path path = file_with("txyz.csv", "t,x,y,z\n0,1,2,3\n");
  EXPECT_TRUE(contains(error_of(path, {"x", "x", "z"}), ":2: --columns 'x,x,z' names column 2 twice"))
      << error_of(path, {"x", "x", "z"});
  EXPECT_TRUE(contains(error_of(path, {"x", "2", "z"}), "names column 2 twice")) << error_of(path, {"x", "2", "z"});
  EXPECT_EQ(read_plain_readings(path, {"z", "y", "x"}).xyz[0], Vec3(3, 2, 1));
}

}  // namespace
}  // namespace mgtcal::app
