#include "estimators/stage1/refinement.hpp"

#include "estimators/stage1/design.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace mgtcal::stage1 {

IntrinsicResult finish_refinement(Eigen::VectorXd x, SolveSummary summary, double unit_nT,
                                  const Eigen::MatrixXd& jacobian, const std::vector<Vec3>& raw_nT,
                                  const std::vector<double>& F_nT, const ConditioningLimits& limits, ModelOrder model) {
  IntrinsicResult result;
  canonical_signs(&x, &summary.covariance);
  result.params = to_params(x, unit_nT);
  summary.initial_cost *= unit_nT * unit_nT;
  summary.final_cost *= unit_nT * unit_nT;
  if (summary.covariance.has_value()) {
    ParameterVector to_nT = ParameterVector::Ones();
    to_nT.tail<3>().setConstant(unit_nT);
    *summary.covariance = to_nT.asDiagonal() * *summary.covariance * to_nT.asDiagonal();
  }
  const int directions = static_cast<int>(jacobian.cols());
  summary.condition_number = condition(scaled_singular_values(jacobian, directions), directions);
  if (summary.status != Status::Converged) {
    // An iteration limit or a stall leaves the last iterate, which is an estimate (judged, to say
    // what the data lack); a refused start is none.
    const Status stopped = summary.status;
    result.summary = std::move(summary);
    if (stopped == Status::NotConverged) {
      const FitVerdict v = judge(result.params, raw_nT, F_nT, model, limits, &result);
      result.summary.status = stopped;
      if (v.status == Status::Converged) result.advice = "raise max_iterations or start from another estimator";
    }
    return result;
  }
  result.summary = std::move(summary);
  judge(result.params, raw_nT, F_nT, model, limits, &result);
  return result;
}

// ---------------------------------------------------------------------------------------------
// Robust fitting

std::string OutlierRejection::validate() const {
  if (outlier_rounds < 0) return "outlier_rounds must be zero (off) or positive";
  if (!(outlier_threshold > 0.0)) return "outlier_threshold must be positive";
  return {};
}

void OutlierRejection::read(OptionReader& reader) {
  reader.read("outlier_rounds", &outlier_rounds);
  reader.read("outlier_threshold", &outlier_threshold);
}

double gaussian_outlier_threshold(std::size_t samples, double false_alarm) {
  const double tail = false_alarm / static_cast<double>(std::max<std::size_t>(samples, 1));
  // erfc falls monotonically; bisection to the last bit of [0, 40] (erfc(40 / sqrt 2) underflows).
  double low = 0.0, high = 40.0;
  while (high - low > 4 * std::numeric_limits<double>::epsilon() * high) {
    const double mid = 0.5 * (low + high);
    (std::erfc(mid / std::sqrt(2.0)) > tail ? low : high) = mid;
  }
  return 0.5 * (low + high);
}

namespace {

double median(std::vector<double> values) {
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  if (values.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(values.begin(), mid));
}

IntrinsicData subset(const IntrinsicData& data, const std::vector<bool>& keep) {
  IntrinsicData out;
  for (std::size_t i = 0; i < keep.size(); ++i) {
    if (!keep[i]) continue;
    out.raw_nT.push_back(data.raw_nT[i]);
    if (i < data.scalar_nT.size()) out.scalar_nT.push_back(data.scalar_nT[i]);
  }
  return out;
}

/// Inliers of the current fit: within threshold robust deviations of the inliers' median residual.
std::vector<bool> inliers(const std::vector<double>& residual, const std::vector<bool>& current,
                          const std::vector<double>& F_nT, double threshold, double* limit_nT) {
  std::vector<double> kept, deviation;
  for (std::size_t i = 0; i < residual.size(); ++i)
    if (current[i]) kept.push_back(residual[i]);
  const double centre = median(kept);
  for (double r : kept) deviation.push_back(std::abs(r - centre));
  const double F_mean = std::accumulate(F_nT.begin(), F_nT.end(), 0.0) / static_cast<double>(F_nT.size());
  const double limit =
      std::max(threshold * 1.4826 * median(deviation), std::sqrt(std::numeric_limits<double>::epsilon()) * F_mean);
  *limit_nT = limit;
  std::vector<bool> keep(residual.size());
  for (std::size_t i = 0; i < residual.size(); ++i) keep[i] = std::abs(residual[i] - centre) <= limit;
  return keep;
}

}  // namespace

IntrinsicResult fit_rejecting_outliers(const IntrinsicData& data, const std::vector<double>& F_nT,
                                       const OutlierRejection& rejection, std::size_t min_samples,
                                       const std::function<IntrinsicResult(const IntrinsicData&)>& fit) {
  IntrinsicResult result = fit(data);
  const IntrinsicResult first = result;
  std::vector<bool> keep(data.raw_nT.size(), true);
  double limit_nT = kNaN;
  std::string stop;
  int refits = 0;
  for (; refits < rejection.outlier_rounds && result.estimated; ++refits) {
    double next_limit_nT = kNaN;
    const std::vector<bool> next = inliers(magnitude_residuals(result.params, data.raw_nT, F_nT), keep, F_nT,
                                           rejection.outlier_threshold, &next_limit_nT);
    if (next == keep) break;
    if (static_cast<std::size_t>(std::count(next.begin(), next.end(), true)) < min_samples) {
      stop = ", stopped: a refit would have too few samples";
      break;
    }
    IntrinsicResult refit = fit(subset(data, next));
    if (!refit.estimated || (result.summary.usable() && !refit.summary.usable())) {
      stop = ", stopped: a refit failed (" + refit.summary.reason + ")";
      break;
    }
    result = std::move(refit);
    keep = next;
    limit_nT = next_limit_nT;
  }
  // Rows that a fit which is not usable calls outliers are not shown to be: without a usable
  // refit, the fit of all the rows stands, and its verdict says what the recording lacks.
  if (refits > 0 && !result.summary.usable()) {
    result = first;
    keep.assign(keep.size(), true);
    stop = ", stopped: no refit without the outliers was usable, so none is left out";
    refits = 0;
  }
  result.summary.iterations += refits;
  if (!result.summary.usable() && result.advice.empty()) result.advice = advice_without_fit(data.raw_nT);
  if (rejection.outlier_rounds > 0) {
    for (std::size_t i = 0; i < keep.size(); ++i)
      if (!keep[i]) result.rejected.push_back(i);
    result.rejection_limit_nT = limit_nT;
    result.summary.reason +=
        "; outlier rejection left out " + std::to_string(result.rejected.size()) + " of " +
        std::to_string(keep.size()) + " samples" +
        (result.rejected.empty() ? "" : " (residual farther than " + format(limit_nT) + " nT from the median)") + stop;
  }
  return result;
}

IntrinsicResult estimate(const std::string& name, const IntrinsicData& data, const std::string& problem,
                         FieldSource source, double field_magnitude_nT, const OutlierRejection& rejection,
                         std::size_t min_samples, const Fit& fit) {
  const Stopwatch clock;
  IntrinsicResult result;
  std::vector<double> F;
  if (!problem.empty()) {
    result = failure(Status::BadInput, problem);
  } else if (check_raw(data, min_samples, &result.summary) &&
             reference_magnitudes(data, source, field_magnitude_nT, &F, &result.summary)) {
    result = fit_rejecting_outliers(data, F, rejection, min_samples, [&](const IntrinsicData& d) {
      std::vector<double> F_d;
      SolveSummary unused;  // the magnitudes were checked on all the data
      reference_magnitudes(d, source, field_magnitude_nT, &F_d, &unused);
      return fit(d, F_d);
    });
  }
  result.summary.reason = name + ": " + result.summary.reason;
  result.summary.wall_time_s = clock.seconds();
  return result;
}

}  // namespace mgtcal::stage1
