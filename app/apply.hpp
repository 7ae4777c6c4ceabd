#pragma once
// Correcting readings with a calibration, shared by `mgtcal apply` and the Python module. These
// are edges: a problem throws std::invalid_argument with the message the command line prints
// after "apply: ". Every corrected reading must be finite (a Q or h too large for the readings
// overflows), else the apply_calibration functions throw, naming the reading and the keys.
#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/dataset.hpp"

namespace mgtcal::app {

/// A calibration JSON file (as `mgtcal calibrate` writes it; a key given twice is refused), read
/// by calibration_from_document.
Calibration read_calibration_file(const std::string& path, bool accept_identity = false,
                                  std::vector<std::string>* notices = nullptr);
/// The JSON document of a calibration file (at most kMaxCalibrationBytes; a key given twice is
/// refused), unchecked.
nlohmann::json read_calibration_document(const std::string& path);

/// What a calibration of a plain table recorded of the table: its x, y, z columns (the header's
/// names where it had them, else positions from 1; empty when it says nothing) and the unit of
/// the corrected readings ("unit": {"calibrated": ...}; nT when it says none, as a dataset's).
struct PlainLayout {
  std::vector<std::string> columns;
  std::string unit = "nT";
  std::string readings_unit;  ///< of the readings calibrated ("unit": {"readings": ...}; empty: not said)
};
PlainLayout plain_layout(const nlohmann::json& document);

/// A calibration from its JSON document; `source` names it in messages. A stage that failed (a
/// "status" other than Converged under its "stages" report) or holds nulls is refused, or with
/// accept_identity replaced by the identity; `notices` (if given) then gets a line for each. A
/// rotation that is absent is refused, unless its stage's report says it was not run
/// ("stages": {"ins": {"status": "NotRun"}}, as calibrate writes for a plain table): then it is
/// the identity, with a notice. Every R_inter and R_ins must be a rotation to 7 significant
/// digits and every Q well-conditioned (condition number at most 1/sqrt(epsilon), 6.7e7).
Calibration calibration_from_document(const nlohmann::json& document, const std::string& source,
                                      bool accept_identity = false, std::vector<std::string>* notices = nullptr);

/// The dataset with every reading corrected into `frame` ("array", "ins" or "nav"; nav needs
/// every sample's INS attitude). The truth is dropped: it described the raw readings' errors,
/// which are gone. `name` names the dataset in messages.
Dataset apply_calibration(const Calibration& calibration, Dataset dataset, const std::string& frame,
                          const std::string& name = "the dataset");
/// Throws unless plain readings can be corrected into `frame` with the calibration of `sensor`.
void check_plain_target(const Calibration& calibration, const std::string& frame, std::size_t sensor);
/// One sensor's plain readings corrected into `frame` ("array" or "ins": plain readings have no
/// attitudes) with the calibration of `sensor` (1-based).
std::vector<Vec3> apply_calibration(const Calibration& calibration, std::vector<Vec3> raw_nT, const std::string& frame,
                                    std::size_t sensor);

}  // namespace mgtcal::app
