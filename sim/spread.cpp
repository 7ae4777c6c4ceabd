#include "sim/spread.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace mgtcal::sim {

namespace {
constexpr double kNormalBoundSd = 8.0;
}

double Spread::draw(RandomStream& rng) const {
  switch (kind) {
    case Kind::Fixed:
      rng.next_u64();
      rng.next_u64();
      return a;
    case Kind::Uniform: {
      const double u = rng.uniform01();
      rng.next_u64();
      return a + (b - a) * u;
    }
    case Kind::Normal:
      return a + b * rng.normal();
  }
  return a;
}

std::string Spread::validate() const {
  if (!std::isfinite(a) || !std::isfinite(b)) return to_string() + " has a non-finite parameter";
  if (kind == Kind::Uniform && a > b) return to_string() + " has lower bound above upper bound";
  if (kind == Kind::Normal && b < 0) return to_string() + " has a negative standard deviation";
  return {};
}

double Spread::lowest() const {
  switch (kind) {
    case Kind::Fixed:
      return a;
    case Kind::Uniform:
      return a;
    case Kind::Normal:
      return a - kNormalBoundSd * b;
  }
  return a;
}

double Spread::highest() const {
  switch (kind) {
    case Kind::Fixed:
      return a;
    case Kind::Uniform:
      return b;
    case Kind::Normal:
      return a + kNormalBoundSd * b;
  }
  return a;
}

std::string Spread::to_string() const {
  std::ostringstream out;
  switch (kind) {
    case Kind::Fixed:
      out << "fixed(" << a << ")";
      break;
    case Kind::Uniform:
      out << "uniform(" << a << ", " << b << ")";
      break;
    case Kind::Normal:
      out << "normal(" << a << ", " << b << ")";
      break;
  }
  return out.str();
}

std::string SensorSpread::validate(const std::string& name, std::size_t sensors) const {
  if (spreads.size() != 1 && spreads.size() != sensors) {
    return name + " has " + std::to_string(spreads.size()) + " entries; expected 1 (shared) or " +
           std::to_string(sensors) + " (one per sensor)";
  }
  for (std::size_t v = 0; v < spreads.size(); ++v) {
    const std::string problem = spreads[v].validate();
    if (!problem.empty()) return name + "[" + std::to_string(v) + "]: " + problem;
  }
  return {};
}

double SensorSpread::lowest() const {
  double lo = spreads.front().lowest();
  for (const auto& s : spreads) lo = std::min(lo, s.lowest());
  return lo;
}

double SensorSpread::highest() const {
  double hi = spreads.front().highest();
  for (const auto& s : spreads) hi = std::max(hi, s.highest());
  return hi;
}

Mat3 draw_small_rotation(const Spread& angle_deg, RandomStream& rng) {
  const double angle_rad = deg_to_rad(angle_deg.draw(rng));
  return so3_exp(angle_rad * rng.unit_vector());
}

}  // namespace mgtcal::sim
