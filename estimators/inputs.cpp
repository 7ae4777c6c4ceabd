#include "estimators/inputs.hpp"

namespace mgtcal {

IntrinsicData intrinsic_data(const Experiment& experiment, std::size_t sensor) {
  IntrinsicData data;
  data.raw_nT.reserve(experiment.samples.size());
  data.scalar_nT.reserve(experiment.samples.size());
  for (const auto& s : experiment.samples) {
    data.raw_nT.push_back(s.raw_nT.at(sensor));
    data.scalar_nT.push_back(s.scalar_nT);
  }
  return data;
}

InterSensorData inter_sensor_data(const Experiment& experiment, const Calibration& c, std::size_t sensor) {
  InterSensorData data;
  for (const auto& s : experiment.samples) {
    data.B_reference_nT.push_back(c.intrinsic.at(0).apply(s.raw_nT.at(0)));
    data.B_sensor_nT.push_back(c.intrinsic.at(sensor).apply(s.raw_nT.at(sensor)));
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
  }
  return data;
}

}  // namespace mgtcal
