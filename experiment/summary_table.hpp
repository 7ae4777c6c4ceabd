#pragma once
// The short table `mgtcal run` prints: per stage and estimator, the error against the truth
// (RMSE pooled over sensors and axes: the root mean square of the per-sensor, per-axis RMSEs),
// its Cramer-Rao bound and efficiency, the failure rate, and the paper's metric on the
// calibration data; per pipeline, the errors after the whole calibration on each validation
// experiment.
#include <string>

#include "experiment/aggregate.hpp"
#include "sim/config.hpp"

namespace mgtcal::experiment {

/// `config` names the experiments (which are for calibration, which for validation).
std::string summary_table(const PointAccumulator& acc, const sim::SimConfig& config);

}  // namespace mgtcal::experiment
