#include "sim/environment.hpp"

#include <cmath>
#include <sstream>

#include <GeographicLib/LocalCartesian.hpp>

namespace mgtcal::sim {

namespace {
// mu0 / (4 pi) = 1e-7 T m / A, times 1e9 nT / T.
constexpr double kMu0Over4Pi_nT_m3_per_Am2 = 100.0;
constexpr double kSecondsPerHour = 3600.0;
}  // namespace

Vec3 TimeVariation::at(double time_s) const {
  const double t_h = time_s / kSecondsPerHour;
  const double angle = 2.0 * kPi * t_h / diurnal_period_h;
  Vec3 diurnal;
  for (int i = 0; i < 3; ++i) diurnal(i) = diurnal_amplitude_nT(i) * std::sin(angle + deg_to_rad(diurnal_phase_deg(i)));
  return drift_nT_per_h * t_h + diurnal;
}

std::string TimeVariation::validate() const {
  if (!drift_nT_per_h.allFinite()) return "time_variation.drift_nT_per_h is not finite";
  if (!diurnal_amplitude_nT.allFinite()) return "time_variation.diurnal_amplitude_nT is not finite";
  if (!diurnal_phase_deg.allFinite()) return "time_variation.diurnal_phase_deg is not finite";
  if (!(std::isfinite(diurnal_period_h) && diurnal_period_h > 0)) return "time_variation.diurnal_period_h must be > 0";
  return {};
}

BackgroundField::BackgroundField(const Vec3& B_nav_nT, const TimeVariation& variation, std::string description)
    : B_nav_nT_(B_nav_nT), variation_(variation), description_(std::move(description)) {}

BackgroundField BackgroundField::from_model(const GeomagneticModel& model, const Site& site, double decimal_year,
                                            const TimeVariation& variation) {
  std::ostringstream description;
  description << model.name() << " at " << site.to_string() << ", decimal year " << decimal_year;
  return BackgroundField(model.evaluate(site, decimal_year).B_enu_nT, variation, description.str());
}

Vec3 local_enu_m(const Site& origin, double latitude_deg, double longitude_deg, double height_m) {
  const GeographicLib::LocalCartesian enu(origin.latitude_deg, origin.longitude_deg, origin.height_m);
  Vec3 p;
  enu.Forward(latitude_deg, longitude_deg, height_m, p.x(), p.y(), p.z());
  return p;
}

Dipole dipole_at_geodetic(const Site& origin, double latitude_deg, double longitude_deg, double height_m,
                          const Vec3& moment_nav_Am2) {
  return Dipole{local_enu_m(origin, latitude_deg, longitude_deg, height_m), moment_nav_Am2};
}

Vec3 dipole_field_nT(const Dipole& dipole, const Vec3& point_nav_m) {
  // B = mu0/(4 pi) (3 r (m . r) / |r|^5 - m / |r|^3)
  const Vec3 r = point_nav_m - dipole.position_nav_m;
  const Vec3& m = dipole.moment_nav_Am2;
  const double r2 = r.squaredNorm();
  const double inv_r3 = 1.0 / (r2 * std::sqrt(r2));
  return kMu0Over4Pi_nT_m3_per_Am2 * inv_r3 * (3.0 * m.dot(r) / r2 * r - m);
}

Mat3 dipole_gradient_nT_per_m(const Dipole& dipole, const Vec3& point_nav_m) {
  // G(i, j) = dB_j/dx_i = mu0/(4 pi) [3 (m_i r_j + r_i m_j + (m . r) delta_ij) / |r|^5
  //                                    - 15 (m . r) r_i r_j / |r|^7]
  const Vec3 r = point_nav_m - dipole.position_nav_m;
  const Vec3& m = dipole.moment_nav_Am2;
  const double r2 = r.squaredNorm();
  const double inv_r5 = 1.0 / (r2 * r2 * std::sqrt(r2));
  const double mr = m.dot(r);
  const Mat3 G =
      3.0 * (m * r.transpose() + r * m.transpose() + mr * Mat3::Identity()) - (15.0 * mr / r2) * (r * r.transpose());
  return kMu0Over4Pi_nT_m3_per_Am2 * inv_r5 * G;
}

MagneticEnvironment::MagneticEnvironment(BackgroundField background, std::vector<Dipole> dipoles)
    : background_(std::move(background)), dipoles_(std::move(dipoles)) {}

Vec3 MagneticEnvironment::field_nav_nT(const Vec3& position_nav_m, double time_s) const {
  return field_nav_nT(position_nav_m, background_.at(time_s));
}

Vec3 MagneticEnvironment::field_nav_nT(const Vec3& position_nav_m, const Vec3& B_background_nav_nT) const {
  return B_background_nav_nT + anomaly_field_nT(position_nav_m);
}

Vec3 MagneticEnvironment::anomaly_field_nT(const Vec3& position_nav_m) const {
  Vec3 B = Vec3::Zero();
  for (const auto& d : dipoles_) B += dipole_field_nT(d, position_nav_m);
  return B;
}

Mat3 MagneticEnvironment::gradient_nav_nT_per_m(const Vec3& position_nav_m) const {
  Mat3 G = Mat3::Zero();
  for (const auto& d : dipoles_) G += dipole_gradient_nT_per_m(d, position_nav_m);
  return G;
}

}  // namespace mgtcal::sim
