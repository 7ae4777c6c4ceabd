#pragma once
// Dataset files. A dataset is a folder:
//   dataset.yaml        header: format version, sensor positions, experiments and their files
//   <experiment>.csv    one row per sample, units in the column names
//   truth.json          optional: the injected errors and exact calibration (synthetic data)
// The format is documented in README.md ("Dataset format"). Numbers are written in the
// shortest form that reads back to the same double, so write -> read -> write is exact.
// Errors (unreadable file, missing column, bad value) throw DatasetError naming the file,
// the line and the problem.
#include <filesystem>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "core/dataset.hpp"

namespace mgtcal {

class DatasetError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

void write_dataset(const Dataset& dataset, const std::filesystem::path& folder);
Dataset read_dataset(const std::filesystem::path& folder);

/// Shortest round-trip text of a double ("nan" for NaN).
std::string format_double(double value);

/// Calibration as JSON: {"sensors": [{"Q": 3x3, "h": [3] (nT), "R_inter": 3x3}, ...],
/// "R_ins": 3x3}. Matrices are row-major nested lists; R_inter is R_array_sensor[v].
nlohmann::json to_json(const Calibration& calibration);
Calibration calibration_from_json(const nlohmann::json& j);
nlohmann::json to_json(const Truth& truth);
Truth truth_from_json(const nlohmann::json& j);
nlohmann::json matrix_to_json(const Mat3& m);
Mat3 matrix_from_json(const nlohmann::json& j);

}  // namespace mgtcal
