#include "estimators/stage1/lower_order.hpp"

#include <cmath>

#include "estimators/stage1/design.hpp"

namespace mgtcal::stage1 {

namespace {

/// r_i = (|S (Bm_i - h)| - F_i) / unit_nT, x = (s, h / unit_nT) with K = 4 (S = s I) or
/// (s1, s2, s3, h / unit_nT) with K = 6 (S = diag(s)).
template <int K>
struct AxisScaleModel {
  static constexpr int kBlockSize = 1;
  static constexpr int kParameters = K;
  static constexpr bool kHasAnalyticJacobian = true;
  static constexpr int kOffset = K - 3;  ///< index of hx

  const std::vector<Vec3>* raw_nT;
  const std::vector<double>* F_nT;
  double unit_nT = 1.0;

  int num_blocks() const { return static_cast<int>(raw_nT->size()); }
  double residual_per_nT(int) const { return 1.0 / unit_nT; }
  static int scale_index(int axis) { return K == 6 ? axis : 0; }

  template <class T>
  bool operator()(int i, const T* x, T* r) const {
    using std::sqrt;
    T squared = T(0);
    for (int j = 0; j < 3; ++j) {
      const T v = x[scale_index(j)] * (T((*raw_nT)[i](j)) - x[kOffset + j] * T(unit_nT));
      squared += v * v;
    }
    r[0] = (sqrt(squared) - T((*F_nT)[i])) / T(unit_nT);
    return true;
  }

  struct Point {
    Vec3 s;
    Vec3 h_nT;
  };
  Point point(const double* x) const {
    return {Vec3(x[scale_index(0)], x[scale_index(1)], x[scale_index(2)]),
            Vec3(x[kOffset], x[kOffset + 1], x[kOffset + 2]) * unit_nT};
  }

  /// dr/ds_j = v_j u_j / (|v| unit_nT), dr/d(h_j / unit_nT) = -s_j v_j / |v|, v = S u, u = Bm - h.
  bool jacobian(const Point& p, int i, double* r, double* J) const {
    const Vec3 u = (*raw_nT)[i] - p.h_nT;
    const Vec3 v = p.s.cwiseProduct(u);
    const double norm = v.norm();
    r[0] = (norm - (*F_nT)[i]) / unit_nT;
    if (J != nullptr) {
      for (int j = 0; j < K; ++j) J[j] = 0.0;
      for (int j = 0; j < 3; ++j) {
        J[scale_index(j)] += v(j) * u(j) / (norm * unit_nT);
        J[kOffset + j] = -p.s(j) * v(j) / norm;
      }
    }
    return norm > 0.0;
  }
};

/// The algebraic fit of sum_j a_j (y_j - c_j)^2 = rho to the normalised readings, scaled to F, as
/// the model's parameter vector (offsets in unit_nT); false with the status in summary.
bool algebraic_start(const std::vector<Vec3>& raw_nT, ModelOrder model, double F, double unit_nT,
                     const ConditioningLimits& limits, Eigen::VectorXd* x, SolveSummary* summary) {
  const int k = parameter_count(model);
  const NormalisedPoints normalised(raw_nT);
  const TallSvd svd = tall_svd(ten_term_design(normalised.points) * design_columns(model), true);
  std::string why;
  summary->condition_number = condition(svd.singular_values, k);
  if (rank_verdict(svd.singular_values, static_cast<Eigen::Index>(raw_nT.size()), k, limits.max_condition, &why) ==
      Status::Unobservable) {
    summary->status = Status::Unobservable;
    summary->reason = "start: design of the normalised readings " + why;
    return false;
  }
  Eigen::VectorXd w = svd.V.col(k);  // the weakest direction: the fitted quadric
  const auto a = [&](int j) { return w(model == ModelOrder::Diagonal ? j : 0); };
  if (a(0) < 0.0) w = -w;
  Vec3 centre;
  double rho = -w(k);
  for (int j = 0; j < 3; ++j) {
    centre(j) = -w(k - 3 + j) / (2 * a(j));
    rho += a(j) * centre(j) * centre(j);
  }
  const bool ellipsoid = a(0) > 0.0 && a(1) > 0.0 && a(2) > 0.0 && rho > 0.0 && centre.allFinite();
  if (!ellipsoid) {
    summary->status = Status::NotPositiveDefinite;
    summary->reason = "start: the fitted quadric is not an ellipsoid with axes along the sensor's";
    return false;
  }
  x->resize(k);
  for (int j = 0; j < 3; ++j)
    (*x)(model == ModelOrder::Diagonal ? j : 0) = F * std::sqrt(a(j) / rho) / normalised.scale;
  x->tail<3>() = (normalised.scale * centre + normalised.mean) / unit_nT;
  return true;
}

template <int K>
IntrinsicResult refine_lower_order(const IntrinsicData& data, const std::vector<double>& F_nT, ModelOrder model,
                                   const LowerOrderOptions& options) {
  const double unit_nT = rms(F_nT);
  IntrinsicResult failed;
  Eigen::VectorXd y;
  if (!algebraic_start(data.raw_nT, model, unit_nT, unit_nT, options.conditioning, &y, &failed.summary)) return failed;
  const AxisScaleModel<K> residuals{&data.raw_nT, &F_nT, unit_nT};
  SolveSummary summary = minimize(residuals, options.solver, &y);
  const Eigen::MatrixXd T = parameter_basis(model);
  if (summary.covariance) *summary.covariance = T * *summary.covariance * T.transpose();
  return finish_refinement(T * y, std::move(summary), unit_nT, linearize(residuals, y, options.solver).jacobian,
                           data.raw_nT, F_nT, options.conditioning, model);
}

}  // namespace

std::string LowerOrderOptions::validate() const {
  if (field_source == FieldSource::Option && !(std::isfinite(field_magnitude_nT) && field_magnitude_nT > 0.0))
    return "field_magnitude_nT must be positive when field_source is option";
  if (std::string problem = solver.validate(); !problem.empty()) return problem;
  if (std::string problem = conditioning.validate(); !problem.empty()) return problem;
  return outliers.validate();
}

void LowerOrderOptions::read(OptionReader& reader) {
  read_field_source(reader, "field_source", &field_source);
  reader.read("field_magnitude_nT", &field_magnitude_nT);
  reader.read(&solver);
  conditioning.read(reader);
  outliers.read(reader);
}

IntrinsicResult estimate_lower_order(const IntrinsicData& data, ModelOrder model, const LowerOrderOptions& options,
                                     const std::string& name) {
  const auto min_samples = static_cast<std::size_t>(parameter_count(model) + 1);  // the quadric has k + 1 terms
  return estimate(name, data, options.validate(), options.field_source, options.field_magnitude_nT, options.outliers,
                  min_samples, [&](const IntrinsicData& d, const std::vector<double>& F) {
                    return model == ModelOrder::Sphere ? refine_lower_order<4>(d, F, model, options)
                                                       : refine_lower_order<6>(d, F, model, options);
                  });
}

}  // namespace mgtcal::stage1
