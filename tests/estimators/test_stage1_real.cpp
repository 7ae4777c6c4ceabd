// Stage 1 on the recordings people have: MEMS-like synthetic ones (large offsets, percent-level
// misfit, partial coverage, spikes) and a public recording of raw integer counts
// (tests/estimators/real/, MIT licence, no published answer).
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <set>
#include <string>

#include "estimators/registry.hpp"
#include "stage1_data.hpp"

namespace mgtcal {
namespace {

using namespace stage1_test;

const char* const kFullModels[] = {"paper_ls", "ellipsoid", "ml", "twostep"};

/// A MEMS magnetometer: offsets of 20 to 30 % of the field, scale errors of 3 %, axes 2 degrees
/// off orthogonal.
IntrinsicErrors mems_sensor() {
  return errors_of(Vec3(2.0, -1.5, 1.0), Vec3(1.03, 0.97, 1.02), Vec3(15000.0, -12000.0, 10000.0));
}

struct Recording {
  IntrinsicData data;
  std::set<std::size_t> spikes;
};

/// 250 readings with 1.5 % of the field as noise per axis, directions over a cap of 120 degrees
/// half-angle (the sensor was never turned fully upside down), and `spikes` readings whose
/// magnitude is 30 % off.
Recording mems_recording(std::uint64_t seed, int spikes, const IntrinsicErrors& sensor = mems_sensor()) {
  std::mt19937_64 rng(seed);
  const double F = field_nT().norm();
  Recording r{generate(sensor, cap_attitudes(250, deg_to_rad(120.0), rng), {0.015 * F, 0.0}, rng), {}};
  std::uniform_int_distribution<std::size_t> row(0, r.data.raw_nT.size() - 1);
  while (static_cast<int>(r.spikes.size()) < spikes) r.spikes.insert(row(rng));
  // Along the field: a spike across it changes the magnitude by 4 % only, within the noise.
  for (std::size_t i : r.spikes) r.data.raw_nT[i] += 0.3 * F * (r.data.raw_nT[i] - sensor.offset_nT).normalized();
  r.data.scalar_nT.assign(r.data.raw_nT.size(), F);  // a known field magnitude, no scalar sensor
  return r;
}

/// Offsets within 4.5 of their sd of the truth (a Gaussian exceeds it with probability 7e-6).
void expect_offsets_within_sd(const IntrinsicResult& r, const Vec3& truth_nT, const std::string& what) {
  ASSERT_TRUE(r.summary.covariance.has_value()) << what;
  for (int j = 0; j < 3; ++j) {
    const double sd = std::sqrt((*r.summary.covariance)(6 + j, 6 + j));
    EXPECT_LT(std::abs(r.params.h_nT(j) - truth_nT(j)), 4.5 * sd) << what << " axis " << j << ": " << r.summary.reason;
  }
}

TEST(Stage1Real, MemsRecordingWithSpikesIsCalibratedByEveryMethodWithRejection) {
  const nlohmann::json robust = {{"outlier_rounds", 5}};
  for (std::uint64_t seed = 60; seed < 63; ++seed) {
    const Recording rec = mems_recording(seed, 4);
    for (const char* name : kFullModels) {
      const IntrinsicResult r = make_intrinsic_estimator(name, robust).estimate(rec.data);
      const std::string what = std::string(name) + " seed " + std::to_string(seed);
      ASSERT_TRUE(r.summary.usable()) << what << ": " << r.summary.reason;
      const std::set<std::size_t> rejected(r.rejected.begin(), r.rejected.end());
      for (std::size_t spike : rec.spikes) EXPECT_TRUE(rejected.count(spike)) << what << ": spike " << spike << " kept";
      // 3.5 robust sd: a clean sample is rejected with probability 5e-4, a handful at most.
      EXPECT_LE(rejected.size(), rec.spikes.size() + 3) << what;
      EXPECT_GT(r.rejection_limit_nT, 0.0) << what;
      expect_offsets_within_sd(r, mems_sensor().offset_nT, what);
    }
  }
}

// Without rejection the spikes are the fit's own misfit: the verdict still holds the parameters to
// the sd they are determined to, and a clean recording needs no rejection at all.
TEST(Stage1Real, CleanMemsRecordingIsUsableByDefault) {
  const Recording rec = mems_recording(64, 0);
  for (const char* name : kFullModels) {
    const IntrinsicResult r = make_intrinsic_estimator(name).estimate(rec.data);
    ASSERT_TRUE(r.summary.usable()) << name << ": " << r.summary.reason;
    EXPECT_TRUE(r.rejected.empty());
    expect_offsets_within_sd(r, mems_sensor().offset_nT, name);
  }
}

TEST(Stage1Real, LowerOrderModelsFitAnOrthogonalMemsSensor) {
  IntrinsicErrors sensor = mems_sensor();
  sensor.alpha_rad = sensor.beta_rad = sensor.gamma_rad = 0.0;
  const Recording rec = mems_recording(65, 3, sensor);
  const IntrinsicResult r = make_intrinsic_estimator("diagonal", {{"outlier_rounds", 5}}).estimate(rec.data);
  ASSERT_TRUE(r.summary.usable()) << r.summary.reason;
  expect_offsets_within_sd(r, sensor.offset_nT, "diagonal");
  const IntrinsicParams truth = to_params(sensor);
  for (int j = 0; j < 3; ++j) {
    const int index = j == 0 ? 0 : j == 1 ? 3 : 5;  // q11, q22, q33
    EXPECT_LT(std::abs(r.params.Q(j, j) - truth.Q(j, j)), 4.5 * std::sqrt((*r.summary.covariance)(index, index)));
  }
  // The sphere model cannot take 3 % of scale difference between axes: its residual is the
  // misfit, yet it stays below max_misfit, so the sphere is usable too, with larger sd.
  const IntrinsicResult s = make_intrinsic_estimator("sphere", {{"outlier_rounds", 5}}).estimate(rec.data);
  EXPECT_TRUE(s.summary.usable()) << s.summary.reason;
  EXPECT_GT(std::sqrt((*s.summary.covariance)(6, 6)), std::sqrt((*r.summary.covariance)(6, 6)));
}

// ---- the public recording ----------------------------------------------------------------

std::vector<Vec3> public_recording() {
  std::ifstream in(std::string(MGTCAL_TEST_DATA_DIR) + "/real/bazhin_mag_out.txt");
  EXPECT_TRUE(in.good());
  std::vector<Vec3> raw;
  for (Vec3 b; in >> b.x() >> b.y() >> b.z();) raw.push_back(b);
  EXPECT_EQ(raw.size(), 347u);
  return raw;
}

// Every full-model method accepts it by default and they agree to 0.5 % of the field. Its unit
// is counts and nobody published the field in counts: F is taken as the readings' rms distance
// from their mean, which sets the scale of Q and nothing else (the agreement is relative).
TEST(Stage1Real, PublicRecordingFullModelsAgreeAndAreConverged) {
  IntrinsicData data;
  data.raw_nT = public_recording();
  Vec3 mean = Vec3::Zero();
  for (const Vec3& b : data.raw_nT) mean += b / static_cast<double>(data.raw_nT.size());
  double radius2 = 0.0;
  for (const Vec3& b : data.raw_nT) radius2 += (b - mean).squaredNorm() / static_cast<double>(data.raw_nT.size());
  const double F = std::sqrt(radius2);
  data.scalar_nT.assign(data.raw_nT.size(), F);
  std::vector<IntrinsicResult> results;
  for (const char* name : kFullModels) {
    results.push_back(make_intrinsic_estimator(name).estimate(data));
    EXPECT_EQ(to_string(results.back().summary.status), "Converged") << name << ": " << results.back().summary.reason;
  }
  for (std::size_t a = 0; a < results.size(); ++a) {
    for (std::size_t b = a + 1; b < results.size(); ++b) {
      const IntrinsicParams& p = results[a].params;
      const IntrinsicParams& q = results[b].params;
      EXPECT_LT((p.Q - q.Q).norm() / q.Q.norm(), 0.005) << kFullModels[a] << " vs " << kFullModels[b];
      EXPECT_LT((p.Q * (p.h_nT - q.h_nT)).norm() / F, 0.005) << kFullModels[a] << " vs " << kFullModels[b];
    }
  }
  RecordProperty("ml_h_counts", std::to_string(results[2].params.h_nT.x()) + " " +
                                    std::to_string(results[2].params.h_nT.y()) + " " +
                                    std::to_string(results[2].params.h_nT.z()));
}

}  // namespace
}  // namespace mgtcal
