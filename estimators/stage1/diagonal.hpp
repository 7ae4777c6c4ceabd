#pragma once
// Offsets and three scale factors: F_i = |diag(s1, s2, s3) (Bm_i - h)| + e_i
// (stage1/lower_order.hpp), axes taken as orthogonal. Two rotation axes determine it where the
// nine parameters of eq. (8) are not.
#include "estimators/stage1/lower_order.hpp"

namespace mgtcal::diagonal {

using Options = stage1::LowerOrderOptions;

IntrinsicResult estimate(const IntrinsicData& data, const Options& options = {});

}  // namespace mgtcal::diagonal
