#pragma once
// Error parameters of a simulation: each one a fixed value or a distribution, drawn once per
// trial from the trial's random stream.
#include <cstddef>
#include <string>
#include <vector>

#include "sim/random.hpp"

namespace mgtcal::sim {

/// A fixed value, a uniform distribution on [a, b] or a normal distribution (mean a, sd b).
struct Spread {
  enum class Kind { Fixed, Uniform, Normal };
  Kind kind = Kind::Fixed;  ///< default: fixed 0
  double a = 0.0;           ///< Fixed: the value; Uniform: lower bound; Normal: mean
  double b = 0.0;           ///< Fixed: unused; Uniform: upper bound; Normal: standard deviation

  static Spread fixed(double value) { return {Kind::Fixed, value, 0.0}; }
  static Spread uniform(double lo, double hi) { return {Kind::Uniform, lo, hi}; }
  static Spread normal(double mean, double sd) { return {Kind::Normal, mean, sd}; }

  /// One draw. Always consumes two words of the stream, whatever the kind, so that changing one
  /// parameter's distribution does not shift the draws of the others.
  double draw(RandomStream& rng) const;
  /// Empty if valid, otherwise what is wrong (non-finite, a > b for uniform, sd < 0).
  std::string validate() const;
  /// Bounds every draw falls in: exact for fixed and uniform; mean -/+ 8 sd for normal (a draw
  /// falls outside with probability about 1e-15).
  double lowest() const;
  double highest() const;
  /// "fixed(v)", "uniform(a, b)" or "normal(mean, sd)".
  std::string to_string() const;
};

/// One Spread shared by every sensor (each sensor draws from it independently) or one per sensor.
struct SensorSpread {
  std::vector<Spread> spreads{Spread{}};  ///< size 1 (shared) or the sensor count

  SensorSpread() = default;
  SensorSpread(const Spread& shared) : spreads{shared} {}  // NOLINT: implicit, reads as a default
  explicit SensorSpread(std::vector<Spread> per_sensor) : spreads(std::move(per_sensor)) {}

  const Spread& operator[](std::size_t sensor) const { return spreads.size() == 1 ? spreads[0] : spreads[sensor]; }
  /// Empty if valid for `sensors` sensors, otherwise the problem (`name` prefixes the message).
  std::string validate(const std::string& name, std::size_t sensors) const;
  /// Bounds over all sensors' spreads.
  double lowest() const;
  double highest() const;
};

/// A rotation by an angle drawn from `angle_deg` about an axis uniform on the sphere: the
/// convention for every misalignment in mgtcal's simulator (four words of the stream).
Mat3 draw_small_rotation(const Spread& angle_deg, RandomStream& rng);

}  // namespace mgtcal::sim
