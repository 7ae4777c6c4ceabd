#include "app/calibrate_inputs.hpp"

#include <stdexcept>

namespace mgtcal::app {

KnownField known_field(const FieldSource& source) {
  KnownField known;
  known.magnitude_nT = source.magnitude_nT;
  const bool any_site = source.latitude_deg || source.longitude_deg || source.height_m || !source.date.empty();
  if (!any_site) return known;
  if (!(source.latitude_deg && source.longitude_deg && source.height_m && !source.date.empty()))
    throw std::invalid_argument("a site needs all of --lat, --lon, --height and --date");
  const sim::Site site{*source.latitude_deg, *source.longitude_deg, *source.height_m};
  try {
    known.B_nav_nT = sim::GeomagneticModel(source.model).evaluate(site, sim::parse_decimal_year(source.date)).B_enu_nT;
  } catch (const std::exception& e) {
    throw std::invalid_argument(e.what());
  }
  return known;
}

nlohmann::json estimator_settings(const std::string& text, const std::string& flag) {
  if (text.empty()) return nullptr;
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(flag + " is not valid JSON: " + e.what());
  }
}

double plain_readings_magnitude_nT(const KnownField& known) {
  const auto F = known.magnitude();
  if (!F) throw std::invalid_argument("a plain x,y,z file needs --field-magnitude or a site and date");
  return *F;
}

IntrinsicData plain_intrinsic_data(const std::vector<Vec3>& raw_nT, double field_magnitude_nT) {
  IntrinsicData data;
  data.raw_nT = raw_nT;
  data.scalar_nT.assign(raw_nT.size(), field_magnitude_nT);
  return data;
}

}  // namespace mgtcal::app
