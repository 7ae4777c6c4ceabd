#pragma once
// Stage 2, closed form: the global minimiser of objective (17),
//   F(R) = 1/N sum_s ||R B_v^s - B_1^s||^2,
// over all rotations, by orthogonal Procrustes (Kabsch): one SVD of H = sum_s B_1^s (B_v^s)^T
// with the determinant fixed to +1 (see estimators/stage2/rotation_fit.hpp for the solution, its
// observability and its first-order covariance). No starting point, no iterations: a competitor
// and a starting point for the paper's LM.
//
// Status: Unobservable when H has rank < 2 (all poses identical, or the field along one
// direction only); IllConditioned when the directions of the readings barely vary.
// Summary: cost = F (nT^2), initial at R = I; covariance of the left rotation vector (rad^2)
// with the residual variance estimated from the data, RSS / (3N - 3).
#include <string>

#include "estimators/inputs.hpp"
#include "estimators/options_reader.hpp"
#include "estimators/result.hpp"
#include "estimators/stage2/rotation_fit.hpp"

namespace mgtcal::kabsch {

/// rank_tolerance and max_condition_number (rotation_fit.hpp), nothing else.
struct Options : rotation_fit::ProcrustesOptions {};

/// R = R_array_sensor[v]: sensor v's frame to the array (sensor 1) frame.
RotationResult estimate(const InterSensorData& data, const Options& options = {});

/// Input checks of objective (17), shared by the stage-2 rotation estimators: equal lengths,
/// at least two samples, finite readings.
std::optional<rotation_fit::InputProblem> input_problem(const InterSensorData& data);

}  // namespace mgtcal::kabsch
