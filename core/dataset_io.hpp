#pragma once
// Dataset files. A dataset is a folder:
//   dataset.yaml        header: format version, sensor positions, experiments and their files
//   <experiment>.csv    one row per sample, units in the column names
//   truth.json          optional: the injected errors and exact calibration (synthetic data)
// The format is documented in core/dataset_format.md. Numbers are written in the shortest form
// that reads back to the same double, so write -> read -> write is byte identical and samples,
// positions and calibrations come back bit for bit. The one exception: truth.json holds the
// intrinsic error angles in degrees, and degrees -> radians can land one ulp from the radians
// written (the file itself stays stable, and so do the values after their first trip).
// Errors (unreadable file, missing or unknown column, bad value, bad YAML or JSON) throw
// DatasetError, whose message starts "<file>:<line>: " (or "<file>: ") and names the problem.
#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "core/dataset.hpp"

namespace mgtcal {

class DatasetError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What read_dataset reads at most (core/input_file.hpp; a file beyond its limit is refused
/// before it is read whole). A table is read a line at a time into one Sample per row, 104 bytes
/// and 24 per sensor on the heap (some 220 bytes for the paper's four sensors), so the rows bound
/// a table's memory: about 0.22 GB at the limit for four sensors, 1.7 GB for 64.
constexpr std::size_t kMaxDatasetHeaderBytes = std::size_t{1} << 20;   ///< dataset.yaml, written by a person
constexpr std::size_t kMaxTruthBytes = std::size_t{16} << 20;          ///< truth.json: a few kB per sensor
constexpr std::size_t kMaxDatasetTableBytes = std::size_t{256} << 20;  ///< one experiment's CSV
constexpr std::size_t kMaxDatasetLineBytes = std::size_t{64} << 10;    ///< a row: 64 sensors take about 5 kB
/// Rows of one experiment's CSV: ten times a simulated experiment's largest (one row per pose),
/// three hours of a 100 Hz recording.
constexpr std::size_t kMaxDatasetRows = 1000000;
/// A calibration JSON file (apply's input), the report calibrate writes with it included.
constexpr std::size_t kMaxCalibrationBytes = std::size_t{64} << 20;

/// Writes the dataset's files into `folder` (created if needed). Throws DatasetError for a dataset
/// that cannot be written (no sensors, a bad experiment name), IoError (core/file_write.hpp)
/// when the file system fails.
void write_dataset(const Dataset& dataset, const std::filesystem::path& folder);
/// The names of the files write_dataset writes for `dataset`, in the order it writes them.
std::vector<std::string> written_file_names(const Dataset& dataset);
Dataset read_dataset(const std::filesystem::path& folder);
/// The files of the dataset in `folder`: the header, truth.json (whether or not this header
/// lists one: write_dataset puts it there) and each experiment's table, named as read_dataset
/// names them. Throws DatasetError as read_dataset does for a bad header.
std::vector<std::filesystem::path> dataset_files(const std::filesystem::path& folder);

/// Shortest round-trip text of a double ("nan" for NaN).
std::string format_double(double value);

/// JSON text as every reader here takes it: a syntax error, a number beyond a double's range and
/// a key given twice in one object (which nlohmann's parser lets the last one win silently) throw
/// DatasetError "<source>: <problem>", a duplicate named with its path: `duplicate key "Q" at
/// sensors[1].Q`.
nlohmann::json parse_json(std::string_view text, const std::string& source);

/// Calibration as JSON: {"sensors": [{"Q": 3x3, "h": [3] (nT), "R_inter": 3x3}, ...],
/// "R_ins": 3x3}. Matrices are row-major nested lists; R_inter is R_array_sensor[v]. Reading,
/// every key is required: an absent rotation is an error, never the identity (a calibration that
/// did not run a stage says so, see app/apply.hpp). JSON has no NaN: a NaN entry is written as null and null reads back as NaN. The readers
/// (*_from_json) throw DatasetError naming the key path, e.g. "calibration.sensors[1]: missing
/// key \"Q\"".
nlohmann::json to_json(const Calibration& calibration);
Calibration calibration_from_json(const nlohmann::json& j);
nlohmann::json to_json(const Truth& truth);
Truth truth_from_json(const nlohmann::json& j);
nlohmann::json matrix_to_json(const Mat3& m);
Mat3 matrix_from_json(const nlohmann::json& j);
/// JSON text for people: two-space indent, each list of numbers (a vector, a matrix row) on one
/// line, a final newline. Numbers keep nlohmann's round-trip form.
std::string json_text(const nlohmann::json& j);

}  // namespace mgtcal
