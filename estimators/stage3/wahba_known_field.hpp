#pragma once
// Stage 3, Wahba's problem with the navigation-frame field given (a geomagnetic model's
// B_nav_nT): each sample is a vector pair, B_i in the array frame and C_i^T B_nav in the ins
// frame, and
//   min over rotations R of  1/m sum_i ||C_i R B_i - B_nav||^2 = 1/m sum_i ||R B_i - C_i^T B_nav||^2
// is one SVD (orthogonal Procrustes; Davenport's q-method and Markley's SVD method solve the
// same problem; see estimators/stage2/rotation_fit.hpp for the solution and its covariance).
//
// What it determines. Two non-parallel readings fix R: a single sweep suffices (unless the field
// is along its axis), unlike every method that leaves the field free. The price is that it uses
// the full attitude, INS heading errors included, and the model field: an error in B_nav_nT's
// direction goes straight into R (a magnitude error only into the cost).
//
// Summary: cost in nT^2 (initial at R = I); covariance of the left rotation vector (rad^2) with
// the residual variance estimated from the data (sensor noise and INS attitude noise alike).
#include <string>

#include "estimators/inputs.hpp"
#include "estimators/options_reader.hpp"
#include "estimators/result.hpp"
#include "estimators/stage2/rotation_fit.hpp"
#include "estimators/stage3/observability.hpp"

namespace mgtcal::wahba_known_field {

/// rank_tolerance and max_condition_number as kabsch's (rotation_fit.hpp), and:
struct Options : rotation_fit::ProcrustesOptions {
  observability::Options observability;  ///< default: see observability.hpp
  std::string validate() const;
  void read(OptionReader& reader);
};

/// R = R_ins_array: B_ins = R B_array. Needs data.B_nav_nT.
RotationResult estimate(const InsData& data, const Options& options = {});

}  // namespace mgtcal::wahba_known_field
