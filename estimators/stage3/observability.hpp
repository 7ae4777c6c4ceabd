#pragma once
// What the stage-3 data can determine about R_ins_array, decided before any solving.
//
// Every stage-3 model says that the navigation-frame field is constant:
//   C_i R B_i = B_nav   (C_i = C_nav_ins of sample i, B_i = B_array_nT[i], R = R_ins_array).
// Perturb the answer on the left, R' = Q R with Q a rotation about the ins-frame axis q. Then
// C_i R' B_i = (C_i Q C_i^T) B_nav, a rotation of B_nav about the nav-frame axis C_i q.
//  * Methods that leave the navigation field free (plane_normal, dot_product, wahba) cannot see
//    Q if C_i q is the same for every sample, i.e. if q is the axis of every relative INS
//    rotation C_j^T C_i: the rotated field is then just another constant field. A single
//    rotation axis (one turntable sweep, or several sweeps about the same ins axis) therefore
//    leaves the rotation of R about that axis free; two non-parallel axes fix R.
//  * Methods given B_nav (wahba_known_field) need only two non-parallel readings B_i, as in
//    any vector-pair attitude problem: one sweep suffices unless the field is along its axis.
// All poses identical fails both. The relative rotations are taken from sample 0; for a
// single axis every pair shares it, so the verdict does not depend on the choice.
// INS attitude noise gives every relative rotation a small component off the sweep's axis
// (about the noise, whatever the turn): the test is on that component in degrees, not on the
// direction of the rotation's axis, which noise tilts by noise / turn and so wildly for small
// turns. A second axis counts only when some relative rotation has more than
// min_off_axis_rotation_deg about directions across the principal axis.
#include <optional>
#include <string>
#include <vector>

#include "estimators/inputs.hpp"
#include "estimators/options_reader.hpp"
#include "estimators/stage2/rotation_fit.hpp"

namespace mgtcal::observability {

struct Options {
  double min_rotation_deg = 1.0;  ///< default 1: relative INS rotations smaller than this are not turns (INS noise)
  double min_axis_separation_deg = 5.0;  ///< default 5: sweep axes (plane normals) closer than this count as one axis
  double min_off_axis_rotation_deg =
      5.0;  ///< default 5: rotation across the principal axis up to this is INS noise, not a second axis
  double min_field_spread_deg = 1.0;  ///< default 1: readings within this of one direction count as parallel
  std::string validate() const;
  void read(OptionReader& reader);
};

struct Report {
  int rotation_axes = 0;              ///< independent axes of the relative INS rotations: 0, 1, or 2 (two or more)
  Vec3 axis_ins = Vec3::Zero();       ///< principal rotation axis (ins frame); the free direction if rotation_axes == 1
  double largest_rotation_deg = 0.0;  ///< largest relative rotation from sample 0
  double off_axis_rotation_deg = 0.0;  ///< largest component of a relative rotation across axis_ins
  int field_directions = 0;            ///< 0 (no readings), 1 (all parallel), 2 (two or more directions)
  double field_spread_deg = 0.0;       ///< largest angle of a reading from the principal field direction
};
/// C_nav_ins: ins_rotations(data), which every estimator needs as well and computes once.
Report analyse(const InsData& data, const std::vector<Mat3>& C_nav_ins, const Options& options);

enum class Needs {
  TwoRotationAxes,     ///< the navigation field is free (plane_normal, dot_product, wahba)
  TwoFieldDirections,  ///< the navigation field is given (wahba_known_field)
};

/// The failure that a method with these needs must return instead of a rotation: BadInput
/// (mismatched lengths, a non-finite value, B_nav_nT missing when given-field), TooFewSamples,
/// Unobservable (with the free axis); nullopt when the data can determine R.
std::optional<rotation_fit::InputProblem> check(const InsData& data, const std::vector<Mat3>& C_nav_ins, Needs needs,
                                                std::size_t min_samples, const Options& options);

/// What every stage-3 estimate() checks before solving: its options (BadInput, naming the
/// field), then check() above. The failed result, or nullopt when the solve may go ahead.
template <class MethodOptions>
std::optional<RotationResult> early_failure(const InsData& data, const std::vector<Mat3>& C_nav_ins,
                                            const MethodOptions& options, Needs needs, std::size_t min_samples) {
  if (const std::string problem = options.validate(); !problem.empty())
    return rotation_fit::failure(Status::BadInput, problem);
  if (const auto problem = check(data, C_nav_ins, needs, min_samples, options.observability))
    return rotation_fit::failure(*problem);
  return std::nullopt;
}

/// C_nav_ins of every sample.
std::vector<Mat3> ins_rotations(const InsData& data);

}  // namespace mgtcal::observability
