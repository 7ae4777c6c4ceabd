#include "app/paper_metrics.hpp"

#include <cmath>

namespace mgtcal::app {

double sample_sd(const std::vector<double>& x) {
  if (x.size() < 2) return kNaN;
  double mean = 0.0;
  for (double xi : x) mean += xi;
  mean /= static_cast<double>(x.size());
  double sum_sq = 0.0;
  for (double xi : x) sum_sq += (xi - mean) * (xi - mean);
  return std::sqrt(sum_sq / static_cast<double>(x.size() - 1));
}

Vec3 sample_sd(const std::vector<Vec3>& x) {
  Vec3 sd;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> component;
    for (const Vec3& xi : x) component.push_back(xi(k));
    sd(k) = sample_sd(component);
  }
  return sd;
}

double total_field_sd_nT(const Experiment& e, const IntrinsicParams& p, std::size_t v) {
  std::vector<double> F;
  for (const Sample& s : e.samples) F.push_back(p.apply(s.raw_nT[v]).norm());
  return sample_sd(F);
}

Vec3 rmsd_to_sensor1_nT(const Experiment& e, const Calibration& c, std::size_t v) {
  Vec3 sum_sq = Vec3::Zero();
  for (const Sample& s : e.samples) sum_sq += (c.to_array(v, s.raw_nT[v]) - c.to_array(0, s.raw_nT[0])).cwiseAbs2();
  return (sum_sq / static_cast<double>(e.samples.size())).cwiseSqrt();
}

Vec3 common_frame_sd_nT(const Experiment& e, const Calibration& c) {
  std::vector<Vec3> B_nav;
  for (const Sample& s : e.samples) B_nav.push_back(C_nav_ins_from_attitude(s.ins_deg) * c.R_ins_array * c.array_mean(s.raw_nT));
  return sample_sd(B_nav);
}

}  // namespace mgtcal::app
