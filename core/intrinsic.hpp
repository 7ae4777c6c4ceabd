#pragma once
// Intrinsic fluxgate errors (paper section 3.1).
//
// Measurement model: Bm = K T B + h + noise, where B is the field in the sensor's ideal
// orthogonal frame, the rows of T are the unit sensing axes x_m, y_m, z_m written in that
// frame, K = diag(kx, ky, kz) the scale factors and h the zero offsets (nT).
//   z_m = (0, 0, 1)                                  (z_m defines the frame's z axis)
//   x_m = (cos a, 0, sin a)                          (x_m lies in the xOz plane)
//   y_m = (sin g cos b, cos g cos b, sin b)          (g: azimuth of y_m from y, b: elevation)
// Calibration model (eqs. 8, 9): B = Q (Bm - h) with Q = (K T)^-1, which has the pattern
//   [q11 0 q13; q21 q22 q23; 0 0 q33].
#include <string>

#include "core/frames.hpp"

namespace mgtcal {

/// The physical description of one fluxgate's intrinsic errors.
struct IntrinsicErrors {
  double alpha_rad = 0.0;         ///< elevation of x_m out of the xOy plane, towards z
  double beta_rad = 0.0;          ///< elevation of y_m out of the xOy plane, towards z
  double gamma_rad = 0.0;         ///< azimuth of y_m's projection from y, towards x
  Vec3 scale = Vec3::Ones();      ///< kx, ky, kz (dimensionless, 1 = ideal)
  Vec3 offset_nT = Vec3::Zero();  ///< hx, hy, hz
};

/// The paper's calibration parameters of one fluxgate: B = Q (Bm - h).
struct IntrinsicParams {
  Mat3 Q = Mat3::Identity();  ///< pattern of eq. (8), positive diagonal
  Vec3 h_nT = Vec3::Zero();   ///< zero offsets

  /// Calibrated field in the sensor frame from a raw reading (eq. 9).
  Vec3 apply(const Vec3& raw_nT) const { return Q * (raw_nT - h_nT); }
  /// Raw reading that the calibrated field B would produce (noise-free inverse of eq. 9).
  Vec3 distort(const Vec3& B_sensor_nT) const;
};

/// Sensing-axis matrix T (rows x_m, y_m, z_m).
Mat3 sensing_axes(const IntrinsicErrors& e);
IntrinsicParams to_params(const IntrinsicErrors& e);
/// Inverse of to_params. Requires Q^-1 to have the pattern of K T (zero (0,1), (2,0), (2,1)).
IntrinsicErrors to_errors(const IntrinsicParams& p);

/// Largest deviation of Q from the pattern of eq. (8), relative to the norm of Q.
double pattern_violation(const Mat3& Q);

/// Q with the pattern of eq. (8) and positive diagonal such that Q^T Q = A, or false if A is
/// not positive definite. The pattern is upper triangular in the axis order (y, x, z), so Q is
/// a permuted Cholesky factor of A: unique, which fixes the rotation that a magnitude-only
/// calibration leaves free.
bool pattern_factor(const Mat3& A, Mat3* Q);

}  // namespace mgtcal
