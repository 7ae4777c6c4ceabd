#include "app/plain_csv.hpp"

#include <charconv>
#include <fstream>
#include <sstream>
#include <string>

#include "app/outputs.hpp"
#include "core/dataset_io.hpp"

namespace mgtcal::app {
namespace {

std::vector<std::string> cells_of(const std::string& line) {
  std::string spaced = line;
  for (char& c : spaced) {
    if (c == ',' || c == ';' || c == '\t' || c == '\r') c = ' ';
  }
  std::istringstream in(spaced);
  std::vector<std::string> cells;
  for (std::string cell; in >> cell;) cells.push_back(cell);
  return cells;
}

bool parse_number(const std::string& text, double* value) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, *value);
  return ec == std::errc() && ptr == end;
}

}  // namespace

std::vector<Vec3> read_plain_xyz(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw DatasetError(file.string() + ": cannot open the file");
  std::vector<Vec3> out;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::vector<std::string> cells = cells_of(line);
    if (cells.empty()) continue;
    Vec3 xyz;
    const bool numeric = cells.size() >= 3 && parse_number(cells[0], &xyz.x()) && parse_number(cells[1], &xyz.y()) &&
                         parse_number(cells[2], &xyz.z());
    if (numeric) {
      out.push_back(xyz);
    } else if (number > 1 || !out.empty()) {
      throw DatasetError(file.string() + ":" + std::to_string(number) +
                         ": expected three numbers x, y, z (nT), got '" + line + "'");
    }  // else: the header line
  }
  if (out.empty()) throw DatasetError(file.string() + ": no readings (expected lines of x, y, z in nT)");
  return out;
}

void write_plain_xyz(const std::filesystem::path& file, const std::vector<Vec3>& xyz) {
  std::string text = "x_nT,y_nT,z_nT\n";
  for (const Vec3& b : xyz) text += format_double(b.x()) + "," + format_double(b.y()) + "," + format_double(b.z()) + "\n";
  write_file_atomically(file, text);
}

}  // namespace mgtcal::app
