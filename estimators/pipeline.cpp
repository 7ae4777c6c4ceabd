#include "estimators/pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace mgtcal {
namespace {

SolveSummary missing_experiment(ExperimentKind kind) {
  SolveSummary s;
  s.status = Status::BadInput;
  s.reason = "the dataset has no " + to_string(kind) + " experiment";
  return s;
}

void run_inter_sensor(const Dataset& dataset, const InterSensorEstimator& estimator, PipelineResult* out) {
  const std::size_t sensors = dataset.geometry.sensor_count();
  const Experiment* experiment = dataset.find(ExperimentKind::InterSensor);
  InterSensorOutcome reference;
  reference.summary.status = Status::Converged;
  reference.summary.reason = "sensor 1 defines the array frame";
  out->inter_sensor.push_back(reference);
  const Calibration intrinsic_only = out->calibration;
  for (std::size_t v = 1; v < sensors; ++v) {
    InterSensorOutcome r;
    if (experiment == nullptr) {
      r.summary = missing_experiment(ExperimentKind::InterSensor);
    } else {
      r = estimator.estimate(*experiment, intrinsic_only, v);
    }
    if (r.summary.usable()) {
      out->calibration.R_array_sensor[v] = r.R_array_sensor;
      if (r.replaces_intrinsic) out->calibration.intrinsic[v] = *r.replaces_intrinsic;
    }
    out->inter_sensor.push_back(r);
  }
}

void run_ins(const Dataset& dataset, const InsEstimator& estimator, const KnownField& known, PipelineResult* out) {
  const Experiment* experiment = dataset.find(ExperimentKind::InsAlignment);
  if (experiment == nullptr) {
    out->ins.summary = missing_experiment(ExperimentKind::InsAlignment);
    return;
  }
  InsData data = ins_data(*experiment, out->calibration);
  data.B_nav_nT = known.B_nav_nT;
  out->ins = estimator.estimate(data);
  if (out->ins.summary.usable()) out->calibration.R_ins_array = out->ins.R;
}

}  // namespace

std::optional<double> KnownField::magnitude() const {
  if (magnitude_nT) return magnitude_nT;
  if (B_nav_nT) return B_nav_nT->norm();
  return std::nullopt;
}

IntrinsicData intrinsic_data(const Experiment& experiment, std::size_t sensor, const KnownField& known) {
  IntrinsicData data = intrinsic_data(experiment, sensor);
  if (const auto F = known.magnitude()) {
    for (double& s : data.scalar_nT) {
      if (std::isnan(s)) s = *F;
    }
  }
  return data;
}

IntrinsicData stage_one_data(const Dataset& dataset, std::size_t sensor, const KnownField& known, StageOneData which) {
  if (which == StageOneData::Intrinsic) {
    const Experiment* own = dataset.find(ExperimentKind::Intrinsic);
    return own != nullptr ? intrinsic_data(*own, sensor, known) : IntrinsicData{};
  }
  // Each experiment's sweeps get numbers of their own: readings of two experiments are no interval
  // of one motion. Gyro rates only where every pooled experiment has them.
  IntrinsicData out;
  bool gyro = true;
  for (const Experiment& e : dataset.experiments) {
    if (e.kind == ExperimentKind::Validation) continue;
    const IntrinsicData one = intrinsic_data(e, sensor, known);
    const int first_sweep = out.sweep.empty() ? 0 : *std::max_element(out.sweep.begin(), out.sweep.end()) + 1;
    out.raw_nT.insert(out.raw_nT.end(), one.raw_nT.begin(), one.raw_nT.end());
    out.scalar_nT.insert(out.scalar_nT.end(), one.scalar_nT.begin(), one.scalar_nT.end());
    out.time_s.insert(out.time_s.end(), one.time_s.begin(), one.time_s.end());
    for (int w : one.sweep) out.sweep.push_back(first_sweep + w);
    gyro = gyro && one.gyro_rad_s.size() == one.raw_nT.size();
    out.gyro_rad_s.insert(out.gyro_rad_s.end(), one.gyro_rad_s.begin(), one.gyro_rad_s.end());
  }
  if (!gyro) out.gyro_rad_s.clear();
  return out;
}

bool PipelineResult::usable() const {
  if (joint) return joint->usable();
  const auto ok = [](const auto& r) { return r.summary.usable(); };
  return std::all_of(intrinsic.begin(), intrinsic.end(), ok) &&
         std::all_of(inter_sensor.begin(), inter_sensor.end(), ok) && ins.summary.usable();
}

std::vector<IntrinsicResult> run_intrinsic(const Dataset& dataset, const IntrinsicEstimator& estimator,
                                           const KnownField& known, StageOneData which) {
  const bool missing = dataset.find(ExperimentKind::Intrinsic) == nullptr;
  std::vector<IntrinsicResult> out(dataset.geometry.sensor_count());
  for (std::size_t v = 0; v < out.size(); ++v) {
    if (missing) {
      out[v].summary = missing_experiment(ExperimentKind::Intrinsic);
    } else {
      out[v] = estimator.estimate(stage_one_data(dataset, v, known, which));
    }
  }
  return out;
}

PipelineResult run_pipeline(const Dataset& dataset, std::vector<IntrinsicResult> intrinsic,
                            const PipelineChoice& choice, const KnownField& known) {
  PipelineResult out;
  out.calibration = Calibration::identity(dataset.geometry.sensor_count());
  out.intrinsic = std::move(intrinsic);
  for (std::size_t v = 0; v < out.intrinsic.size(); ++v) {
    if (out.intrinsic[v].summary.usable()) out.calibration.intrinsic[v] = out.intrinsic[v].params;
  }
  run_inter_sensor(dataset, choice.inter_sensor, &out);
  run_ins(dataset, choice.ins, known, &out);
  if (choice.joint) {
    const joint::Result r = choice.joint->estimate(joint::data(dataset, out.calibration));
    out.joint = r.summary;
    if (r.summary.usable()) out.calibration = r.calibration;
  }
  return out;
}

PipelineResult run_pipeline(const Dataset& dataset, const PipelineChoice& choice, const KnownField& known) {
  return run_pipeline(dataset, run_intrinsic(dataset, choice.intrinsic, known), choice, known);
}

}  // namespace mgtcal
