#pragma once
// Correcting readings with a calibration, shared by `mgtcal apply` and the Python module. These
// are edges: a problem throws std::invalid_argument with the message the command line prints
// after "apply: ".
#include <cstddef>
#include <string>
#include <vector>

#include "core/dataset.hpp"

namespace mgtcal::app {

/// A calibration JSON file (as `mgtcal calibrate` writes it). A stage that failed (a "status"
/// other than Converged under its "stages" report) or holds nulls is refused, or with
/// accept_identity replaced by the identity; `notices` (if given) then gets a line for each.
Calibration read_calibration_file(const std::string& path, bool accept_identity = false,
                                  std::vector<std::string>* notices = nullptr);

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
