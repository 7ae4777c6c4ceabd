#pragma once
// What every estimator returns, in the manner of ceres::Solver::Summary: why the solve
// stopped and whether its answer is usable.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/dataset.hpp"

namespace mgtcal {

enum class Status {
  Converged,            ///< usable
  NotConverged,         ///< iteration limit or solver failure; the answer is the last iterate
  IllConditioned,       ///< the data determine the parameters poorly (condition number too large)
  Unobservable,         ///< a direction of the parameters is not constrained by the data
  NotPositiveDefinite,  ///< a fitted quadric is not an ellipsoid, so no Q exists
  TooFewSamples,        ///< fewer usable samples than the method needs
  BadInput,             ///< NaN, mismatched sizes, invalid options
};
std::string to_string(Status status);

struct SolveSummary {
  Status status = Status::BadInput;
  std::string reason;  ///< human-readable, says why the solve stopped
  int iterations = 0;
  double initial_cost = kNaN;  ///< objective at the start, in the objective's own units
  double final_cost = kNaN;
  double wall_time_s = 0.0;
  double condition_number = kNaN;             ///< of the design matrix or Jacobian, where the method has one
  std::optional<Eigen::MatrixXd> covariance;  ///< of the estimated parameters, where available
  bool usable() const { return status == Status::Converged; }
};

/// Stage 1 result for one sensor.
struct IntrinsicResult {
  IntrinsicParams params;
  SolveSummary summary;
  /// params hold a fit, usable or not; false: the method produced none (params are the identity).
  bool estimated = false;
  std::string advice;                 ///< when not usable: what to do next
  std::vector<std::size_t> rejected;  ///< samples outlier rejection left out (indices into the data)
  double rejection_limit_nT = kNaN;   ///< their residual's distance from the median exceeded this
  /// Gyro-aided methods (estimators/motion/): the sensor's rotation to the INS frame, B_ins =
  /// R_ins_sensor Q (Bm - h), and the gyro bias (rad/s) they estimate with it.
  std::optional<Mat3> R_ins_sensor;
  std::optional<Vec3> gyro_bias_rad_s;
};

/// Stage 2 (R_array_sensor for one sensor) or stage 3 (R_ins_array) result.
/// Covariance, where given, is of the rotation vector of a small rotation on the left of R (rad^2),
/// followed, for an estimator that fits a time offset, by that offset (s^2): 4 x 4.
struct RotationResult {
  Mat3 R = Mat3::Identity();
  SolveSummary summary;
  /// The time offset fitted with R, where the estimator fits one: stage 2's skew of the sensor
  /// after sensor 1, stage 3's latency of the INS attitude after the array's readings (s).
  std::optional<double> time_offset_s;
};

}  // namespace mgtcal
