#include "estimators/stage3/wahba.hpp"

#include <chrono>
#include <cmath>

#include "estimators/stage2/rotation_fit.hpp"
#include "estimators/stage3/dot_product.hpp"

namespace mgtcal::wahba {

FreeField::FreeField(std::vector<Mat3> C_nav_ins, std::vector<Vec3> B_array_nT)
    : C_nav_ins_(std::move(C_nav_ins)),
      B_array_nT_(std::move(B_array_nT)),
      scale_nT_(rotation_fit::rms_norm(B_array_nT_)),
      weight_(std::sqrt(2.0 / static_cast<double>(C_nav_ins_.size())) / scale_nT_) {}

bool FreeField::jacobian(const Point& p, int block, double* r, double* J_row_major) const {
  const Mat3& C = C_nav_ins_[block];
  const Vec3 c = p.euler.R * B_array_nT_[block];
  Eigen::Map<Vec3> residual(r);
  residual = weight_ * (C * c - scale_nT_ * p.x_n);
  if (J_row_major == nullptr) return true;
  Eigen::Map<Eigen::Matrix<double, 3, 6, Eigen::RowMajor>> J(J_row_major);
  for (int k = 0; k < 3; ++k) J.col(k) = weight_ * C * p.euler.G.col(k).cross(c);
  J.rightCols<3>() = -weight_ * scale_nT_ * Mat3::Identity();
  return true;
}

std::string Options::validate() const {
  if (std::string problem = solver.validate(); !problem.empty()) return problem;
  if (!(max_condition_number >= 1.0)) return "max_condition_number must be at least 1";
  if (!(max_relative_residual > 0.0)) return "max_relative_residual must be positive";
  return observability.validate();
}

void Options::read(OptionReader& reader) {
  reader.read(&solver);
  reader.read("start_from_dot_product", &start_from_dot_product);
  reader.read("max_condition_number", &max_condition_number);
  reader.read("max_relative_residual", &max_relative_residual);
  observability.read(reader);
}

void check_local_minimum(double scale_nT, double max_relative_residual, const std::string& advice,
                         SolveSummary* summary) {
  // The cost is the mean squared residual norm.
  const double relative_residual = std::sqrt(summary->final_cost) / scale_nT;
  if (summary->status == Status::Converged && !(relative_residual <= max_relative_residual)) {
    summary->status = Status::NotConverged;
    summary->reason += "; a spurious local minimum: the RMS residual is " + std::to_string(relative_residual) +
                       " of the field (max_relative_residual)" + advice;
  }
}

RotationResult estimate(const InsData& data, const Options& options) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<Mat3> C = observability::ins_rotations(data);
  if (auto failed = observability::early_failure(data, C, options, observability::Needs::TwoRotationAxes, 3))
    return *failed;

  Mat3 R0 = Mat3::Identity();
  std::string start_note = "start at R = I";
  if (options.start_from_dot_product) {
    dot_product::Options dot;
    dot.observability = options.observability;
    const RotationResult first = dot_product::estimate(data, dot);
    if (first.summary.usable()) {
      R0 = first.R;
      start_note = "start at the dot-product answer";
    } else {
      start_note = "start at R = I (the dot product failed: " + first.summary.reason + ")";
    }
  }
  const FreeField model(C, data.B_array_nT);
  Vec3 B_n = Vec3::Zero();
  for (std::size_t i = 0; i < C.size(); ++i) B_n += C[i] * R0 * data.B_array_nT[i];
  B_n /= static_cast<double>(C.size());
  Eigen::VectorXd x(6);
  x << rotation_fit::euler_vector(R0), B_n / model.scale_nT();

  RotationResult result = rotation_fit::minimize_rotation(model, model.scale_nT(), options.solver, &x);
  SolveSummary& summary = result.summary;
  summary.reason = start_note + "; " + summary.reason;
  check_local_minimum(model.scale_nT(), options.max_relative_residual, "; try start_from_dot_product", &summary);
  rotation_fit::check_condition(options.max_condition_number, &summary);
  summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace mgtcal::wahba
