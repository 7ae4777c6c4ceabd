#include "sim/plans.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>

namespace mgtcal::sim {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

Vec3 axis_vector(ArrayAxis a) {
  return a == ArrayAxis::X ? Vec3::UnitX() : a == ArrayAxis::Y ? Vec3::UnitY() : Vec3::UnitZ();
}

TEST(Plans, MountingPutsTheChosenArrayAxisUp) {
  for (ArrayAxis a : {ArrayAxis::X, ArrayAxis::Y, ArrayAxis::Z}) {
    const Mat3 M = mounting_rotation(a);
    EXPECT_NEAR((M * axis_vector(a) - Vec3::UnitZ()).norm(), 0.0, 4 * kEps) << to_string(a);
    EXPECT_NEAR((M.transpose() * M - Mat3::Identity()).norm(), 0.0, 8 * kEps);
    EXPECT_NEAR(M.determinant(), 1.0, 8 * kEps);
  }
}

void expect_paper_plan(const ExperimentPlan& plan, ExperimentKind kind, std::size_t sweeps, std::size_t poses) {
  EXPECT_EQ(plan.kind, kind);
  EXPECT_FALSE(plan.validate()) << plan.validate()->message;
  EXPECT_EQ(plan.pose_count(), poses);
  RandomStream rng(StreamId{7, 0, 3}, 1);
  const std::vector<Pose> realized = realize_poses(plan.poses, Mat3::Identity(), rng);
  ASSERT_EQ(realized.size(), poses);
  std::map<int, std::size_t> per_sweep;
  for (const auto& p : realized) ++per_sweep[p.sweep];
  ASSERT_EQ(per_sweep.size(), sweeps);
  for (std::size_t s = 0; s < sweeps; ++s) EXPECT_EQ(per_sweep[static_cast<int>(s)], poses / sweeps) << "sweep " << s;
}

TEST(Plans, PaperPlansHave36And72And72PosesInTheirSweeps) {
  expect_paper_plan(paper_intrinsic_plan(), ExperimentKind::Intrinsic, 3, 36);
  expect_paper_plan(paper_inter_sensor_plan(), ExperimentKind::InterSensor, 3, 72);
  expect_paper_plan(paper_ins_alignment_plan(), ExperimentKind::InsAlignment, 2, 72);
}

TEST(Plans, SweepTurnsByTheStepAboutNavUpWithTheChosenAxisUp) {
  SweepPlan plan;
  plan.axes = {ArrayAxis::X, ArrayAxis::Y, ArrayAxis::Z};
  plan.step_deg = 45.0;
  const Mat3 R_ins_array = so3_exp(Vec3(0.02, -0.05, 0.03));
  RandomStream rng(StreamId{1, 2, 3}, 4);
  const std::vector<Pose> poses = realize_poses(plan, R_ins_array, rng);
  ASSERT_EQ(poses.size(), 24u);
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const Mat3 C_nav_array = poses[k].C_nav_ins * R_ins_array;
    const ArrayAxis axis = plan.axes[static_cast<std::size_t>(poses[k].sweep)];
    EXPECT_NEAR((C_nav_array * axis_vector(axis) - Vec3::UnitZ()).norm(), 0.0, 16 * kEps);
    if (k % 8 != 0) {
      const Mat3 previous = poses[k - 1].C_nav_ins * R_ins_array;
      EXPECT_NEAR((C_nav_array - Rz(deg_to_rad(45.0)) * previous).norm(), 0.0, 32 * kEps) << "pose " << k;
    }
  }
}

TEST(Plans, MountingTiltTiltsTheAxisByTheDrawnAngle) {
  SweepPlan plan;
  plan.axes = {ArrayAxis::Z};
  plan.step_deg = 90.0;
  plan.mounting_tilt_deg = Spread::fixed(0.5);
  RandomStream rng(StreamId{1, 0, 0}, 1);
  for (const auto& p : realize_poses(plan, Mat3::Identity(), rng)) {
    const double tilt_rad = std::acos(std::clamp((p.C_nav_ins * Vec3::UnitZ()).z(), -1.0, 1.0));
    EXPECT_NEAR(tilt_rad, deg_to_rad(0.5), 1e-12);
  }
}

TEST(Plans, TableAngleErrorPerturbsTheSteps) {
  SweepPlan plan;
  plan.axes = {ArrayAxis::Z};
  plan.step_deg = 10.0;
  plan.table_angle_error_deg = Spread::normal(0.0, 0.2);
  RandomStream rng(StreamId{1, 0, 0}, 1);
  const std::vector<Pose> poses = realize_poses(plan, Mat3::Identity(), rng);
  double sum_sq = 0.0;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const InsAttitudeDeg a = attitude_from_C_nav_ins(poses[k].C_nav_ins);
    const double error = std::remainder(a.yaw_deg - 10.0 * static_cast<double>(k), 360.0);
    sum_sq += error * error;
  }
  const double rms = std::sqrt(sum_sq / static_cast<double>(poses.size()));
  // 36 draws of sd 0.2: the sample rms lies within a factor 1.6 of it with overwhelming probability.
  EXPECT_GT(rms, 0.2 / 1.6);
  EXPECT_LT(rms, 0.2 * 1.6);
}

TEST(Plans, ExplicitAttitudesArePassedThrough) {
  AttitudeListPlan list;
  list.true_deg = {{10.0, -20.0, 30.0}, {0.0, 0.0, 90.0}};
  RandomStream rng(StreamId{}, 0);
  const std::vector<Pose> poses = realize_poses(list, so3_exp(Vec3(0.1, 0, 0)), rng);
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_EQ(poses[0].C_nav_ins, C_nav_ins_from_attitude(list.true_deg[0]));
  EXPECT_EQ(poses[1].sweep, kNoSweep);
}

/// The problem `plan` has, as "path: message" ("" if none).
std::string problem_of(const ExperimentPlan& plan) {
  const Validation problem = plan.validate();
  return problem ? problem->path + ": " + problem->message : "";
}

// The key path of the field at fault comes with the message, so that a reader need not parse it.
TEST(Plans, ValidationNamesTheProblemAndItsField) {
  ExperimentPlan plan = paper_intrinsic_plan();
  std::get<SweepPlan>(plan.poses).step_deg = 7.0;
  EXPECT_EQ(problem_of(plan), "poses.step_deg: experiment 'intrinsic': step_deg must divide 360");
  std::get<SweepPlan>(plan.poses).step_deg = 30.0;
  std::get<SweepPlan>(plan.poses).axes.clear();
  EXPECT_EQ(problem_of(plan), "poses.axes: experiment 'intrinsic': sweep plan has no axes");
  plan.poses = RandomAttitudePlan{0};
  EXPECT_EQ(problem_of(plan), "poses: experiment 'intrinsic': has no poses");
  plan.poses = SweepPlan{};
  plan.seconds_per_pose = -1.0;
  EXPECT_EQ(problem_of(plan), "seconds_per_pose: experiment 'intrinsic': seconds_per_pose must be >= 0");
  plan.name.clear();
  EXPECT_EQ(problem_of(plan), ": an experiment has an empty name");
}

}  // namespace
}  // namespace mgtcal::sim
