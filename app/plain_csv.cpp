#include "app/plain_csv.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <optional>
#include <string>

#include "core/dataset_io.hpp"
#include "core/input_file.hpp"
#include "core/text.hpp"
#include "experiment/outputs.hpp"

namespace mgtcal::app {
namespace {

std::string trimmed(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string::npos) return {};
  return text.substr(first, text.find_last_not_of(" \t\r") - first + 1);
}

std::optional<double> number(const std::string& text) {
  const std::string digits = !text.empty() && text[0] == '+' ? text.substr(1) : text;
  double value = 0.0;
  const char* end = digits.data() + digits.size();
  const auto [ptr, ec] = std::from_chars(digits.data(), end, value);
  if (digits.empty() || ec != std::errc() || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

/// A header row has names only: a row with any number in it is data (and may be a bad row).
bool is_header(const std::vector<std::string>& cells) {
  return std::none_of(cells.begin(), cells.end(), [](const std::string& c) { return number(c).has_value(); });
}

std::string lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text;
}

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : ",") + item;
  return out;
}

/// Zero-based positions of the requested columns: header names (any case) or positions from 1.
std::vector<int> column_positions(const std::vector<std::string>& requested, const std::vector<std::string>& header,
                                  std::size_t width, const std::string& where) {
  if (requested.size() != 3)
    throw DatasetError(where + ": --columns needs three columns (x, y, z), got '" + joined(requested) + "'");
  std::vector<int> positions;
  for (const std::string& name : requested) {
    const auto it = std::find_if(header.begin(), header.end(),
                                 [&](const std::string& h) { return lowercase(h) == lowercase(name); });
    const std::optional<double> index = number(name);
    if (it != header.end()) {
      positions.push_back(static_cast<int>(it - header.begin()));
    } else if (index && *index >= 1 && *index <= static_cast<double>(width) && *index == std::floor(*index)) {
      positions.push_back(static_cast<int>(*index) - 1);
    } else {
      throw DatasetError(where + ": no column '" + name + "' (" +
                         (header.empty() ? "no header row; " : "header: " + joined(header) + "; ") + "positions 1 to " +
                         std::to_string(width) + ")");
    }
    if (std::count(positions.begin(), positions.end(), positions.back()) > 1)
      throw DatasetError(where + ": --columns '" + joined(requested) + "' names column " +
                         std::to_string(positions.back() + 1) + " twice (x, y and z are three different columns)");
  }
  return positions;
}

}  // namespace

PlainReadings read_plain_readings(const std::filesystem::path& file, const std::vector<std::string>& columns) {
  std::optional<InputLines> lines;
  try {
    lines.emplace(file, kMaxPlainTableBytes, kMaxPlainLineBytes);
  } catch (const InputFileError& e) {
    throw DatasetError(e.what());
  }
  PlainReadings out;
  std::vector<std::string> header;
  std::vector<int> positions;
  char separator = 0;
  std::size_t width = 0;
  std::string raw;
  std::vector<std::string> cells;  // of the current line
  for (;;) {
    try {
      if (!lines->next(&raw)) break;
    } catch (const InputFileError& e) {
      throw DatasetError(e.what());
    }
    const int number_of_line = static_cast<int>(lines->line_number());
    const std::string line = trimmed(raw);
    if (line.empty() || line[0] == '#') continue;
    const std::string where = file.string() + ":" + std::to_string(number_of_line);
    if (separator == 0) separator = separator_in(line, ",;\t");
    if (const std::string problem = split_cells(line, separator, &cells); !problem.empty())
      throw DatasetError(where + ": " + problem);
    if (width == 0 && header.empty() && is_header(cells)) {
      header = cells;  // the header row: names, not numbers
      continue;
    }
    if (width == 0) {
      width = cells.size();
      if (!header.empty() && header.size() != width)
        throw DatasetError(where + ": " + std::to_string(width) + " cells, the header has " +
                           std::to_string(header.size()));
      if (columns.empty() && width != 3)
        throw DatasetError(where + ": " + std::to_string(width) +
                           " columns; expected x, y, z, or say which three with --columns (names or positions from 1)" +
                           (header.empty() ? "" : "; header: " + joined(header)));
      positions = columns.empty() ? std::vector<int>{0, 1, 2} : column_positions(columns, header, width, where);
    }
    if (cells.size() != width)
      throw DatasetError(where + ": " + std::to_string(cells.size()) + " cells, expected " + std::to_string(width) +
                         " as on the first data row: '" + excerpt(line) + "'");
    Vec3 xyz;
    for (int j = 0; j < 3; ++j) {
      const std::optional<double> value = number(cells[static_cast<std::size_t>(positions[j])]);
      if (!value)
        throw DatasetError(where + ": '" + excerpt(cells[static_cast<std::size_t>(positions[j])]) + "' in column " +
                           std::to_string(positions[j] + 1) + " is not a finite number");
      xyz(j) = *value;
    }
    if (out.xyz.size() == kMaxPlainRows)
      throw DatasetError(where + ": more than " + std::to_string(kMaxPlainRows) +
                         " readings (the limit of a plain table; a subsample calibrates as well)");
    out.xyz.push_back(xyz);
    out.line.push_back(number_of_line);
  }
  if (out.xyz.empty()) throw DatasetError(file.string() + ": no readings (expected rows of x, y, z)");
  for (int p : positions) {
    out.columns.push_back(p + 1);
    out.names.push_back(header.empty() ? "" : header[static_cast<std::size_t>(p)]);
  }
  return out;
}

std::vector<Vec3> read_plain_xyz(const std::filesystem::path& file) { return read_plain_readings(file).xyz; }

void write_plain_xyz(const std::filesystem::path& file, const std::vector<Vec3>& xyz) {
  std::string text = "x_nT,y_nT,z_nT\n";
  for (const Vec3& b : xyz)
    text += format_double(b.x()) + "," + format_double(b.y()) + "," + format_double(b.z()) + "\n";
  experiment::write_file_atomically(file, text);
}

}  // namespace mgtcal::app
