#pragma once
// One sensor's raw readings as a plain text table, the way people record them: an optional
// header row of column names, comment lines starting with '#', cells separated by commas, tabs,
// semicolons or spaces (the first data row decides which), numbers with an optional leading '+'.
// x, y, z are the only three columns, or those named or numbered (from 1) by `columns`. Any
// unit works for stage 1 as long as the field magnitude is given in the same one.
#include <filesystem>
#include <string>
#include <vector>

#include "core/frames.hpp"

namespace mgtcal::app {

struct PlainReadings {
  std::vector<Vec3> xyz;           ///< the readings, in the file's unit
  std::vector<int> line;           ///< the file line of each reading (from 1)
  std::vector<std::string> names;  ///< the header's names of the three columns read ("" without a header)
  std::vector<int> columns;        ///< their positions, from 1
};

/// columns: three header names or positions from 1 (empty: the file must have exactly three).
/// Throws DatasetError naming the file and the line for unreadable files and rows: more than three
/// numeric columns without `columns`, a row of another width, a cell that is not a number.
PlainReadings read_plain_readings(const std::filesystem::path& file, const std::vector<std::string>& columns = {});
/// The readings of read_plain_readings with its default columns.
std::vector<Vec3> read_plain_xyz(const std::filesystem::path& file);
/// Writes "x_nT,y_nT,z_nT" rows in the shortest round-trip form (temporary file, then rename).
void write_plain_xyz(const std::filesystem::path& file, const std::vector<Vec3>& xyz_nT);

}  // namespace mgtcal::app
