#include "estimators/stage3/observability.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

namespace mgtcal::observability {
namespace {

struct Spread {
  Vec3 principal = Vec3::Zero();
  double largest_angle_deg = 0.0;
};

/// The unit direction along which the vectors extend most regardless of their sign (the top
/// eigenvector of sum v v^T): each vector weighs with its squared length.
Vec3 principal_direction(const std::vector<Vec3>& vectors) {
  Mat3 S = Mat3::Zero();
  for (const Vec3& v : vectors) S += v * v.transpose();
  return Eigen::SelfAdjointEigenSolver<Mat3>(S).eigenvectors().col(2);
}

/// Principal direction of unit vectors regardless of their sign, and the largest angle of any
/// of them from it.
Spread direction_spread(const std::vector<Vec3>& unit) {
  Spread spread;
  spread.principal = principal_direction(unit);
  for (const Vec3& v : unit) {
    const double angle = std::acos(std::min(1.0, std::abs(v.dot(spread.principal))));
    spread.largest_angle_deg = std::max(spread.largest_angle_deg, rad_to_deg(angle));
  }
  return spread;
}

std::string input_problem(const InsData& data) {
  const std::size_t m = data.B_array_nT.size();
  if (data.ins_deg.size() != m || (!data.sweep.empty() && data.sweep.size() != m))
    return "B_array_nT, ins_deg and sweep differ in length (" + std::to_string(m) + ", " +
           std::to_string(data.ins_deg.size()) + ", " + std::to_string(data.sweep.size()) + ")";
  if (std::string problem = rotation_fit::non_finite(data.B_array_nT, "B_array_nT"); !problem.empty()) return problem;
  for (std::size_t i = 0; i < m; ++i) {
    const InsAttitudeDeg& a = data.ins_deg[i];
    if (!std::isfinite(a.roll_deg) || !std::isfinite(a.pitch_deg) || !std::isfinite(a.yaw_deg))
      return "ins_deg[" + std::to_string(i) + "] is not finite";
  }
  if (data.B_nav_nT && !data.B_nav_nT->allFinite()) return "B_nav_nT is not finite";
  return {};
}

std::string vector_text(const Vec3& v) {
  std::ostringstream out;
  out << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return out.str();
}

}  // namespace

std::string Options::validate() const {
  if (!(min_rotation_deg > 0.0 && min_rotation_deg < 180.0)) return "min_rotation_deg must be in (0, 180)";
  if (!(min_axis_separation_deg > 0.0 && min_axis_separation_deg < 90.0))
    return "min_axis_separation_deg must be in (0, 90)";
  if (!(min_off_axis_rotation_deg > 0.0 && min_off_axis_rotation_deg < 90.0))
    return "min_off_axis_rotation_deg must be in (0, 90)";
  if (!(min_field_spread_deg > 0.0 && min_field_spread_deg < 90.0)) return "min_field_spread_deg must be in (0, 90)";
  return {};
}

void Options::read(OptionReader& reader) {
  reader.read("min_rotation_deg", &min_rotation_deg);
  reader.read("min_axis_separation_deg", &min_axis_separation_deg);
  reader.read("min_off_axis_rotation_deg", &min_off_axis_rotation_deg);
  reader.read("min_field_spread_deg", &min_field_spread_deg);
}

std::vector<Mat3> ins_rotations(const InsData& data) {
  std::vector<Mat3> C(data.ins_deg.size());
  for (std::size_t i = 0; i < C.size(); ++i) C[i] = C_nav_ins_from_attitude(data.ins_deg[i]);
  return C;
}

Report analyse(const InsData& data, const std::vector<Mat3>& C, const Options& options) {
  Report report;
  std::vector<Vec3> turns_deg;  // relative rotation vectors, degrees
  for (std::size_t i = 1; i < C.size(); ++i) {
    const Vec3 w_deg = rad_to_deg(1.0) * so3_log(C[0].transpose() * C[i]);
    report.largest_rotation_deg = std::max(report.largest_rotation_deg, w_deg.norm());
    if (w_deg.norm() >= options.min_rotation_deg) turns_deg.push_back(w_deg);
  }
  if (!turns_deg.empty()) {
    // Weighted by their size: small, noise-tilted turns barely move the principal axis.
    report.axis_ins = principal_direction(turns_deg);
    for (const Vec3& w_deg : turns_deg)
      report.off_axis_rotation_deg = std::max(report.off_axis_rotation_deg, w_deg.cross(report.axis_ins).norm());
    report.rotation_axes = report.off_axis_rotation_deg > options.min_off_axis_rotation_deg ? 2 : 1;
  }
  std::vector<Vec3> directions;
  for (const Vec3& B : data.B_array_nT) {
    if (B.norm() > 0.0) directions.push_back(B.normalized());
  }
  if (!directions.empty()) {
    report.field_spread_deg = direction_spread(directions).largest_angle_deg;
    report.field_directions = report.field_spread_deg > options.min_field_spread_deg ? 2 : 1;
  }
  return report;
}

std::optional<rotation_fit::InputProblem> check(const InsData& data, const std::vector<Mat3>& C_nav_ins, Needs needs,
                                                std::size_t min_samples, const Options& options) {
  using rotation_fit::InputProblem;
  if (std::string problem = options.validate(); !problem.empty()) return InputProblem{Status::BadInput, problem};
  if (std::string problem = input_problem(data); !problem.empty()) return InputProblem{Status::BadInput, problem};
  if (data.B_array_nT.size() < min_samples)
    return InputProblem{Status::TooFewSamples, std::to_string(data.B_array_nT.size()) + " samples, at least " +
                                                   std::to_string(min_samples) + " needed"};
  if (needs == Needs::TwoFieldDirections && !data.B_nav_nT)
    return InputProblem{Status::BadInput, "B_nav_nT (the navigation-frame field) is required"};

  const Report report = analyse(data, C_nav_ins, options);
  std::ostringstream reason;
  if (needs == Needs::TwoRotationAxes) {
    if (report.rotation_axes == 0) {
      reason << "the INS attitudes do not turn (largest relative rotation " << report.largest_rotation_deg
             << " deg, below min_rotation_deg): R_ins_array is unobservable";
    } else if (report.rotation_axes == 1) {
      reason << "every relative INS rotation is about one axis, ins frame " << vector_text(report.axis_ins)
             << " (at most " << report.off_axis_rotation_deg
             << " deg across it, below min_off_axis_rotation_deg): the rotation of R_ins_array about it is "
                "unobservable; two non-parallel axes are needed";
    }
  } else if (report.field_directions < 2) {
    reason << "the array readings are all parallel (within " << report.field_spread_deg
           << " deg): the rotation of R_ins_array about that direction is unobservable";
  }
  if (reason.str().empty()) return std::nullopt;
  return InputProblem{Status::Unobservable, reason.str()};
}

}  // namespace mgtcal::observability
