#pragma once
// The whole calibration: stage 1 on the intrinsic experiment (each sensor), stage 2 on the
// inter-sensor experiment with stage 1 applied, stage 3 on the INS experiment with stages 1
// and 2 applied. One chosen estimator per stage.
#include <optional>
#include <vector>

#include "core/dataset.hpp"
#include "estimators/registry.hpp"

namespace mgtcal {

struct PipelineChoice {
  IntrinsicEstimator intrinsic;
  InterSensorEstimator inter_sensor;
  InsEstimator ins;
  /// Set: the staged answer is the start of the joint estimate, which replaces it.
  std::optional<JointEstimator> joint;
};

struct PipelineResult {
  Calibration calibration;                       ///< stages that failed leave their part at identity
  std::vector<IntrinsicResult> intrinsic;        ///< per sensor
  std::vector<InterSensorOutcome> inter_sensor;  ///< per sensor; [0] is the reference (identity, Converged)
  RotationResult ins;
  /// The joint solve's summary, when the choice has one.
  std::optional<SolveSummary> joint;
  /// True when every stage's every solve is usable; with a joint solve, when it is.
  bool usable() const;
};

/// What is known of the field at the calibration site apart from the data (a geomagnetic model,
/// a survey): the nav-frame vector goes to the stage-3 estimators that use it; the magnitude
/// (|B_nav_nT| when only the vector is given) stands in for missing scalar-reference readings.
struct KnownField {
  std::optional<Vec3> B_nav_nT;
  std::optional<double> magnitude_nT;
  std::optional<double> magnitude() const;
};

/// Stage 1's data for one sensor, missing scalar readings filled from the known magnitude.
IntrinsicData intrinsic_data(const Experiment& experiment, std::size_t sensor, const KnownField& known);

/// Which samples stage 1 fits: the intrinsic experiment's (the paper's chain), or those of every
/// calibration experiment (intrinsic, inter-sensor, INS alignment) pooled, with their scalar
/// readings: the data the joint estimate sees, for a staged chain that differs from it only in
/// the model.
enum class StageOneData { Intrinsic, Pooled };

/// Stage 1's data for one sensor from `which` experiments of the dataset (intrinsic_data of each,
/// in dataset order), missing scalar readings filled from the known magnitude; empty when the
/// dataset has none of them.
IntrinsicData stage_one_data(const Dataset& dataset, std::size_t sensor, const KnownField& known, StageOneData which);

/// Stage 1 of `estimator` on each sensor's data (stage_one_data with the known field); BadInput
/// for every sensor when the dataset has no intrinsic experiment.
std::vector<IntrinsicResult> run_intrinsic(const Dataset& dataset, const IntrinsicEstimator& estimator,
                                           const KnownField& known = {}, StageOneData which = StageOneData::Intrinsic);

/// The pipeline from stage 1's results per sensor (choice.intrinsic's, run_intrinsic): stages 2
/// and 3 and, with choice.joint, the joint estimate, which starts from the staged calibration
/// (stages that failed at identity) and replaces it when usable.
PipelineResult run_pipeline(const Dataset& dataset, std::vector<IntrinsicResult> intrinsic,
                            const PipelineChoice& choice, const KnownField& known = {});
/// The whole pipeline: run_intrinsic, then the above.
PipelineResult run_pipeline(const Dataset& dataset, const PipelineChoice& choice, const KnownField& known = {});

}  // namespace mgtcal
