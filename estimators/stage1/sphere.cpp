#include "estimators/stage1/sphere.hpp"

namespace mgtcal::sphere {

IntrinsicResult estimate(const IntrinsicData& data, const Options& options) {
  return stage1::estimate_lower_order(data, stage1::ModelOrder::Sphere, options, "sphere");
}

}  // namespace mgtcal::sphere
