#include "core/dataset.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace mgtcal {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

TEST(Dataset, CrossGeometryPositions) {
  const ArrayGeometry g = ArrayGeometry::cross(0.6);
  ASSERT_EQ(g.sensor_count(), 4u);
  EXPECT_EQ(g.position_array_m[0], Vec3(0.3, 0, 0));
  EXPECT_EQ(g.position_array_m[1], Vec3(0, 0.3, 0));
  EXPECT_EQ(g.position_array_m[2], Vec3(-0.3, 0, 0));
  EXPECT_EQ(g.position_array_m[3], Vec3(0, -0.3, 0));
  EXPECT_EQ(g.cross_baseline_m(), 0.6);
}

TEST(Dataset, CrossBaselineIsNaNForOtherGeometries) {
  ArrayGeometry moved = ArrayGeometry::cross(0.6);
  moved.position_array_m[1].z() += 1e-3;
  EXPECT_TRUE(std::isnan(moved.cross_baseline_m()));

  ArrayGeometry three = ArrayGeometry::cross(0.6);
  three.position_array_m.pop_back();
  EXPECT_TRUE(std::isnan(three.cross_baseline_m()));

  // S1 on -x: a mirrored cross is not the paper's numbering.
  EXPECT_TRUE(std::isnan(ArrayGeometry::cross(-0.6).cross_baseline_m()));

  ArrayGeometry swapped = ArrayGeometry::cross(0.6);
  std::swap(swapped.position_array_m[1], swapped.position_array_m[3]);
  EXPECT_TRUE(std::isnan(swapped.cross_baseline_m()));
}

Calibration sample_calibration() {
  Calibration c = Calibration::identity(2);
  c.intrinsic[1].Q << 1.02, 0.0, 0.01, -0.02, 0.98, 0.005, 0.0, 0.0, 1.01;
  c.intrinsic[1].h_nT = Vec3(120.0, -40.0, 15.0);
  c.R_array_sensor[1] = euler_zyx_matrix(EulerZYX{0.01, -0.02, 0.03});
  c.R_ins_array = euler_zyx_matrix(EulerZYX{-0.005, 0.004, 0.5});
  return c;
}

TEST(Dataset, CalibrationIdentityLeavesReadingsUnchanged) {
  const Calibration c = Calibration::identity(3);
  EXPECT_EQ(c.sensor_count(), 3u);
  const Vec3 raw(1.0, -2.0, 3.0);
  for (std::size_t v = 0; v < 3; ++v) EXPECT_EQ(c.to_ins(v, raw), raw);
}

TEST(Dataset, CalibrationComposesDocumentedProduct) {
  const Calibration c = sample_calibration();
  const Vec3 raw(21000.0, -3500.0, 43000.0);
  const InsAttitudeDeg ins{3.0, -4.0, 120.0};
  const Vec3 array = c.R_array_sensor[1] * c.intrinsic[1].Q * (raw - c.intrinsic[1].h_nT);
  const double tol = 16 * kEps * raw.norm();
  EXPECT_LT((c.to_array(1, raw) - array).norm(), tol);
  EXPECT_LT((c.to_ins(1, raw) - c.R_ins_array * array).norm(), tol);
  EXPECT_LT((c.to_nav(1, raw, ins) - C_nav_ins_from_attitude(ins) * c.R_ins_array * array).norm(), tol);

  const std::vector<Vec3> all = c.to_array({raw, raw});
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0], c.to_array(0, raw));
  EXPECT_EQ(all[1], c.to_array(1, raw));
}

TEST(Dataset, ExperimentKindStringsRoundTrip) {
  for (auto kind : {ExperimentKind::Intrinsic, ExperimentKind::InterSensor, ExperimentKind::InsAlignment,
                    ExperimentKind::Validation}) {
    EXPECT_EQ(experiment_kind_from_string(to_string(kind)), kind);
  }
  EXPECT_EQ(to_string(ExperimentKind::InterSensor), "inter_sensor");
  EXPECT_EQ(to_string(ExperimentKind::InsAlignment), "ins_alignment");
}

TEST(Dataset, UnknownExperimentKindThrows) {
  EXPECT_THROW(experiment_kind_from_string("Intrinsic"), std::invalid_argument);
  try {
    experiment_kind_from_string("turntable");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("turntable"), std::string::npos) << e.what();
  }
}

TEST(Dataset, FindAndAllSelectByKind) {
  Dataset d;
  d.experiments = {Experiment{ExperimentKind::Intrinsic, "a", {}}, Experiment{ExperimentKind::InsAlignment, "b", {}},
                   Experiment{ExperimentKind::InsAlignment, "c", {}}};
  ASSERT_NE(d.find(ExperimentKind::InsAlignment), nullptr);
  EXPECT_EQ(d.find(ExperimentKind::InsAlignment)->name, "b");
  EXPECT_EQ(d.find(ExperimentKind::Validation), nullptr);
  const auto alignment = d.all(ExperimentKind::InsAlignment);
  ASSERT_EQ(alignment.size(), 2u);
  EXPECT_EQ(alignment[1]->name, "c");
  EXPECT_TRUE(d.all(ExperimentKind::InterSensor).empty());
}

}  // namespace
}  // namespace mgtcal
