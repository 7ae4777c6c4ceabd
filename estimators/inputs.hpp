#pragma once
// The data each stage's estimators see, extracted from a dataset's experiments. Estimators work
// on these (real or simulated), never on the simulator.
#include <optional>
#include <vector>

#include "core/dataset.hpp"

namespace mgtcal {

/// Stage 1, one sensor: raw readings and the scalar reference at the same poses, and for a
/// moving recording the sensor's time stamps and the gyro rates (what estimators/motion/ uses).
struct IntrinsicData {
  std::vector<Vec3> raw_nT;
  std::vector<double> scalar_nT;  ///< same length as raw_nT; NaN where absent
  std::vector<double> time_s;     ///< the sensor's own stamp of each reading (s)
  std::vector<Vec3> gyro_rad_s;   ///< INS-frame rates at each reading; empty without a gyro
  /// The sweep of each reading: the rig is remounted between sweeps (a turntable's axes), so
  /// consecutive readings of different sweeps are no interval of one motion.
  std::vector<int> sweep;
};
IntrinsicData intrinsic_data(const Experiment& experiment, std::size_t sensor);

/// Stage 2, one sensor v >= 2 against sensor 1: both already corrected for intrinsic errors.
/// Objective (17): sum over samples of ||R B_sensor - B_reference||^2.
struct InterSensorData {
  std::vector<Vec3> B_reference_nT;  ///< sensor 1, its own (= array) frame
  std::vector<Vec3> B_sensor_nT;     ///< sensor v, its own frame
  std::vector<double> time_s;        ///< each sample's time stamp (the skew estimator's; the others ignore it)
  std::vector<int> sweep;            ///< each sample's sweep, which cuts a moving record (time_series.hpp)
};
InterSensorData inter_sensor_data(const Experiment& experiment, const Calibration& intrinsic_only, std::size_t sensor);

/// Stage 2, `integrated` estimator, one sensor v >= 2: sensor 1 calibrated, sensor v raw.
/// Model: B_reference = M (raw_sensor - o), a general linear map and offset.
struct IntegratedData {
  std::vector<Vec3> B_reference_nT;  ///< sensor 1, intrinsic calibration applied (array frame)
  std::vector<Vec3> raw_sensor_nT;   ///< sensor v, raw reading
};
IntegratedData integrated_data(const Experiment& experiment, const Calibration& intrinsic_only, std::size_t sensor);

/// Stage 3: array-frame readings (stages 1 and 2 applied) with the INS attitude at each sample.
struct InsData {
  std::vector<Vec3> B_array_nT;         ///< field in the array frame (mean of sensors or sensor 1)
  std::vector<InsAttitudeDeg> ins_deg;  ///< INS-reported attitude
  std::vector<int> sweep;               ///< single-axis sweep index of each sample
  std::vector<double> time_s;           ///< each sample's time stamp (the latency estimator's; the others ignore it)
  std::vector<Vec3> gyro_ins_rad_s;     ///< the INS's gyro rates at each sample; empty unless every sample has them
  std::optional<Vec3> B_nav_nT;         ///< the navigation-frame field where known (a model)
};
/// Uses the mean over sensors of the array-frame readings, which cancels a linear gradient.
InsData ins_data(const Experiment& experiment, const Calibration& stages_1_and_2);

}  // namespace mgtcal
