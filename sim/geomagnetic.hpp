#pragma once
// Geomagnetic main-field models through GeographicLib::MagneticModel.
//
// The built-in model "wmm2025" comes from NOAA's WMM2025.COF (shipped in MGTCAL_DATA_DIR, the
// source tree's sim/data unless the environment variable of that name gives another folder). On
// first use it is converted to GeographicLib's format (a "<name>.wmm" metadata file and a binary
// "<name>.wmm.cof" coefficient file, see GeographicLib's magnetic.html) in a cache directory,
// <temp>/mgtcal-models, by writing temporary files and renaming them, so concurrent processes
// never see a half-written model. Any other name is looked up among the GeographicLib models
// installed in MagneticModel::DefaultMagneticPath() (igrf13, emm2017, ...).
//
// Components are east, north, up (the nav frame of core/frames.hpp), as GeographicLib returns
// them. Problems (unknown model, date or height outside the model's validity, unreadable
// coefficients) throw GeomagneticError naming the problem: these are edges of the program.
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "core/frames.hpp"

namespace GeographicLib {
class MagneticModel;
}

namespace mgtcal::sim {

/// The model cannot give the field: what is at fault, typed, so that a caller can point at the
/// input (a scenario's field.model, site or date) without reading the message.
class GeomagneticError : public std::runtime_error {
 public:
  enum class Cause {
    Model,   ///< the model: unknown, or its files unreadable
    Site,    ///< the site (latitude, longitude or height not finite or out of range)
    Date,    ///< outside the model's validity in time
    Height,  ///< outside the model's validity in height
  };
  explicit GeomagneticError(const std::string& message, Cause cause = Cause::Model)
      : std::runtime_error(message), cause_(cause) {}
  Cause cause() const { return cause_; }

 private:
  Cause cause_;
};

/// A place on the WGS-84 ellipsoid.
struct Site {
  double latitude_deg = 30.95;    ///< default: Yingcheng seismic station, Hubei (the paper's site)
  double longitude_deg = 113.55;  ///< default: Yingcheng, east positive
  double height_m = 50.0;         ///< default: about 50 m above the WGS-84 ellipsoid
  /// Empty if valid, otherwise the problem (latitude outside [-90, 90], non-finite values).
  std::string validate() const;
  /// "30.95 N, 113.55 E, 50 m".
  std::string to_string() const;
};

/// Decimal year from "2025.5" (a decimal year) or "YYYY-MM-DD" (year + (day of year - 1) /
/// days in that year, so 2025-01-01 is 2025.0). Throws std::invalid_argument naming the problem.
double parse_decimal_year(const std::string& text);

/// Everything a model says about the field at one place and time, with the secular variation.
struct GeomagneticElements {
  Vec3 B_enu_nT = Vec3::Zero();          ///< east, north, up
  Vec3 dB_enu_nT_per_yr = Vec3::Zero();  ///< secular variation of the components
  double H_nT = 0.0;                     ///< horizontal intensity
  double F_nT = 0.0;                     ///< total intensity
  double I_deg = 0.0;                    ///< inclination, positive down
  double D_deg = 0.0;                    ///< declination, positive east of north
  double dH_nT_per_yr = 0.0;
  double dF_nT_per_yr = 0.0;
  double dI_deg_per_yr = 0.0;
  double dD_deg_per_yr = 0.0;
};

/// A loaded model. Immutable, const-callable, cheap to copy (the model is shared).
class GeomagneticModel {
 public:
  static constexpr const char* kBuiltinName = "wmm2025";

  /// Loads `name` (see the file comment). Throws GeomagneticError if it is unknown or unreadable.
  explicit GeomagneticModel(const std::string& name = kBuiltinName);

  /// The field at `site` at `decimal_year`. Throws GeomagneticError if the date or the height
  /// is outside the model's validity.
  GeomagneticElements evaluate(const Site& site, double decimal_year) const;

  const std::string& name() const { return name_; }
  std::string description() const;
  double min_year() const;
  double max_year() const;
  double min_height_m() const;
  double max_height_m() const;

 private:
  std::string name_;
  std::shared_ptr<const GeographicLib::MagneticModel> model_;
};

/// Writes the GeographicLib model `<stem>.wmm` and `<stem>.wmm.cof` into `folder` from a NOAA
/// WMM coefficient file (lines "n m g h g_dot h_dot" after a header "epoch name date", ended by
/// a line of 9s). Files appear atomically (temporary file, then rename). Throws GeomagneticError.
void convert_wmm_cof(const std::filesystem::path& cof_file, const std::filesystem::path& folder,
                     const std::string& stem, const std::string& model_name);

}  // namespace mgtcal::sim
