#include "estimators/stage3/wahba_known_field.hpp"

#include <chrono>

#include "estimators/stage2/rotation_fit.hpp"

namespace mgtcal::wahba_known_field {

std::string Options::validate() const {
  if (std::string problem = ProcrustesOptions::validate(); !problem.empty()) return problem;
  return observability.validate();
}

void Options::read(OptionReader& reader) {
  ProcrustesOptions::read(reader);
  observability.read(reader);
}

RotationResult estimate(const InsData& data, const Options& options) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<Mat3> C = observability::ins_rotations(data);
  if (auto failed = observability::early_failure(data, C, options, observability::Needs::TwoFieldDirections, 2))
    return *failed;
  std::vector<Vec3> B_ins(C.size());
  for (std::size_t i = 0; i < C.size(); ++i) B_ins[i] = C[i].transpose() * *data.B_nav_nT;
  RotationResult result = rotation_fit::procrustes_fit(data.B_array_nT, B_ins, options);
  result.summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace mgtcal::wahba_known_field
