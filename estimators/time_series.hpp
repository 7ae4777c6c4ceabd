#pragma once
// The rows of a moving experiment as a time series, for the estimators of time offsets (stage 2's
// fluxgate skew, stage 3's INS latency), which need each sample's neighbours in time.
//
// A record is cut into segments, the maximal runs of consecutive rows of one sweep (a continuous
// turn's axis, a manoeuvre's heading): nothing is differentiated or interpolated across a
// segment's end, where the motion may jump (a continuous plan remounts the table between axes).
// Within a segment the time stamps must increase strictly. The rows must be a continuous record:
// static poses, held until the readings settle, carry no time offset, and their neighbours are
// too far apart to interpolate between (each estimator bounds the step between rows).
#include <cstddef>
#include <string>
#include <vector>

#include "core/frames.hpp"

namespace mgtcal::time_series {

/// Segments of rows: segment s is rows [begin[s], begin[s + 1]) (the last one ends at the rows'
/// count).
struct Segments {
  std::vector<std::size_t> begin;
  std::size_t rows = 0;
  std::size_t end(std::size_t s) const { return s + 1 < begin.size() ? begin[s + 1] : rows; }
};
Segments segments(const std::vector<int>& sweep);

/// "" if time_s holds `rows` finite stamps increasing strictly within each segment; else why not
/// (naming the row).
std::string time_problem(const std::vector<double>& time_s, const Segments& segments);

/// dv/dt at each row, central differences within its segment (one-sided at its ends, zero in a
/// segment of one row). Second order in the sample interval inside a segment.
std::vector<Vec3> rate_of_change(const std::vector<Vec3>& values, const std::vector<double>& time_s,
                                 const Segments& segments);

/// The body rate w (rad/s, in the rotated frame: dC/dt = C [w]x) at each row of a rotation series,
/// log(C_(i-1)^T C_(i+1)) / (t_(i+1) - t_(i-1)) within its segment (one-sided at its ends, zero in
/// a segment of one row); exact for a constant rate about a fixed axis.
std::vector<Vec3> body_rate_rad_s(const std::vector<Mat3>& C, const std::vector<double>& time_s,
                                  const Segments& segments);

/// The largest angle (deg) between the directions of consecutive vectors within a segment.
double largest_step_deg(const std::vector<Vec3>& values, const Segments& segments);

/// The median of the intervals between consecutive rows within segments (s); NaN if none.
double median_interval_s(const std::vector<double>& time_s, const Segments& segments);

/// The delay d at which `late` best repeats `early` (late(t) ~ early(t - d)), by the normalised
/// cross-correlation of the two signals (each less its segment's mean) over the lags of whole
/// intervals up to max_lag_s, refined to a fraction of the interval by the parabola through the
/// peak and its neighbours: the start Kalibr takes for a time offset. Both signals are sampled at
/// the same rows, `interval_s` apart.
struct Correlation {
  double delay_s = 0.0;
  double peak = 0.0;  ///< the normalised correlation at the best whole lag, in [-1, 1]; 0 if a signal is flat
};
Correlation best_delay(const std::vector<double>& early, const std::vector<double>& late, const Segments& segments,
                       double interval_s, double max_lag_s);

}  // namespace mgtcal::time_series
