#pragma once
// Offsets and one scale factor: F_i = s |Bm_i - h| + e_i (stage1/lower_order.hpp), the model of
// the simplest compass calibrations. Two rotation axes, or a cap of the sphere wide enough,
// determine it where the nine parameters of eq. (8) are not.
#include "estimators/stage1/lower_order.hpp"

namespace mgtcal::sphere {

using Options = stage1::LowerOrderOptions;

IntrinsicResult estimate(const IntrinsicData& data, const Options& options = {});

}  // namespace mgtcal::sphere
