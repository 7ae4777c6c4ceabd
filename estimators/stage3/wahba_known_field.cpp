#include "estimators/stage3/wahba_known_field.hpp"

#include <chrono>

#include "estimators/stage2/rotation_fit.hpp"

namespace mgtcal::wahba_known_field {

std::string Options::validate() const {
  if (std::string problem = rotation_fit::ProcrustesOptions{rank_tolerance, max_condition_number}.validate();
      !problem.empty())
    return problem;
  return observability.validate();
}

void Options::read(OptionReader& reader) {
  reader.read("rank_tolerance", &rank_tolerance);
  reader.read("max_condition_number", &max_condition_number);
  observability.read(reader);
}

RotationResult estimate(const InsData& data, const Options& options) {
  const auto start = std::chrono::steady_clock::now();
  if (auto failed = observability::early_failure(data, options, observability::Needs::TwoFieldDirections, 2))
    return *failed;
  const std::vector<Mat3> C = observability::ins_rotations(data);
  std::vector<Vec3> B_ins(C.size());
  for (std::size_t i = 0; i < C.size(); ++i) B_ins[i] = C[i].transpose() * *data.B_nav_nT;
  RotationResult result =
      rotation_fit::procrustes_fit(data.B_array_nT, B_ins, {options.rank_tolerance, options.max_condition_number});
  result.summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace mgtcal::wahba_known_field
