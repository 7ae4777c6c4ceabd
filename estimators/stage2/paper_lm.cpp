#include "estimators/stage2/paper_lm.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "estimators/stage2/kabsch.hpp"
#include "estimators/stage2/rotation_fit.hpp"

namespace mgtcal::paper_lm {

Objective17::Objective17(const InterSensorData& data)
    : data_(data),
      scale_nT_(rotation_fit::rms_norm(data.B_sensor_nT)),
      weight_(std::sqrt(2.0 / static_cast<double>(data.B_sensor_nT.size())) / scale_nT_) {
  for (std::size_t s = 0; s < data.B_sensor_nT.size(); ++s) {
    for (int k = 0; k < 3; ++k) {
      coordinates_[static_cast<std::size_t>(k)].push_back(data.B_sensor_nT[s](k));
      coordinates_[static_cast<std::size_t>(k) + 3].push_back(data.B_reference_nT[s](k));
    }
  }
}

namespace {

/// terms[j] = 1/2 ||w (R B_v - B_1)||^2 of block first + j, j < count, from the coordinates (B_v's
/// x, y, z, then B_1's). The blocks are independent, so the compiler evaluates several at once:
/// two per SSE2 instruction, four in the AVX2 clone, which the loader picks where the CPU has it.
/// Each lane does the same operations in the same order and neither clone contracts them (no
/// FMA), so both give the same bits.
__attribute__((target_clones("avx2", "default"))) void block_terms(
    const Mat3& R, double w, const std::array<std::vector<double>, 6>& coordinates, std::size_t first,
    std::size_t count, double* terms) {
  const auto& [x, y, z, x1, y1, z1] = coordinates;
  for (std::size_t j = 0; j < count; ++j) {
    const std::size_t s = first + j;
    const double r0 = w * (rotated(R, 0, x[s], y[s], z[s]) - x1[s]);
    const double r1 = w * (rotated(R, 1, x[s], y[s], z[s]) - y1[s]);
    const double r2 = w * (rotated(R, 2, x[s], y[s], z[s]) - z1[s]);
    terms[j] = 0.5 * ((r0 * r0 + r1 * r1) + r2 * r2);
  }
}

}  // namespace

double Objective17::half_squared_sum(const Point& p) const {
  // A chunk of blocks' terms at a time, then their sum in block order; the chunk on the stack,
  // so that an evaluation allocates nothing.
  constexpr std::size_t kChunk = 64;
  std::array<double, kChunk> terms;
  double cost = 0.0;
  const std::size_t blocks = coordinates_[0].size();
  for (std::size_t first = 0; first < blocks; first += kChunk) {
    const std::size_t count = std::min(kChunk, blocks - first);
    block_terms(p.R, weight_, coordinates_, first, count, terms.data());
    for (std::size_t j = 0; j < count; ++j) cost += terms[j];
  }
  return cost;
}

std::string Options::validate() const {
  if (std::string problem = solver.validate(); !problem.empty()) return problem;
  return ProcrustesOptions::validate();
}

void Options::read(OptionReader& reader) {
  reader.read(&solver);
  reader.read("start_from_kabsch", &start_from_kabsch);
  ProcrustesOptions::read(reader);
}

RotationResult estimate(const InterSensorData& data, const Options& options) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string problem = options.validate(); !problem.empty())
    return rotation_fit::failure(Status::BadInput, problem);
  if (const auto problem = kabsch::input_problem(data)) return rotation_fit::failure(*problem);
  const Mat3 H = rotation_fit::cross_covariance(data.B_sensor_nT, data.B_reference_nT);
  if (std::string problem = rotation_fit::rank_problem(H, options.rank_tolerance); !problem.empty())
    return rotation_fit::failure(Status::Unobservable, problem);

  Eigen::VectorXd x = Eigen::VectorXd::Zero(3);
  if (options.start_from_kabsch) x = rotation_fit::euler_vector(nearest_rotation(H));
  const Objective17 objective(data);
  RotationResult result = rotation_fit::minimize_rotation(objective, objective.scale_nT(), options.solver, &x);
  SolveSummary& summary = result.summary;
  rotation_fit::check_condition(options.max_condition_number, &summary);
  summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace mgtcal::paper_lm
