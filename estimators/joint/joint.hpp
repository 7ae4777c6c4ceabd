#pragma once
// The joint estimator: the maximum-likelihood estimate of the whole calibration at once (each
// fluxgate's nine intrinsic parameters, the inter-sensor rotations, the INS-to-array rotation)
// from every calibration experiment together, under the measurement model of
// estimators/joint/model.hpp (white fluxgate noise, scalar-reference noise, INS attitude noise),
// with each experiment's field direction and each sample's field magnitude and true attitude as
// nuisance parameters.
//
// Solved by ceres::Solver's Levenberg-Marquardt with a Schur linear solver: the per-sample
// blocks (4 parameters each) are eliminated first, leaving a dense system of the 12 n
// calibration parameters and 2 per experiment. It starts from a staged answer (`start`), which
// must be close enough for LM: a staged pipeline's calibration. Weights are the noise levels in
// the options (a data sheet's figures); ML is efficient only when they are right.
//
// Summary: costs are 1/2 the sum of squared whitened residuals (dimensionless, about half the
// residual count at the truth); condition number of the equilibrated information of the
// calibration and directions; covariance of the calibration's 12 n parameters in the layout of
// model.hpp (Q entries, h; rotation vectors on the left of each R), the marginal with the
// directions free.
#include <string>
#include <vector>

#include "estimators/joint/model.hpp"
#include "estimators/options_reader.hpp"
#include "estimators/result.hpp"

namespace mgtcal::joint {

struct Options {
  double fluxgate_noise_nT = 0.5;             ///< default 0.5 (every sensor; the Mag-03 class of the paper's scenario)
  double scalar_noise_nT = 0.05;              ///< default 0.05 (a CS-3 class cesium reference)
  double roll_noise_deg = 0.3;                ///< default 0.3 (a GNSS-aided INS of the CGI-430 class)
  double pitch_noise_deg = 0.3;               ///< default 0.3
  double yaw_noise_deg = 0.5;                 ///< default 0.5
  std::string linear_solver = "dense_schur";  ///< default dense_schur; or sparse_schur, iterative_schur
  int max_iterations = 50;                    ///< default 50 LM iterations
  double function_tolerance = 1e-12;          ///< default 1e-12: relative cost decrease that counts as converged
  /// Default 1e-12: a step this small relative to the calibration's parameters (Q, h, the
  /// rotations; not the field magnitudes of the nuisance, 1e3 times larger) counts as converged.
  double parameter_tolerance = 1e-12;
  double gradient_tolerance = 1e-14;   ///< default 1e-14: max-norm of the projected gradient
  double max_condition_number = 1e12;  ///< default 1e12: equilibrated information condition above which IllConditioned
  /// Default 3: a final RMS whitened residual above this is a wrong start or a wrong model
  /// (an outlier, a field gradient), not a fit: NotConverged. At the truth it is about 1.
  double max_rms_residual = 3.0;
  std::string validate() const;
  void read(OptionReader& reader);
  Noise noise(std::size_t sensors) const;
};

struct Data {
  std::vector<const Experiment*> experiments;  ///< the calibration experiments (not validation ones)
  std::size_t sensors = 0;
  Calibration start;  ///< the staged answer to start from
};
/// Every intrinsic, inter-sensor and INS-alignment experiment of the dataset, from `start`.
Data data(const Dataset& dataset, const Calibration& start);

struct Result {
  Calibration calibration;
  std::vector<Vec3> B_nav_direction;  ///< unit field direction per experiment (nav frame)
  SolveSummary summary;
};

Result estimate(const Data& data, const Options& options = {});

/// The start's field direction per experiment: the mean over samples of C_nav_ins R_ins R_v Q_v
/// (raw_v - h_v) over sensors, normalised.
std::vector<Vec3> start_directions(const std::vector<const Experiment*>& experiments, const Calibration& start);

}  // namespace mgtcal::joint
