#pragma once
// Stage 2, integrated: one general linear model from sensor v's RAW readings straight to
// sensor 1's calibrated (array) frame,
//   B_1 = M (Bm_v - o),   M a general 3x3 matrix, o an offset (nT),
// which absorbs sensor v's intrinsic errors (stage 1) and its misalignment (stage 2) at once,
// objective 1/N sum_s ||M (Bm_v^s - o) - B_1^s||^2. It is linear in (M, c) with c = -M o, so
// ordinary least squares on the design [Bm^T 1] gives the global minimum; the LM refinement
// through the back-end (12 parameters) then yields the covariance in (M, o) and, with a Huber
// loss (solver.huber_scale > 0), a robust fit that least squares cannot give.
//
// In the pipeline the result replaces sensor v's intrinsic calibration (Q = M without the
// pattern of eq. 8, h = o) and sets R_array_sensor[v] = I.
//
// Status: Unobservable when the raw readings do not span three dimensions about their mean
// (e.g. a single-axis sweep: the readings lie on a plane, and M's column along its normal
// trades off against o). Summary: cost in nT^2 at the solver's start (the least-squares
// answer) and end; covariance 12x12, rows M (row-major, dimensionless) then o (nT).
#include <string>

#include "estimators/inputs.hpp"
#include "estimators/options_reader.hpp"
#include "estimators/result.hpp"
#include "estimators/solver/least_squares.hpp"

namespace mgtcal {

/// Stage 2 `integrated` result for one sensor.
struct IntegratedResult {
  IntrinsicParams params;  ///< Q = M (general, no pattern), h_nT = o
  SolveSummary summary;
};

namespace integrated {

/// The model as residual blocks: block s is sqrt(2/N) (M (Bm^s - S x_o) - B_1^s) / S with
/// parameters x = (M row-major, x_o = o / S), S the RMS norm of the raw readings, so that every
/// parameter and the cost (the objective above over S^2) are of order one (rotation_fit.hpp).
/// Holds a reference to the data.
class LinearModel {
 public:
  static constexpr int kBlockSize = 3;
  static constexpr int kParameters = 12;
  static constexpr bool kHasAnalyticJacobian = true;

  explicit LinearModel(const IntegratedData& data);
  int num_blocks() const { return static_cast<int>(data_.raw_sensor_nT.size()); }
  double residual_per_nT(int) const { return weight_; }
  double scale_nT() const { return scale_nT_; }

  template <class T>
  bool operator()(int block, const T* x, T* r) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 3, Eigen::RowMajor>> M(x);
    const Eigen::Matrix<T, 3, 1> o(T(scale_nT_) * x[9], T(scale_nT_) * x[10], T(scale_nT_) * x[11]);
    const Eigen::Matrix<T, 3, 1> e =
        M * (data_.raw_sensor_nT[block].template cast<T>() - o) - data_.B_reference_nT[block].template cast<T>();
    for (int k = 0; k < 3; ++k) r[k] = T(weight_) * e[k];
    return true;
  }

  /// M and o (nT) at x.
  struct Point {
    Mat3 M;
    Vec3 o_nT;
  };
  Point point(const double* x) const;
  /// dr/dM_jk = w e_j (Bm - o)_k, dr/dx_o = -w S M, w = sqrt(2/N) / S.
  bool jacobian(const Point& p, int block, double* r, double* J_row_major) const;

 private:
  const IntegratedData& data_;
  double scale_nT_;
  double weight_;  ///< sqrt(2/N) / S
};

struct Options {
  SolverOptions solver;  ///< default: LM by ceres::TinySolver ("ceres" for ceres::Solver)
  double rank_tolerance =
      1e-10;  ///< default 1e-10: relative smallest singular value of the column-scaled design below which the fit is unobservable
  double max_condition_number = 1e3;  ///< default 1e3: Jacobian condition above which the answer is IllConditioned
  std::string validate() const;
  void read(OptionReader& reader);
};

IntegratedResult estimate(const IntegratedData& data, const Options& options = {});

}  // namespace integrated
}  // namespace mgtcal
