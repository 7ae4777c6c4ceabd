#include "estimators/stage3/plane_normal.hpp"

#include <chrono>
#include <cmath>
#include <map>
#include <sstream>

#include "estimators/solver/tall_svd.hpp"
#include "estimators/stage2/rotation_fit.hpp"

namespace mgtcal::plane_normal {
namespace {

struct PlaneFit {
  Vec3 centroid;
  Vec3 normal;    ///< right singular vector of the smallest singular value (eq. 32), sign arbitrary
  Vec3 in_plane;  ///< the first principal direction
  Vec3 singular_values;
};

PlaneFit fit_plane(const std::vector<Vec3>& points) {
  PlaneFit fit;
  fit.centroid = Vec3::Zero();
  for (const Vec3& p : points) fit.centroid += p;
  fit.centroid /= static_cast<double>(points.size());
  Eigen::MatrixXd D(points.size(), 3);
  for (std::size_t i = 0; i < points.size(); ++i)
    D.row(static_cast<Eigen::Index>(i)) = (points[i] - fit.centroid).transpose();
  const TallSvd svd = tall_svd(D, true);
  fit.singular_values = svd.singular_values;
  fit.normal = svd.V.col(2);
  fit.in_plane = svd.V.col(0);
  return fit;
}

/// RMS spread of the points along the plane's weaker in-plane direction.
double plane_spread(const PlaneFit& fit, std::size_t count) {
  return fit.singular_values(1) / std::sqrt(static_cast<double>(count));
}

/// The 2x2 block of K in the plane bases (f1, f2, N) of the array and (e1, e2, V) of the ins
/// frame, both right-handed: its determinant is positive iff the two circles run the same way.
double sense(const Mat3& K, const Vec3& N_array, const Vec3& f1, const Vec3& V_ins, const Vec3& e1) {
  Eigen::Matrix<double, 3, 2> F, E;
  F << f1, N_array.cross(f1);
  E << e1, V_ins.cross(e1);
  return (F.transpose() * K * E).determinant();
}

struct Sweep {
  int index = 0;
  std::vector<std::size_t> samples;
  Vec3 V_ins;    ///< normal of the W plane
  Vec3 N_array;  ///< normal of the readings' plane, oriented so that R N = V for the true R
  Vec3 B_mean_array;
};

struct Sweeps {
  std::vector<Sweep> sweeps;
  std::optional<rotation_fit::InputProblem> problem;
};

std::string sweep_name(int index) { return "sweep " + std::to_string(index); }

/// Why sweep `index` gives no usable plane, if it does not: its W points (w) or readings (b)
/// barely spread, or the W points leave their plane (not a single-axis rotation).
std::optional<rotation_fit::InputProblem> plane_problem(int index, const PlaneFit& w, const PlaneFit& b,
                                                        std::size_t count, double B_rms_nT, const Options& options) {
  using rotation_fit::InputProblem;
  if (plane_spread(w, count) < options.min_plane_spread * options.w0.nav().norm())
    return InputProblem{Status::Unobservable, sweep_name(index) +
                                                  ": the W points do not span a plane (the sweep does not turn, or "
                                                  "W_0 is parallel to its axis)"};
  if (w.singular_values(2) > options.max_nonplanarity * w.singular_values(1)) {
    std::ostringstream reason;
    reason << sweep_name(index) << " is not a single-axis rotation (its W points leave their plane: singular values "
           << w.singular_values.transpose() << ")";
    return InputProblem{Status::BadInput, reason.str()};
  }
  if (plane_spread(b, count) < options.min_plane_spread * B_rms_nT)
    return InputProblem{Status::Unobservable, sweep_name(index) +
                                                  ": the array readings do not span a plane (the field is along the "
                                                  "sweep's axis)"};
  return std::nullopt;
}

Sweeps find_sweeps(const InsData& data, const std::vector<Mat3>& C, const Options& options) {
  std::map<int, std::vector<std::size_t>> groups;  // ordered by sweep index: independent of sample order
  for (std::size_t i = 0; i < data.sweep.size(); ++i) {
    if (data.sweep[i] >= 0) groups[data.sweep[i]].push_back(i);
  }
  Sweeps out;
  for (const auto& [index, samples] : groups) {
    if (samples.size() < 3) {
      out.problem = rotation_fit::InputProblem{
          Status::TooFewSamples,
          sweep_name(index) + " has " + std::to_string(samples.size()) + " samples; a plane needs 3"};
      return out;
    }
    std::vector<Vec3> W, B;
    for (std::size_t i : samples) {
      W.push_back(C[i].transpose() * options.w0.nav());
      B.push_back(data.B_array_nT[i]);
    }
    const PlaneFit w = fit_plane(W), b = fit_plane(B);
    out.problem = plane_problem(index, w, b, samples.size(), rotation_fit::rms_norm(B), options);
    if (out.problem) return out;
    Mat3 K = Mat3::Zero();
    for (std::size_t j = 0; j < samples.size(); ++j) K += (B[j] - b.centroid) * (W[j] - w.centroid).transpose();
    const double s = sense(K, b.normal, b.in_plane, w.normal, w.in_plane);
    out.sweeps.push_back(Sweep{index, samples, w.normal, s >= 0.0 ? b.normal : Vec3(-b.normal), b.centroid});
  }
  return out;
}

std::optional<rotation_fit::InputProblem> axes_problem(const std::vector<Sweep>& sweeps, const Options& options) {
  if (sweeps.size() < 2)
    return rotation_fit::InputProblem{Status::Unobservable,
                                      "objective (34) needs sweeps about two non-parallel axes; found " +
                                          std::to_string(sweeps.size()) + " sweep(s)"};
  double largest_angle_deg = 0.0;
  for (std::size_t k = 1; k < sweeps.size(); ++k) {
    const double c = std::min(1.0, std::abs(sweeps[0].V_ins.dot(sweeps[k].V_ins)));
    largest_angle_deg = std::max(largest_angle_deg, rad_to_deg(std::acos(c)));
  }
  if (largest_angle_deg > options.observability.min_axis_separation_deg) return std::nullopt;
  std::ostringstream reason;
  reason << "all sweeps turn about one ins axis (normals within " << largest_angle_deg
         << " deg): objective (34) leaves the rotation about it unobservable";
  return rotation_fit::InputProblem{Status::Unobservable, reason.str()};
}

std::vector<Objective34::Term> terms(const InsData& data, const std::vector<Sweep>& sweeps, double scale_nT) {
  double pairs = 0.0;
  for (const Sweep& k : sweeps) pairs += 0.5 * static_cast<double>(k.samples.size() * (k.samples.size() - 1));
  std::vector<Objective34::Term> out;
  for (const Sweep& k : sweeps) {
    const double weight = std::sqrt(2.0 * static_cast<double>(k.samples.size()) / pairs) / scale_nT;
    for (std::size_t i : k.samples) out.push_back({k.V_ins, data.B_array_nT[i] - k.B_mean_array, weight});
  }
  return out;
}

/// Procrustes for R N_k = V_k: the closed-form start on the right branch.
Mat3 rotation_from_normals(const std::vector<Sweep>& sweeps) {
  Mat3 H = Mat3::Zero();
  for (const Sweep& k : sweeps) H += k.V_ins * k.N_array.transpose();
  return nearest_rotation(H);
}

/// "" if every sweep's circles run the same way under R, else the mirror minimum it found.
std::string mirror_problem(const Mat3& R, const std::vector<Sweep>& sweeps) {
  for (const Sweep& k : sweeps) {
    if (k.V_ins.dot(R * k.N_array) < 0.0)
      return "; a mirror minimum of objective (34): under this R the readings of " + sweep_name(k.index) +
             " turn the opposite way to the INS (the true R is about 180 deg away; try start_from_normals)";
  }
  return {};
}

}  // namespace

bool Objective34::jacobian(const Point& p, int block, double* r, double* J_row_major) const {
  const Term& t = terms_[block];
  const Vec3 c = p.R * t.offset_array_nT;
  r[0] = t.weight * t.normal_ins.dot(c);
  if (J_row_major == nullptr) return true;
  Eigen::Map<Vec3> J(J_row_major);
  J = t.weight * (p.G.transpose() * c.cross(t.normal_ins));
  return true;
}

std::string Options::validate() const {
  if (std::string problem = w0.validate("w0"); !problem.empty()) return problem;
  if (!(min_plane_spread > 0.0 && min_plane_spread < 1.0)) return "min_plane_spread must be in (0, 1)";
  if (!(max_nonplanarity > 0.0 && max_nonplanarity <= 1.0)) return "max_nonplanarity must be in (0, 1]";
  if (!(max_condition_number >= 1.0)) return "max_condition_number must be at least 1";
  if (std::string problem = solver.validate(); !problem.empty()) return problem;
  return observability.validate();
}

void Options::read(OptionReader& reader) {
  reader.read("w0", &w0);
  reader.read("start_from_normals", &start_from_normals);
  reader.read("min_plane_spread", &min_plane_spread);
  reader.read("max_nonplanarity", &max_nonplanarity);
  reader.read("max_condition_number", &max_condition_number);
  reader.read(&solver);
  observability.read(reader);
}

RotationResult estimate(const InsData& data, const Options& options) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<Mat3> C = observability::ins_rotations(data);
  if (auto failed = observability::early_failure(data, C, options, observability::Needs::TwoRotationAxes, 6))
    return *failed;
  if (data.sweep.size() != data.B_array_nT.size())
    return rotation_fit::failure(Status::BadInput, "plane_normal needs the sweep index of every sample");
  const Sweeps found = find_sweeps(data, C, options);
  if (found.problem) return rotation_fit::failure(*found.problem);
  if (const auto problem = axes_problem(found.sweeps, options)) return rotation_fit::failure(*problem);

  const double scale_nT = rotation_fit::rms_norm(data.B_array_nT);
  const Objective34 objective(terms(data, found.sweeps, scale_nT));
  Eigen::VectorXd x = Eigen::VectorXd::Zero(3);
  if (options.start_from_normals) x = rotation_fit::euler_vector(rotation_from_normals(found.sweeps));
  RotationResult result = rotation_fit::minimize_rotation(objective, scale_nT, options.solver, &x);
  SolveSummary& summary = result.summary;
  if (const std::string mirror = mirror_problem(result.R, found.sweeps);
      !mirror.empty() && summary.status == Status::Converged) {
    summary.status = Status::NotConverged;
    summary.reason += mirror;
  }
  rotation_fit::check_condition(options.max_condition_number, &summary);
  summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace mgtcal::plane_normal
