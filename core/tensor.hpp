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

}  // namespace mgtcal
