#include "estimators/stage1/parameters.hpp"

#include <charconv>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace mgtcal::stage1 {

std::string format(double value) {
  // printf's "%.4g" text (the standard defines to_chars by it), without printf's cost: every
  // verdict formats its figures, some 5 % of a stage-1 solve through snprintf.
  char text[32];
  const std::to_chars_result end = std::to_chars(text, text + sizeof text, value, std::chars_format::general, 4);
  return std::string(text, end.ptr);
}

IntrinsicResult failure(Status status, std::string reason) {
  IntrinsicResult result;
  result.summary.status = status;
  result.summary.reason = std::move(reason);
  return result;
}

// ---------------------------------------------------------------------------------------------
// Inputs

bool check_raw(const IntrinsicData& data, std::size_t min_samples, SolveSummary* summary) {
  for (std::size_t i = 0; i < data.raw_nT.size(); ++i) {
    if (!data.raw_nT[i].allFinite()) {
      summary->status = Status::BadInput;
      summary->reason = "raw reading " + std::to_string(i) + " is not finite";
      return false;
    }
  }
  if (data.raw_nT.size() < min_samples) {
    summary->status = Status::TooFewSamples;
    summary->reason =
        std::to_string(data.raw_nT.size()) + " samples, the method needs at least " + std::to_string(min_samples);
    return false;
  }
  return true;
}

bool check_scalars(const IntrinsicData& data, SolveSummary* summary) {
  if (data.scalar_nT.size() != data.raw_nT.size()) {
    summary->status = Status::BadInput;
    summary->reason = std::to_string(data.scalar_nT.size()) + " scalar readings for " +
                      std::to_string(data.raw_nT.size()) + " raw readings";
    return false;
  }
  for (std::size_t i = 0; i < data.scalar_nT.size(); ++i) {
    if (!(std::isfinite(data.scalar_nT[i]) && data.scalar_nT[i] > 0.0)) {
      summary->status = Status::BadInput;
      summary->reason = "scalar reading " + std::to_string(i) + " is missing, not finite or not positive (" +
                        format(data.scalar_nT[i]) + ")";
      return false;
    }
  }
  return true;
}

std::string to_string(FieldSource source) {
  switch (source) {
    case FieldSource::Scalar:
      return "scalar";
    case FieldSource::ScalarMean:
      return "scalar_mean";
    case FieldSource::Option:
      return "option";
  }
  return "unknown";
}

FieldSource field_source_from_string(const std::string& text) {
  for (auto s : {FieldSource::Scalar, FieldSource::ScalarMean, FieldSource::Option}) {
    if (to_string(s) == text) return s;
  }
  throw std::invalid_argument("unknown field source '" + text + "' (expected scalar, scalar_mean or option)");
}

void read_field_source(OptionReader& reader, const char* key, FieldSource* source) {
  std::string name = to_string(*source);
  reader.read(key, &name);
  try {
    *source = field_source_from_string(name);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(key) + ": " + e.what());
  }
}

bool reference_magnitudes(const IntrinsicData& data, FieldSource source, double field_magnitude_nT,
                          std::vector<double>* F_nT, SolveSummary* summary) {
  const std::size_t n = data.raw_nT.size();
  if (source == FieldSource::Option) {
    F_nT->assign(n, field_magnitude_nT);
    return true;
  }
  if (!check_scalars(data, summary)) return false;
  if (source == FieldSource::Scalar) {
    *F_nT = data.scalar_nT;
  } else {
    const double sum = std::accumulate(data.scalar_nT.begin(), data.scalar_nT.end(), 0.0);
    F_nT->assign(n, sum / static_cast<double>(n));
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Parameters

Eigen::VectorXd to_vector(const IntrinsicParams& p, double unit_nT) {
  Eigen::VectorXd x(kParameters);
  x << p.Q(0, 0), p.Q(0, 2), p.Q(1, 0), p.Q(1, 1), p.Q(1, 2), p.Q(2, 2), p.h_nT / unit_nT;
  return x;
}

IntrinsicParams to_params(const Eigen::VectorXd& x, double unit_nT) {
  IntrinsicParams p;
  p.Q = pattern_matrix(x.data());
  p.h_nT = offsets_nT(x.data(), unit_nT);
  return p;
}

ParameterVector half_squared_norm_gradient(const Mat3& Q, const Vec3& u, const Vec3& v, double unit_nT) {
  ParameterVector g;
  g << v(0) * u(0), v(0) * u(2), v(1) * u(0), v(1) * u(1), v(1) * u(2), v(2) * u(2), -unit_nT * (Q.transpose() * v);
  return g;
}

void canonical_signs(Eigen::VectorXd* x, std::optional<Eigen::MatrixXd>* covariance) {
  // Parameters in each row of Q: row 0 (q11, q13), row 1 (q21, q22, q23), row 2 (q33).
  const int first[3] = {0, 2, 5}, count[3] = {2, 3, 1}, diagonal[3] = {0, 3, 5};
  Eigen::VectorXd sign = Eigen::VectorXd::Ones(kParameters);
  for (int row = 0; row < 3; ++row) {
    if ((*x)(diagonal[row]) < 0.0) sign.segment(first[row], count[row]).setConstant(-1.0);
  }
  *x = sign.asDiagonal() * *x;
  if (covariance->has_value()) **covariance = sign.asDiagonal() * **covariance * sign.asDiagonal();
}

bool params_from_quadric(const Mat3& A, const Vec3& h_nT, IntrinsicParams* params, SolveSummary* summary) {
  Mat3 Q;
  if (!A.allFinite() || !h_nT.allFinite() || !pattern_factor(A, &Q)) {
    summary->status = Status::NotPositiveDefinite;
    summary->reason = "the fitted quadric is not an ellipsoid (A = Q^T Q is not positive definite)";
    return false;
  }
  params->Q = Q;
  params->h_nT = h_nT;
  return true;
}

std::vector<double> magnitude_residuals(const IntrinsicParams& p, const std::vector<Vec3>& raw_nT,
                                        const std::vector<double>& F_nT) {
  std::vector<double> e(raw_nT.size());
  for (std::size_t i = 0; i < raw_nT.size(); ++i) e[i] = p.apply(raw_nT[i]).norm() - F_nT[i];
  return e;
}

double rms(const std::vector<double>& values) {
  if (values.empty()) return 0.0;
  double sum = 0.0;
  for (double v : values) sum += v * v;
  return std::sqrt(sum / static_cast<double>(values.size()));
}

double noise_floor(const IntrinsicParams& p, const std::vector<Vec3>& raw_nT, const std::vector<double>& F_nT) {
  return rms(magnitude_residuals(p, raw_nT, F_nT)) / rms(F_nT);
}

}  // namespace mgtcal::stage1
