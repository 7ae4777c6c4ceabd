#include <gtest/gtest.h>

#include "estimators/stage3/observability.hpp"
#include "synthetic.hpp"

namespace mgtcal {
namespace {

using observability::Needs;

observability::Report analysed(const InsData& data) {
  return observability::analyse(data, observability::ins_rotations(data), {});
}

std::optional<rotation_fit::InputProblem> checked(const InsData& data, Needs needs, std::size_t min_samples,
                                                  const observability::Options& options = {}) {
  return observability::check(data, observability::ins_rotations(data), needs, min_samples, options);
}

InsData two_sweeps(double attitude_noise_deg = 0.0) {
  std::mt19937_64 rng(1);
  return synthetic::ins(synthetic::sweeps("zx", 10.0), synthetic::true_R_ins_array(), 1.0, attitude_noise_deg, rng,
                        true);
}

TEST(Stage3Observability, TwoSweepsGiveTwoAxes) {
  EXPECT_EQ(analysed(two_sweeps(0.5)).rotation_axes, 2);  // with INS noise too
  const InsData data = two_sweeps();
  const observability::Report report = analysed(data);
  EXPECT_EQ(report.rotation_axes, 2);
  EXPECT_EQ(report.field_directions, 2);
  EXPECT_FALSE(checked(data, Needs::TwoRotationAxes, 3).has_value());
  EXPECT_FALSE(checked(data, Needs::TwoFieldDirections, 3).has_value());
}

// A turntable sweep about array axis a turns the ins frame about R_ins_array e_a: that is the
// free direction, and a known field still fixes R. INS noise of 0.5 deg (more than the paper
// scenario's) tilts the axes of the small turns by many degrees; it must not pass for a second
// axis (it did, and wahba then returned errors of 80 deg as Converged).
TEST(Stage3Observability, OneSweepLeavesItsAxisFree) {
  for (double noise_deg : {0.0, 0.01, 0.5}) {
    std::mt19937_64 rng(2);
    const InsData data =
        synthetic::ins(synthetic::sweeps("z", 10.0), synthetic::true_R_ins_array(), 1.0, noise_deg, rng, true);
    const observability::Report report = analysed(data);
    EXPECT_EQ(report.rotation_axes, 1) << "INS noise " << noise_deg;
    const Vec3 axis = synthetic::true_R_ins_array() * Vec3::UnitZ();
    // Noise of sigma on each angle tilts a relative rotation of theta by ~ sigma / theta: the
    // principal axis, averaged over 35 rotations of 10 to 350 deg, is far closer.
    const double tolerance_rad = noise_deg == 0.0 ? 1e-9 : deg_to_rad(noise_deg);
    EXPECT_LT(std::acos(std::min(1.0, std::abs(report.axis_ins.dot(axis)))), tolerance_rad);

    const auto problem = checked(data, Needs::TwoRotationAxes, 3);
    ASSERT_TRUE(problem.has_value());
    EXPECT_EQ(problem->status, Status::Unobservable);
    EXPECT_NE(problem->reason.find("one axis"), std::string::npos) << problem->reason;
    EXPECT_FALSE(checked(data, Needs::TwoFieldDirections, 3).has_value());
  }
}

TEST(Stage3Observability, IdenticalPosesDetermineNothing) {
  std::mt19937_64 rng(3);
  const std::vector<synthetic::Pose> poses(12, synthetic::Pose{synthetic::mounting('z'), 0});
  const InsData data = synthetic::ins(poses, synthetic::true_R_ins_array(), 0.0, 0.0, rng, true);
  const observability::Report report = analysed(data);
  EXPECT_EQ(report.rotation_axes, 0);
  EXPECT_EQ(report.field_directions, 1);
  for (Needs needs : {Needs::TwoRotationAxes, Needs::TwoFieldDirections}) {
    const auto problem = checked(data, needs, 3);
    ASSERT_TRUE(problem.has_value());
    EXPECT_EQ(problem->status, Status::Unobservable) << problem->reason;
  }
}

TEST(Stage3Observability, BadInputIsReported) {
  InsData nan_attitude = two_sweeps();
  nan_attitude.ins_deg[4].yaw_deg = kNaN;
  auto problem = checked(nan_attitude, Needs::TwoRotationAxes, 3);
  ASSERT_TRUE(problem.has_value());
  EXPECT_EQ(problem->status, Status::BadInput);
  EXPECT_NE(problem->reason.find("ins_deg[4]"), std::string::npos);

  InsData nan_field = two_sweeps();
  nan_field.B_array_nT[9].x() = kNaN;
  problem = checked(nan_field, Needs::TwoRotationAxes, 3);
  ASSERT_TRUE(problem.has_value());
  EXPECT_NE(problem->reason.find("B_array_nT[9]"), std::string::npos);

  InsData mismatched = two_sweeps();
  mismatched.ins_deg.pop_back();
  EXPECT_EQ(checked(mismatched, Needs::TwoRotationAxes, 3)->status, Status::BadInput);

  InsData no_field = two_sweeps();
  no_field.B_nav_nT.reset();
  EXPECT_EQ(checked(no_field, Needs::TwoFieldDirections, 3)->status, Status::BadInput);

  EXPECT_EQ(checked(two_sweeps(), Needs::TwoRotationAxes, 1000)->status, Status::TooFewSamples);
}

TEST(Stage3Observability, BadOptionsNameTheField) {
  observability::Options options;
  EXPECT_EQ(options.validate(), "");
  options.min_rotation_deg = 0.0;
  EXPECT_NE(options.validate().find("min_rotation_deg"), std::string::npos);
  options = {};
  options.min_axis_separation_deg = 90.0;
  EXPECT_NE(options.validate().find("min_axis_separation_deg"), std::string::npos);
  options = {};
  options.min_off_axis_rotation_deg = 0.0;
  EXPECT_NE(options.validate().find("min_off_axis_rotation_deg"), std::string::npos);
  options = {};
  options.min_field_spread_deg = -1.0;
  EXPECT_NE(options.validate().find("min_field_spread_deg"), std::string::npos);
  EXPECT_EQ(checked(two_sweeps(), Needs::TwoRotationAxes, 3, options)->status, Status::BadInput);
}

}  // namespace
}  // namespace mgtcal
