#include "estimators/joint/model.hpp"

#include <ceres/autodiff_cost_function.h>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <limits>

namespace mgtcal::joint {

namespace {

using FluxgateCost = ceres::AutoDiffCostFunction<FluxgateResidual, 3, 4, 6, 3, 3, 3, 2>;
using ReferenceCost = ceres::AutoDiffCostFunction<ReferenceResidual, 4, 4>;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

double weight_of(double sd) { return std::isinf(sd) ? 0.0 : 1.0 / sd; }

Vec3 reported_rad(const Sample& s) {
  return Vec3(deg_to_rad(s.ins_deg.roll_deg), deg_to_rad(s.ins_deg.pitch_deg), deg_to_rad(s.ins_deg.yaw_deg));
}

/// Adds the whitened Jacobian of one residual block to a sample's rows: its sample block's
/// columns to J_n, every other block's to J_g at the layout's columns (-1: a constant block).
void scatter(ceres::CostFunction& cost, const std::vector<const double*>& blocks, const std::vector<int>& columns,
             int row, RowMatrix* J_n, RowMatrix* J_g) {
  const int rows = cost.num_residuals();
  std::vector<RowMatrix> J(blocks.size());
  std::vector<double*> J_ptr(blocks.size());
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    J[b].resize(rows, cost.parameter_block_sizes()[b]);
    J_ptr[b] = J[b].data();
  }
  Eigen::VectorXd r(rows);
  cost.Evaluate(blocks.data(), r.data(), J_ptr.data());
  J_n->middleRows(row, rows) += J[0];
  for (std::size_t b = 1; b < blocks.size(); ++b) {
    if (columns[b] >= 0) J_g->block(row, columns[b], rows, J[b].cols()) += J[b];
  }
}

/// J_g^T (I - P_n) J_g, P_n the projector on the span of J_n's columns: the sample's share of
/// the information with its nuisance eliminated. Through a Householder QR of J_n (columns
/// equilibrated: F in nT, angles in rad) rather than the normal equations: with the attitude
/// observed, the nuisance absorbs all but 1e-6 of the fluxgates' information on R_ins_array, and
/// the normal equations would lose that difference to rounding. A pivot below 1e-8 of the
/// largest is a direction the data do not see (a rotation about the field when the attitude is
/// held out): exactly zero but for rounding.
Eigen::MatrixXd eliminated(const RowMatrix& J_n, const RowMatrix& J_g) {
  const Eigen::Vector4d scale =
      J_n.colwise().norm().transpose().cwiseMax(std::numeric_limits<double>::min()).cwiseInverse();
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(J_n * scale.asDiagonal());
  qr.setThreshold(1e-8);
  const Eigen::MatrixXd QtJ = qr.householderQ().transpose() * J_g;
  const Eigen::Index rest = J_g.rows() - qr.rank();
  return QtJ.bottomRows(rest).transpose() * QtJ.bottomRows(rest);
}

}  // namespace

std::array<double, 6> q_entries(const Mat3& Q) { return {Q(0, 0), Q(0, 2), Q(1, 0), Q(1, 1), Q(1, 2), Q(2, 2)}; }

Calibration with_step(const Calibration& c, const Layout& layout, int index, double step) {
  Calibration out = c;
  if (index < static_cast<int>(9 * layout.sensors)) {
    const std::size_t v = static_cast<std::size_t>(index / 9);
    const int k = index % 9;
    if (k < 6) {
      std::array<double, 6> q = q_entries(c.intrinsic[v].Q);
      q[static_cast<std::size_t>(k)] += step;
      out.intrinsic[v].Q = q_matrix(q.data());
    } else {
      out.intrinsic[v].h_nT(k - 6) += step;
    }
    return out;
  }
  const Vec3 d = step * Vec3::Unit(index % 3);
  if (index < layout.ins()) {
    const std::size_t v = 1 + static_cast<std::size_t>((index - layout.inter_sensor(1)) / 3);
    out.R_array_sensor[v] = so3_exp(d) * c.R_array_sensor[v];
  } else {
    out.R_ins_array = so3_exp(d) * c.R_ins_array;
  }
  return out;
}

std::array<Vec3, 2> tangent_basis(const Vec3& u) {
  // Any axis far from u starts the basis; the smallest component's axis is at least 54 deg away.
  Eigen::Index smallest = 0;
  u.cwiseAbs().minCoeff(&smallest);
  const Vec3 t1 = u.cross(Vec3::Unit(smallest)).normalized();
  return {t1, u.cross(t1)};
}

Point base_point(const Problem& problem) {
  Point p;
  p.global.assign(static_cast<std::size_t>(problem.layout.size()), 0.0);
  for (std::size_t v = 0; v < problem.layout.sensors; ++v) {
    const std::array<double, 6> q = q_entries(problem.base.intrinsic[v].Q);
    const auto at = static_cast<std::size_t>(problem.layout.intrinsic(v));
    std::copy(q.begin(), q.end(), p.global.begin() + static_cast<std::ptrdiff_t>(at));
    for (int k = 0; k < 3; ++k) p.global[at + 6 + static_cast<std::size_t>(k)] = problem.base.intrinsic[v].h_nT(k);
  }
  for (const Experiment* e : problem.experiments) {
    for (const Sample& s : e->samples) {
      const double F = std::isfinite(s.scalar_nT) ? s.scalar_nT : problem.base.intrinsic[0].apply(s.raw_nT[0]).norm();
      p.samples.push_back({F, 0.0, 0.0, 0.0});
    }
  }
  return p;
}

Calibration calibration_at(const Problem& problem, const Point& point) {
  const Layout& L = problem.layout;
  Calibration c = problem.base;
  for (std::size_t v = 0; v < L.sensors; ++v) {
    const double* x = point.global.data() + L.intrinsic(v);
    c.intrinsic[v].Q = q_matrix(x);
    c.intrinsic[v].h_nT = Vec3(x[6], x[7], x[8]);
    if (v > 0) {
      c.R_array_sensor[v] =
          so3_exp(Eigen::Map<const Vec3>(point.global.data() + L.inter_sensor(v))) * problem.base.R_array_sensor[v];
    }
  }
  c.R_ins_array = so3_exp(Eigen::Map<const Vec3>(point.global.data() + L.ins())) * problem.base.R_ins_array;
  return c;
}

Eigen::MatrixXd information(const Problem& problem, const Point& point) {
  const Layout& L = problem.layout;
  const int n = L.size();
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(n, n);
  const std::array<double, 3> zero_rotation = {0.0, 0.0, 0.0};
  const int rows = static_cast<int>(3 * L.sensors + 4);
  std::size_t i = 0;
  for (std::size_t e = 0; e < problem.experiments.size(); ++e) {
    const std::array<Vec3, 2> tangent = tangent_basis(problem.direction0[e]);
    for (const Sample& s : problem.experiments[e]->samples) {
      const double* sample = point.samples[i++].data();
      RowMatrix J_n = RowMatrix::Zero(rows, 4), J_g = RowMatrix::Zero(rows, n);
      for (std::size_t v = 0; v < L.sensors; ++v) {
        FluxgateCost cost(new FluxgateResidual{s.raw_nT[v], reported_rad(s), problem.base.R_array_sensor[v],
                                               problem.base.R_ins_array, problem.direction0[e], tangent,
                                               weight_of(problem.noise.fluxgate_nT[v])});
        const double* q = point.global.data() + L.intrinsic(v);
        const double* d_sensor = v == 0 ? zero_rotation.data() : point.global.data() + L.inter_sensor(v);
        scatter(cost, {sample, q, q + 6, d_sensor, point.global.data() + L.ins(), point.global.data() + L.direction(e)},
                {-1, L.intrinsic(v), L.intrinsic(v) + 6, v == 0 ? -1 : L.inter_sensor(v), L.ins(), L.direction(e)},
                static_cast<int>(3 * v), &J_n, &J_g);
      }
      const Vec3 attitude_weight(weight_of(problem.noise.attitude_rad(0)), weight_of(problem.noise.attitude_rad(1)),
                                 weight_of(problem.noise.attitude_rad(2)));
      ReferenceCost reference(new ReferenceResidual{s.scalar_nT, weight_of(problem.noise.scalar_nT), attitude_weight});
      scatter(reference, {sample}, {-1}, rows - 4, &J_n, &J_g);
      F += eliminated(J_n, J_g);
    }
  }
  return F;
}

namespace {

/// invert_information in N x N storage (the per-stage bounds' 3 and 9 parameters): the same
/// steps without a heap allocation.
template <int N>
std::optional<Eigen::MatrixXd> invert_information_of(const Eigen::MatrixXd& F_in, double max_condition,
                                                     double* condition) {
  using Square = Eigen::Matrix<double, N, N>;
  using Vector = Eigen::Matrix<double, N, 1>;
  if (condition != nullptr) *condition = kNaN;
  const Square F = F_in;
  const Vector d = F.diagonal().cwiseMax(0.0).cwiseSqrt();
  if (!(d.array() > 0.0).all() || !F.allFinite()) return std::nullopt;
  const Square scaled = d.cwiseInverse().asDiagonal() * F * d.cwiseInverse().asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Square> eig(scaled);
  const Vector& lambda = eig.eigenvalues();
  const double cond = lambda(lambda.size() - 1) / lambda(0);
  if (condition != nullptr) *condition = lambda(0) > 0.0 ? cond : kNaN;
  if (!(lambda(0) > 0.0) || cond > max_condition) return std::nullopt;
  const Square inverse_scaled =
      eig.eigenvectors() * lambda.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  return Eigen::MatrixXd(d.cwiseInverse().asDiagonal() * inverse_scaled * d.cwiseInverse().asDiagonal());
}

}  // namespace

std::optional<Eigen::MatrixXd> invert_information(const Eigen::MatrixXd& F, double max_condition, double* condition) {
  switch (F.rows() == F.cols() ? F.rows() : 0) {
    case 3:
      return invert_information_of<3>(F, max_condition, condition);
    case 9:
      return invert_information_of<9>(F, max_condition, condition);
    default:
      return invert_information_of<Eigen::Dynamic>(F, max_condition, condition);
  }
}

}  // namespace mgtcal::joint
