#pragma once
// One sensor's raw readings as a plain CSV: three numbers per line (x, y, z in nT), an optional
// header line, commas or white space between cells. The simplest way to calibrate a single
// fluxgate's recording (stage 1 only).
#include <filesystem>
#include <vector>

#include "core/frames.hpp"

namespace mgtcal::app {

/// Throws DatasetError naming the file and the line for unreadable files and bad rows.
std::vector<Vec3> read_plain_xyz(const std::filesystem::path& file);
/// Writes "x_nT,y_nT,z_nT" rows in the shortest round-trip form (temporary file, then rename).
void write_plain_xyz(const std::filesystem::path& file, const std::vector<Vec3>& xyz_nT);

}  // namespace mgtcal::app
