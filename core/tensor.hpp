#pragma once
// Magnetic gradient tensor G = grad B, G(i, j) = dB_j / dx_i (paper eqs. 1 to 4), nT/m.
#include <vector>

#include "core/dataset.hpp"

namespace mgtcal {

/// Paper eq. (5): finite differences across the cross array (S1 +x, S2 +y, S3 -x, S4 -y),
/// readings in the array frame. Exact only for a field linear across the array.
Mat3 tensor_cross_nT_per_m(const std::vector<Vec3>& B_array_nT, double baseline_m);

/// Least squares for any geometry: B_v = B_0 + G^T r_v with G symmetric and traceless
/// (five unknowns) plus B_0 (three). Needs positions that span the three axes or, for a
/// planar array, the two in-plane axes (the out-of-plane column then follows from symmetry and
/// zero trace). Returns NaN entries when the positions cannot determine G.
Mat3 tensor_least_squares_nT_per_m(const std::vector<Vec3>& B_array_nT, const std::vector<Vec3>& position_array_m);

/// eq. (5) when the geometry is the paper's cross, least squares otherwise.
Mat3 gradient_tensor_nT_per_m(const std::vector<Vec3>& B_array_nT, const ArrayGeometry& geometry);

/// gradient_tensor_nT_per_m of one geometry, its formula chosen once for many samples.
class GradientTensor {
 public:
  explicit GradientTensor(const ArrayGeometry& geometry);  ///< the geometry must outlive it
  Mat3 operator()(const std::vector<Vec3>& B_array_nT) const;

 private:
  const ArrayGeometry& geometry_;
  double cross_baseline_m_;  ///< NaN unless the geometry is the paper's cross
};

/// Single-point localisation of a point dipole: Euler deconvolution with structural index 3 in
/// the closed form of Nara, Suzuki and Ando, "A closed-form formula for magnetic dipole
/// localization by measurement of its magnetic field and spatial gradients", IEEE Trans. Magn.
/// 42(10), 2006 (doi:10.1109/TMAG.2006.879151). A dipole's field is homogeneous of degree -3 in
/// r = p - p_dipole, so Euler's equation (r . grad) B = -3 B reads G r = -3 B (G symmetric), and
///   p_dipole - p = 3 G^-1 B.
/// B is the anomaly field (the background removed) and G its tensor at p, both in one frame;
/// returns the offset in that frame, metres, or NaN when G is singular.
Vec3 dipole_offset_m(const Mat3& G_nT_per_m, const Vec3& B_anomaly_nT);

}  // namespace mgtcal
