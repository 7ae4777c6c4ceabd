#pragma once
// The magnetic environment of a simulated experiment, in the nav frame (ENU, metres from the
// site): a uniform background field with slow time variation, plus magnetic dipole anomalies.
#include <string>
#include <vector>

#include "core/frames.hpp"
#include "sim/geomagnetic.hpp"

namespace mgtcal::sim {

/// Slow variation of the background field, seen alike by the fluxgates and the scalar reference:
///   dB(t) = drift * t_h + A .* sin(2 pi t_h / period + phase),  t_h = time_s / 3600
/// per ENU axis. At t = 0 the diurnal term is A .* sin(phase).
struct TimeVariation {
  Vec3 drift_nT_per_h = Vec3::Zero();        ///< linear drift per ENU axis; default none
  Vec3 diurnal_amplitude_nT = Vec3::Zero();  ///< per ENU axis; default none
  Vec3 diurnal_phase_deg = Vec3::Zero();     ///< phase at time 0 per ENU axis; default 0
  double diurnal_period_h = 24.0;            ///< default one solar day

  Vec3 at(double time_s) const;
  /// Empty if valid, otherwise the field at fault (non-finite, period <= 0).
  std::string validate() const;
};

/// The background field at the site: evaluated once (from a geomagnetic model or given), then
/// varied in time by a TimeVariation. Immutable.
class BackgroundField {
 public:
  /// An explicit field, ENU nT.
  explicit BackgroundField(const Vec3& B_nav_nT, const TimeVariation& variation = {},
                           std::string description = "explicit background field");
  /// The model's field at `site` and `decimal_year`. Throws GeomagneticError (see GeomagneticModel).
  static BackgroundField from_model(const GeomagneticModel& model, const Site& site, double decimal_year,
                                    const TimeVariation& variation = {});

  /// B_background(t) = B_nav + variation(t).
  Vec3 at(double time_s) const { return B_nav_nT_ + variation_.at(time_s); }
  /// The evaluated field without the time variation.
  const Vec3& B_nav_nT() const { return B_nav_nT_; }
  const TimeVariation& variation() const { return variation_; }
  /// Where it came from: site, date and model, or "explicit ...".
  const std::string& description() const { return description_; }

 private:
  Vec3 B_nav_nT_;
  TimeVariation variation_;
  std::string description_;
};

/// A point magnetic dipole.
struct Dipole {
  Vec3 position_nav_m = Vec3::Zero();  ///< ENU metres from the site
  Vec3 moment_nav_Am2 = Vec3::Zero();  ///< ENU, A m^2
};

/// ENU position (metres) of a geodetic point relative to `origin`, through
/// GeographicLib::LocalCartesian with the origin at the site.
Vec3 local_enu_m(const Site& origin, double latitude_deg, double longitude_deg, double height_m);
/// A dipole placed by latitude, longitude and height, moment in ENU.
Dipole dipole_at_geodetic(const Site& origin, double latitude_deg, double longitude_deg, double height_m,
                          const Vec3& moment_nav_Am2);

/// Dipole field at `point` (nT): with r = point - position,
///   B = mu0 / (4 pi) (3 r (m . r) / |r|^5 - m / |r|^3),  mu0 / (4 pi) = 100 nT m^3 / (A m^2).
/// Undefined at r = 0 (SimConfig::validate keeps sensors away from dipoles).
Vec3 dipole_field_nT(const Dipole& dipole, const Vec3& point_nav_m);
/// Its gradient tensor G(i, j) = dB_j / dx_i (nT/m): differentiating the field above,
///   G = mu0 / (4 pi) [3 (m r^T + r m^T + (m . r) I) / |r|^5 - 15 (m . r) r r^T / |r|^7],
/// symmetric and traceless.
Mat3 dipole_gradient_nT_per_m(const Dipole& dipole, const Vec3& point_nav_m);

/// Background plus anomalies. Immutable and const-callable from any thread.
class MagneticEnvironment {
 public:
  MagneticEnvironment(BackgroundField background, std::vector<Dipole> dipoles);

  /// B_nav(p, t) = B_background(t) + anomaly_field_nT(p).
  Vec3 field_nav_nT(const Vec3& position_nav_m, double time_s) const;
  /// The same with B_background(t) = background().at(t) given, for several points at one time.
  Vec3 field_nav_nT(const Vec3& position_nav_m, const Vec3& B_background_nav_nT) const;
  /// sum_k B_dipole_k(p).
  Vec3 anomaly_field_nT(const Vec3& position_nav_m) const;
  /// G_nav(p) = sum_k G_dipole_k(p): the background is uniform in space. In a frame rotated by
  /// C_nav_frame, G_frame = C_nav_frame^T G_nav C_nav_frame.
  Mat3 gradient_nav_nT_per_m(const Vec3& position_nav_m) const;

  const BackgroundField& background() const { return background_; }
  const std::vector<Dipole>& dipoles() const { return dipoles_; }

 private:
  BackgroundField background_;
  std::vector<Dipole> dipoles_;
};

}  // namespace mgtcal::sim
