#pragma once
// Above the verdict (verdict.hpp): the finish of an iterative stage-1 solve, iterative outlier
// rejection, and the estimate() that every stage-1 method shares around its fit.
#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimators/inputs.hpp"
#include "estimators/options_reader.hpp"
#include "estimators/result.hpp"
#include "estimators/solver/least_squares.hpp"
#include "estimators/stage1/parameters.hpp"
#include "estimators/stage1/verdict.hpp"

namespace mgtcal::stage1 {

/// The answer of an iterative solve of a stage-1 model from x (in units of unit_nT), converted to
/// nT (parameters, costs, covariance): signs made canonical, the status of the back-end unless it
/// converged (the last iterate is still stored as the estimate), then stage1::judge on the full
/// `model` (x, covariance: the nine parameters, those the model fixes included).
/// summary.condition_number: that of the column-scaled Jacobian at the answer (its columns are
/// the model's own parameters).
IntrinsicResult finish_refinement(Eigen::VectorXd x, SolveSummary summary, double unit_nT,
                                  const Eigen::MatrixXd& jacobian, const std::vector<Vec3>& raw_nT,
                                  const std::vector<double>& F_nT, const ConditioningLimits& limits, ModelOrder model);

/// Minimises a nine-parameter stage-1 model (offsets and residuals in model.unit_nT) from start
/// through the shared back-end.
template <class Model>
IntrinsicResult refine(const Model& model, const IntrinsicParams& start, const SolverOptions& solver,
                       const ConditioningLimits& limits, const std::vector<Vec3>& raw_nT,
                       const std::vector<double>& F_nT) {
  Eigen::VectorXd x = to_vector(start, model.unit_nT);
  SolveSummary summary = minimize(model, solver, &x);
  return finish_refinement(x, std::move(summary), model.unit_nT, linearize(model, x, solver).jacobian, raw_nT, F_nT,
                           limits, ModelOrder::Full);
}

// ---------------------------------------------------------------------------------------------
// Robust fitting

/// Iterative outlier rejection for every stage-1 estimator: after each fit, a sample whose total-field
/// residual |Q (Bm - h)| - F lies farther than `outlier_threshold` robust standard deviations
/// (1.4826 * median absolute deviation) from the median is left out of the next fit; every
/// sample is re-tested each round, so one wrongly rejected can return. It stops after
/// `outlier_rounds` refits, when the set stops changing, or when a refit would have too few
/// samples. Residuals below sqrt(eps) * F are treated as rounding, never as outliers. A refit
/// replaces the fit when it is usable or the fit was not (spikes can make the first fit fail).
struct OutlierRejection {
  int outlier_rounds = 0;  ///< refits; 0 (default) turns rejection off
  /// In robust standard deviations. 3.5: a Gaussian sample exceeds it with probability 4.7e-4,
  /// so a clean 36-pose set loses a sample in under 2% of rounds.
  double outlier_threshold = 3.5;
  std::string validate() const;
  void read(OptionReader& reader);  ///< keys "outlier_rounds", "outlier_threshold"
};

/// The threshold, in standard deviations, that one of `samples` Gaussian residuals exceeds with
/// probability `false_alarm` in all (Chauvenet's rule with a Bonferroni bound: the two-sided
/// tail erfc(t / sqrt 2) = false_alarm / samples). A residual beyond it is evidence of a heavier
/// tail than the noise's rather than the noise's own extreme: 4.6 for 2000 samples at 1 %.
double gaussian_outlier_threshold(std::size_t samples, double false_alarm);

/// Runs fit on all samples, then refits without the outliers as configured. F_nT: the field
/// magnitude of every sample of data. min_samples: fewest samples fit accepts. The result's
/// iterations are the kept fit's own (its solver's; 1 for a closed form) plus one per accepted
/// refit; its `rejected` lists the samples the kept fit left out and `rejection_limit_nT` the
/// residual distance from the median beyond which they were.
IntrinsicResult fit_rejecting_outliers(const IntrinsicData& data, const std::vector<double>& F_nT,
                                       const OutlierRejection& rejection, std::size_t min_samples,
                                       const std::function<IntrinsicResult(const IntrinsicData&)>& fit);

/// A stage-1 method's fit of a sample set given the field magnitude of each of its samples.
using Fit = std::function<IntrinsicResult(const IntrinsicData& data, const std::vector<double>& F_nT)>;

/// The estimate() every stage-1 method shares around its fit: BadInput for an options `problem`
/// (their validate()), then at least min_samples finite readings (check_raw) and the field
/// magnitudes from `source` (reference_magnitudes, field_magnitude_nT for Option), then `fit`
/// with outlier rejection as `rejection` says (fit_rejecting_outliers), each sample set with its
/// own magnitudes. Every reason begins with the estimator's `name`; wall_time_s is the whole
/// call's.
IntrinsicResult estimate(const std::string& name, const IntrinsicData& data, const std::string& problem,
                         FieldSource source, double field_magnitude_nT, const OutlierRejection& rejection,
                         std::size_t min_samples, const Fit& fit);

/// Wall-clock time since construction, for SolveSummary::wall_time_s.
class Stopwatch {
 public:
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace mgtcal::stage1
