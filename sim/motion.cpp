#include "sim/motion.hpp"

#include <cmath>

namespace mgtcal::sim {

namespace {

constexpr int kHeadings = 4;

bool positive(double x) { return std::isfinite(x) && x > 0.0; }

std::string check_kind(const ContinuousMotion& m) {
  return positive(m.rate_deg_per_s) ? std::string() : "rate_deg_per_s must be > 0";
}

std::string check_kind(const TumbleMotion& m) {
  if (!positive(m.rms_rate_deg_per_s)) return "rms_rate_deg_per_s must be > 0";
  if (!positive(m.bandwidth_Hz)) return "bandwidth_Hz must be > 0";
  return {};
}

std::string check_kind(const ManoeuvreMotion& m) {
  // Beyond 80 deg of pitch the INS angles near their gimbal lock (core/frames.hpp).
  if (!(std::abs(m.roll_amplitude_deg) <= 80.0)) return "roll_amplitude_deg must be in [-80, 80]";
  if (!(std::abs(m.pitch_amplitude_deg) <= 80.0)) return "pitch_amplitude_deg must be in [-80, 80]";
  if (!(std::abs(m.yaw_amplitude_deg) <= 80.0)) return "yaw_amplitude_deg must be in [-80, 80]";
  if (!positive(m.roll_period_s)) return "roll_period_s must be > 0";
  if (!positive(m.pitch_period_s)) return "pitch_period_s must be > 0";
  if (!positive(m.yaw_period_s)) return "yaw_period_s must be > 0";
  if (m.cycles < 1) return "cycles must be >= 1";
  if (!positive(m.turn_s)) return "turn_s must be > 0";
  if (!(std::isfinite(m.speed_m_per_s) && m.speed_m_per_s >= 0.0)) return "speed_m_per_s must be >= 0";
  if (!std::isfinite(m.track_azimuth_deg)) return "track_azimuth_deg is not finite";
  return {};
}

}  // namespace

double ManoeuvreMotion::duration_s() const {
  return kHeadings * cycles * (roll_period_s + pitch_period_s + yaw_period_s) + (kHeadings - 1) * turn_s;
}

std::string motion_kind_name(const MotionKind& kind) {
  switch (kind.index()) {
    case 0:
      return "continuous";
    case 1:
      return "tumble";
    default:
      return "manoeuvres";
  }
}

double MotionPlan::duration() const {
  if (const auto* m = std::get_if<ManoeuvreMotion>(&kind)) return m->duration_s();
  return duration_s;
}

std::size_t MotionPlan::sample_count() const {
  const double n = std::floor(duration() * sample_rate_Hz);
  return std::isfinite(n) && n >= 0.0 ? static_cast<std::size_t>(n) : 0;
}

std::string MotionPlan::validate() const {
  const std::string problem = std::visit([](const auto& m) { return check_kind(m); }, kind);
  if (!problem.empty()) return "motion." + problem;
  if (!positive(sample_rate_Hz)) return "motion.sample_rate_Hz must be > 0";
  if (!positive(duration())) return "motion.duration_s must be > 0";
  if (sample_count() < 2) return "motion has fewer than two samples (duration_s times sample_rate_Hz)";
  return {};
}

}  // namespace mgtcal::sim
