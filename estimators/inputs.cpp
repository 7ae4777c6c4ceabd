#include "estimators/inputs.hpp"

#include <algorithm>

namespace mgtcal {

IntrinsicData intrinsic_data(const Experiment& experiment, std::size_t sensor) {
  IntrinsicData data;
  data.raw_nT.reserve(experiment.samples.size());
  data.scalar_nT.reserve(experiment.samples.size());
  const bool gyro =
      !experiment.samples.empty() && std::all_of(experiment.samples.begin(), experiment.samples.end(),
                                                 [](const Sample& s) { return s.gyro_ins_rad_s.has_value(); });
  for (const auto& s : experiment.samples) {
    data.raw_nT.push_back(s.raw_nT.at(sensor));
    data.scalar_nT.push_back(s.scalar_nT);
    data.time_s.push_back(s.sensor_time_s.empty() ? s.time_s : s.sensor_time_s.at(sensor));
    if (gyro) data.gyro_rad_s.push_back(*s.gyro_ins_rad_s);
    data.sweep.push_back(s.sweep);
  }
  return data;
}

InterSensorData inter_sensor_data(const Experiment& experiment, const Calibration& c, std::size_t sensor) {
  InterSensorData data;
  for (const auto& s : experiment.samples) {
    data.B_reference_nT.push_back(c.intrinsic.at(0).apply(s.raw_nT.at(0)));
    data.B_sensor_nT.push_back(c.intrinsic.at(sensor).apply(s.raw_nT.at(sensor)));
    data.time_s.push_back(s.time_s);
    data.sweep.push_back(s.sweep);
  }
  return data;
}

IntegratedData integrated_data(const Experiment& experiment, const Calibration& c, std::size_t sensor) {
  IntegratedData data;
  for (const auto& s : experiment.samples) {
    data.B_reference_nT.push_back(c.intrinsic.at(0).apply(s.raw_nT.at(0)));
    data.raw_sensor_nT.push_back(s.raw_nT.at(sensor));
  }
  return data;
}

InsData ins_data(const Experiment& experiment, const Calibration& c) {
  InsData data;
  for (const auto& s : experiment.samples) {
    data.B_array_nT.push_back(c.array_mean(s.raw_nT));
    data.ins_deg.push_back(s.ins_deg);
    data.sweep.push_back(s.sweep);
    data.time_s.push_back(s.time_s);
    if (s.gyro_ins_rad_s) data.gyro_ins_rad_s.push_back(*s.gyro_ins_rad_s);
  }
  if (data.gyro_ins_rad_s.size() != data.B_array_nT.size()) data.gyro_ins_rad_s.clear();
  return data;
}

}  // namespace mgtcal
