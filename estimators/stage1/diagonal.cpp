#include "estimators/stage1/diagonal.hpp"

namespace mgtcal::diagonal {

IntrinsicResult estimate(const IntrinsicData& data, const Options& options) {
  return stage1::estimate_lower_order(data, stage1::ModelOrder::Diagonal, options, "diagonal");
}

}  // namespace mgtcal::diagonal
