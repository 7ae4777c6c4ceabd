#include "estimators/time_series.hpp"

#include "core/dataset.hpp"

#include <algorithm>
#include <cmath>

namespace mgtcal::time_series {

Segments segments(const std::vector<int>& sweep) {
  Segments out;
  out.rows = sweep.size();
  for (std::size_t i = 0; i < sweep.size(); ++i) {
    if (i == 0 || sweep[i] != sweep[i - 1]) out.begin.push_back(i);
  }
  return out;
}

std::string time_problem(const std::vector<double>& time_s, const Segments& segments) {
  if (time_s.size() != segments.rows)
    return "time_s has " + std::to_string(time_s.size()) + " stamps for " + std::to_string(segments.rows) + " rows";
  for (std::size_t i = 0; i < time_s.size(); ++i) {
    if (!std::isfinite(time_s[i])) return "time_s[" + std::to_string(i) + "] is not finite";
  }
  for (std::size_t s = 0; s < segments.begin.size(); ++s) {
    for (std::size_t i = segments.begin[s] + 1; i < segments.end(s); ++i) {
      if (!(time_s[i] > time_s[i - 1]))
        return "time_s[" + std::to_string(i) + "] does not increase within its sweep (" + std::to_string(time_s[i]) +
               " after " + std::to_string(time_s[i - 1]) + ")";
    }
  }
  return {};
}

namespace {

/// difference(values[before], values[after]) / (t_after - t_before) at each row, its neighbours
/// within its segment (itself at a segment's ends), zero in a segment of one row.
template <class Value, class Difference>
std::vector<Vec3> central_differences(const std::vector<Value>& values, const std::vector<double>& time_s,
                                      const Segments& segments, const Difference& difference) {
  std::vector<Vec3> rate(values.size(), Vec3::Zero());
  for (std::size_t s = 0; s < segments.begin.size(); ++s) {
    const std::size_t first = segments.begin[s], last = segments.end(s) - 1;
    if (first == last) continue;
    for (std::size_t i = first; i <= last; ++i) {
      const std::size_t before = i == first ? i : i - 1, after = i == last ? i : i + 1;
      rate[i] = difference(values[before], values[after]) / (time_s[after] - time_s[before]);
    }
  }
  return rate;
}

}  // namespace

std::vector<Vec3> rate_of_change(const std::vector<Vec3>& values, const std::vector<double>& time_s,
                                 const Segments& segments) {
  return central_differences(values, time_s, segments, [](const Vec3& a, const Vec3& b) { return Vec3(b - a); });
}

std::vector<Vec3> body_rate_rad_s(const std::vector<Mat3>& C, const std::vector<double>& time_s,
                                  const Segments& segments) {
  return central_differences(C, time_s, segments,
                             [](const Mat3& a, const Mat3& b) { return so3_log(a.transpose() * b); });
}

double largest_step_deg(const std::vector<Vec3>& values, const Segments& segments) {
  double largest = 0.0;
  for (std::size_t s = 0; s < segments.begin.size(); ++s) {
    for (std::size_t i = segments.begin[s] + 1; i < segments.end(s); ++i) {
      const double angle = std::atan2(values[i].cross(values[i - 1]).norm(), values[i].dot(values[i - 1]));
      largest = std::max(largest, rad_to_deg(angle));
    }
  }
  return largest;
}

double median_interval_s(const std::vector<double>& time_s, const Segments& segments) {
  std::vector<double> intervals;
  for (std::size_t s = 0; s < segments.begin.size(); ++s) {
    for (std::size_t i = segments.begin[s] + 1; i < segments.end(s); ++i)
      intervals.push_back(time_s[i] - time_s[i - 1]);
  }
  if (intervals.empty()) return kNaN;
  const auto middle = intervals.begin() + static_cast<std::ptrdiff_t>(intervals.size() / 2);
  std::nth_element(intervals.begin(), middle, intervals.end());
  return *middle;
}

namespace {

/// Each signal less its segment's mean.
std::vector<double> centred(const std::vector<double>& signal, const Segments& segments) {
  std::vector<double> out(signal);
  for (std::size_t s = 0; s < segments.begin.size(); ++s) {
    const std::size_t first = segments.begin[s], end = segments.end(s);
    double mean = 0.0;
    for (std::size_t i = first; i < end; ++i) mean += signal[i] / static_cast<double>(end - first);
    for (std::size_t i = first; i < end; ++i) out[i] -= mean;
  }
  return out;
}

/// sum over pairs (i, i + lag) inside one segment of a_i b_(i+lag), normalised by the two
/// signals' norms over those pairs.
double correlation_at(const std::vector<double>& a, const std::vector<double>& b, const Segments& segments, long lag) {
  double ab = 0.0, aa = 0.0, bb = 0.0;
  for (std::size_t s = 0; s < segments.begin.size(); ++s) {
    const long first = static_cast<long>(segments.begin[s]), end = static_cast<long>(segments.end(s));
    for (long i = std::max(first, first - lag); i < std::min(end, end - lag); ++i) {
      const double x = a[static_cast<std::size_t>(i)], y = b[static_cast<std::size_t>(i + lag)];
      ab += x * y;
      aa += x * x;
      bb += y * y;
    }
  }
  return aa > 0.0 && bb > 0.0 ? ab / std::sqrt(aa * bb) : 0.0;
}

}  // namespace

Correlation best_delay(const std::vector<double>& early, const std::vector<double>& late, const Segments& segments,
                       double interval_s, double max_lag_s) {
  const std::vector<double> a = centred(early, segments), b = centred(late, segments);
  const long max_lag = static_cast<long>(std::ceil(max_lag_s / interval_s));
  std::vector<double> c;
  for (long lag = -max_lag; lag <= max_lag; ++lag) c.push_back(correlation_at(a, b, segments, lag));
  const std::size_t peak = static_cast<std::size_t>(std::max_element(c.begin(), c.end()) - c.begin());
  Correlation out;
  out.peak = c[peak];
  if (!(out.peak > 0.0)) return out;
  double offset = 0.0;  // the parabola's vertex, in intervals from the peak
  if (peak > 0 && peak + 1 < c.size()) {
    const double curvature = c[peak - 1] - 2.0 * c[peak] + c[peak + 1];
    if (curvature < 0.0) offset = 0.5 * (c[peak - 1] - c[peak + 1]) / curvature;
  }
  out.delay_s = (static_cast<double>(static_cast<long>(peak) - max_lag) + offset) * interval_s;
  return out;
}

}  // namespace mgtcal::time_series
