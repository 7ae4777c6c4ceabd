#pragma once
// The paper's three "before / after" figures, computed from recorded data and a calibration
// alone (no truth needed), so they apply to real recordings as well as to simulated ones.
#include <vector>

#include "core/dataset.hpp"

namespace mgtcal::app {

/// Table 1: standard deviation over the samples of sensor v's total field |Q (raw - h)|.
double total_field_sd_nT(const Experiment& experiment, const IntrinsicParams& intrinsic, std::size_t v);

/// Table 2, eq. (36): RMSD per array axis between sensor v and sensor 1, both in the array frame.
Vec3 rmsd_to_sensor1_nT(const Experiment& experiment, const Calibration& calibration, std::size_t v);

/// Table 3: standard deviation per nav axis (E, N, U) of the array-mean reading turned into nav
/// by the INS-reported attitude, C_nav_ins R_ins_array B_array.
Vec3 common_frame_sd_nT(const Experiment& experiment, const Calibration& calibration);

/// Sample standard deviation (n - 1 in the denominator); NaN for fewer than two values.
double sample_sd(const std::vector<double>& x);
/// Per component.
Vec3 sample_sd(const std::vector<Vec3>& x);

}  // namespace mgtcal::app
