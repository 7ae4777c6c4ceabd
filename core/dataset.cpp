#include "core/dataset.hpp"

#include <array>
#include <cmath>
#include <stdexcept>

namespace mgtcal {

std::string to_string(ExperimentKind kind) {
  switch (kind) {
    case ExperimentKind::Intrinsic:
      return "intrinsic";
    case ExperimentKind::InterSensor:
      return "inter_sensor";
    case ExperimentKind::InsAlignment:
      return "ins_alignment";
    case ExperimentKind::Validation:
      return "validation";
  }
  return "unknown";
}

ExperimentKind experiment_kind_from_string(const std::string& text) {
  for (auto kind : {ExperimentKind::Intrinsic, ExperimentKind::InterSensor, ExperimentKind::InsAlignment,
                    ExperimentKind::Validation}) {
    if (to_string(kind) == text) return kind;
  }
  throw std::invalid_argument("unknown experiment kind '" + text +
                              "' (expected intrinsic, inter_sensor, ins_alignment or validation)");
}

namespace {

/// The paper's cross of pairs baseline_m apart: S1 at +x, S2 at +y, S3 at -x, S4 at -y.
std::array<Vec3, 4> cross_positions_m(double baseline_m) {
  const double r = 0.5 * baseline_m;
  return {Vec3(r, 0, 0), Vec3(0, r, 0), Vec3(-r, 0, 0), Vec3(0, -r, 0)};
}

}  // namespace

ArrayGeometry ArrayGeometry::cross(double baseline_m) {
  const std::array<Vec3, 4> p = cross_positions_m(baseline_m);
  return ArrayGeometry{{p.begin(), p.end()}};
}

double ArrayGeometry::cross_baseline_m() const {
  if (sensor_count() != 4) return kNaN;
  const double d = position_array_m[0].x() - position_array_m[2].x();
  // Without building an ArrayGeometry (a heap allocation): gradient_tensor_nT_per_m asks per call.
  const std::array<Vec3, 4> ideal = cross_positions_m(d);
  for (std::size_t v = 0; v < 4; ++v) {
    if ((position_array_m[v] - ideal[v]).norm() > 1e-12 * std::abs(d)) return kNaN;
  }
  return d > 0 ? d : kNaN;
}

Calibration Calibration::identity(std::size_t sensors) {
  Calibration c;
  c.intrinsic.assign(sensors, IntrinsicParams{});
  c.R_array_sensor.assign(sensors, Mat3::Identity());
  return c;
}

Vec3 Calibration::to_array(std::size_t v, const Vec3& raw_nT) const {
  return R_array_sensor[v] * intrinsic[v].apply(raw_nT);
}

std::vector<Vec3> Calibration::to_array(const std::vector<Vec3>& raw_nT) const {
  std::vector<Vec3> out(raw_nT.size());
  for (std::size_t v = 0; v < raw_nT.size(); ++v) out[v] = to_array(v, raw_nT[v]);
  return out;
}

Vec3 centroid_field_nT(const std::vector<Vec3>& B_array_nT) {
  Vec3 sum = Vec3::Zero();
  for (const Vec3& b : B_array_nT) sum += b;
  return sum / static_cast<double>(B_array_nT.size());
}

Vec3 Calibration::array_mean(const std::vector<Vec3>& raw_nT) const { return centroid_field_nT(to_array(raw_nT)); }

Vec3 Calibration::to_ins(std::size_t v, const Vec3& raw_nT) const { return R_ins_array * to_array(v, raw_nT); }

Vec3 Calibration::to_nav(std::size_t v, const Vec3& raw_nT, const InsAttitudeDeg& ins) const {
  return C_nav_ins_from_attitude(ins) * to_ins(v, raw_nT);
}

const Experiment* Dataset::find(ExperimentKind kind) const {
  for (const auto& e : experiments) {
    if (e.kind == kind) return &e;
  }
  return nullptr;
}

std::vector<const Experiment*> Dataset::all(ExperimentKind kind) const {
  std::vector<const Experiment*> out;
  for (const auto& e : experiments) {
    if (e.kind == kind) out.push_back(&e);
  }
  return out;
}

}  // namespace mgtcal
