#pragma once
// What `calibrate` takes besides the data, shared by the command line and the Python module:
// the known field (a magnitude, or a site and date for the geomagnetic model), the estimators'
// settings as JSON text, and one sensor's plain readings as a stage-1 experiment. These are
// edges: a problem throws std::invalid_argument with the message the command line prints after
// "calibrate: ".
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "estimators/pipeline.hpp"
#include "sim/geomagnetic.hpp"

namespace mgtcal::app {

struct FieldSource {
  std::optional<double> magnitude_nT;                           ///< default unset
  std::optional<double> latitude_deg, longitude_deg, height_m;  ///< the site; default unset
  std::string date;                                             ///< decimal year or YYYY-MM-DD; default empty (no site)
  std::string model = sim::GeomagneticModel::kBuiltinName;
};

/// The magnitude as given and, with a whole site and date, the model's field vector there.
KnownField known_field(const FieldSource& source);

/// An estimator's settings (null for empty text); `flag` names where the text came from.
nlohmann::json estimator_settings(const std::string& text, const std::string& flag);

/// The field magnitude that stands in for the scalar reference of plain readings, which have none.
double plain_readings_magnitude_nT(const KnownField& known);
/// One sensor's plain readings as stage-1 data, each sample's scalar reading `field_magnitude_nT`.
IntrinsicData plain_intrinsic_data(const std::vector<Vec3>& raw_nT, double field_magnitude_nT);

}  // namespace mgtcal::app
