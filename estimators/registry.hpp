#pragma once
// Names -> estimators, so that scenario files and the command line select them by name.
// Each entry wraps an estimator's pure estimate() with its Options read from JSON settings
// (unknown keys are errors). Making an estimator is an edge and throws std::invalid_argument;
// running one never throws.
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "estimators/inputs.hpp"
#include "estimators/joint/joint.hpp"
#include "estimators/result.hpp"

namespace mgtcal {

/// Stage 2 outcome for one sensor: a rotation, or (for `integrated`) a general linear model
/// that replaces the sensor's intrinsic calibration and leaves R_array_sensor = I.
struct InterSensorOutcome {
  Mat3 R_array_sensor = Mat3::Identity();
  std::optional<IntrinsicParams> replaces_intrinsic;
  SolveSummary summary;
};

struct IntrinsicEstimator {
  using Fn = std::function<IntrinsicResult(const IntrinsicData&)>;
  using StartedFn = std::function<IntrinsicResult(const IntrinsicData&, const IntrinsicResult& start)>;
  std::string name;  ///< the registry name (a scenario may relabel a configured variant)
  Fn estimate;
  /// The registry name when made with no settings (its defaults), else empty.
  std::string defaults_of;
  /// For an estimator started from another's answer (ml) whose start runs at that estimator's
  /// defaults: its registry name, and estimate given its answer on the same data (the same
  /// result as estimate, the start not computed again). Empty and null otherwise.
  std::string start;
  StartedFn estimate_from_start;
};

/// The answers of the stage-1 estimators run so far on one sensor's data, so that one started
/// from another's answer (IntrinsicEstimator::start) is handed it instead of computing it again.
/// A scorer running several estimators on the same data makes one per sensor.
class IntrinsicStarts {
 public:
  /// Keeps the answers of the estimators that one of `estimators` starts from.
  explicit IntrinsicStarts(const std::vector<IntrinsicEstimator>& estimators);
  /// e's answer on data: e.estimate_from_start from a kept start, else e.estimate.
  IntrinsicResult estimate(const IntrinsicEstimator& e, const IntrinsicData& data) const;
  /// The time the kept start of e took (0 if e has none kept): e's own time leaves it out.
  double start_time_s(const IntrinsicEstimator& e) const;
  /// Keeps e's answer on the data and the time it took, if another estimator starts from it.
  void keep(const IntrinsicEstimator& e, const IntrinsicResult& r, double time_s);

 private:
  struct Kept {
    IntrinsicResult result;
    double time_s = 0.0;
  };
  const Kept* kept_start(const IntrinsicEstimator& e) const;
  std::vector<std::string> wanted_;   ///< registry names some estimator starts from
  std::map<std::string, Kept> kept_;  ///< by registry name
};

struct InterSensorEstimator {
  /// Sensor v (>= 1, zero-based) of the experiment against sensor 0, given stage 1's calibration.
  using Fn = std::function<InterSensorOutcome(const Experiment&, const Calibration& intrinsic_only, std::size_t sensor)>;
  std::string name;
  Fn estimate;
};

struct InsEstimator {
  using Fn = std::function<RotationResult(const InsData&)>;
  std::string name;
  Fn estimate;
};

/// The whole calibration at once from a staged start (estimators/joint/joint.hpp).
struct JointEstimator {
  using Fn = std::function<joint::Result(const joint::Data&)>;
  std::string name;
  Fn estimate;
};

std::vector<std::string> intrinsic_estimator_names();
std::vector<std::string> inter_sensor_estimator_names();
std::vector<std::string> ins_estimator_names();
std::vector<std::string> joint_estimator_names();

/// `settings` are the estimator's options by field name (null for the defaults).
IntrinsicEstimator make_intrinsic_estimator(const std::string& name, const nlohmann::json& settings = {});
InterSensorEstimator make_inter_sensor_estimator(const std::string& name, const nlohmann::json& settings = {});
InsEstimator make_ins_estimator(const std::string& name, const nlohmann::json& settings = {});
/// "joint" is the one name.
JointEstimator make_joint_estimator(const std::string& name, const nlohmann::json& settings = {});

}  // namespace mgtcal
