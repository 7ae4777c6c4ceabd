#include "sim/environment.hpp"

#include "core/tensor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace mgtcal::sim {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

const std::vector<Dipole> kDipoles = {
    Dipole{Vec3(1.0, -2.0, 0.5), Vec3(3.0, -1.0, 8.0)},
    Dipole{Vec3(-0.3, 0.2, -1.1), Vec3(-20.0, 5.0, 1.0)},
};
const std::vector<Vec3> kPoints = {Vec3(0.0, 0.0, 0.0), Vec3(2.5, 1.0, -0.7), Vec3(0.1, -0.4, 3.0)};

TEST(Dipole, FieldOnTheAxisIsTwiceTheEquatorialFieldAndOpposite) {
  // On the moment's axis B = 2 k m / r^3 along m; on the equator B = -k m / r^3, k = 100 nT m^3/(A m^2).
  const Dipole d{Vec3::Zero(), Vec3(0.0, 0.0, 5.0)};
  const double r = 2.0;
  const Vec3 axial = dipole_field_nT(d, Vec3(0.0, 0.0, r));
  const Vec3 equatorial = dipole_field_nT(d, Vec3(r, 0.0, 0.0));
  const double k_m_over_r3 = 100.0 * 5.0 / (r * r * r);
  EXPECT_NEAR((axial - Vec3(0, 0, 2 * k_m_over_r3)).norm(), 0.0, 8 * kEps * k_m_over_r3);
  EXPECT_NEAR((equatorial - Vec3(0, 0, -k_m_over_r3)).norm(), 0.0, 8 * kEps * k_m_over_r3);
}

TEST(Dipole, GradientIsSymmetricAndTraceless) {
  for (const auto& d : kDipoles) {
    for (const auto& p : kPoints) {
      const Mat3 G = dipole_gradient_nT_per_m(d, p);
      const double scale = G.norm();
      ASSERT_GT(scale, 0.0);
      EXPECT_LE((G - G.transpose()).cwiseAbs().maxCoeff(), 16 * kEps * scale);
      EXPECT_LE(std::abs(G.trace()), 16 * kEps * scale);
    }
  }
}

TEST(Dipole, GradientEqualsCentralDifferencesOfTheField) {
  // Central differences with step h have truncation error c h^2; Richardson: the error at h is
  // about |FD(2h) - FD(h)| / 3. Allow that estimate (times 3) plus the rounding error eps |B| / h.
  for (const auto& d : kDipoles) {
    for (const auto& p : kPoints) {
      const double r = (p - d.position_nav_m).norm();
      const double h = 1e-3 * r;
      const double B_scale = dipole_field_nT(d, p).norm();
      const Mat3 G = dipole_gradient_nT_per_m(d, p);
      for (int i = 0; i < 3; ++i) {
        const Vec3 e = Vec3::Unit(i);
        const Vec3 fd_h = (dipole_field_nT(d, p + h * e) - dipole_field_nT(d, p - h * e)) / (2 * h);
        const Vec3 fd_2h = (dipole_field_nT(d, p + 2 * h * e) - dipole_field_nT(d, p - 2 * h * e)) / (4 * h);
        const double tolerance = (fd_2h - fd_h).norm() + 16 * kEps * B_scale / h;
        EXPECT_LE((G.row(i).transpose() - fd_h).norm(), tolerance) << "row " << i;
        // The tolerance must stay far below the gradient itself, or the test would prove nothing.
        EXPECT_LT(tolerance, 1e-4 * G.norm());
      }
    }
  }
}

TEST(DipoleLocalisation, ExactFieldAndTensorGiveTheDipolesPosition) {
  // Nara et al.'s formula is exact for a point dipole; what is left is the rounding of the field,
  // the tensor and a 3x3 solve, amplified by the condition number of G.
  for (const auto& d : kDipoles) {
    for (const auto& p : kPoints) {
      const Mat3 G = dipole_gradient_nT_per_m(d, p);
      const Vec3 expected = d.position_nav_m - p;
      const double condition = G.norm() * G.inverse().norm();
      EXPECT_LE((dipole_offset_m(G, dipole_field_nT(d, p)) - expected).norm(), 64 * kEps * condition * expected.norm());
    }
  }
}

TEST(DipoleLocalisation, SingularTensorGivesNaN) {
  EXPECT_TRUE(dipole_offset_m(Mat3::Zero(), Vec3(1.0, 2.0, 3.0)).array().isNaN().all());
}

/// The error of localising from the paper's cross (sensors at +-a on x and y): the field at the
/// centre is the mean of the four readings and the tensor their central differences (eq. 5).
double cross_localisation_error_m(const Dipole& d, const Vec3& center, double a) {
  const ArrayGeometry cross = ArrayGeometry::cross(2 * a);
  std::vector<Vec3> B_nT;
  Vec3 B_center_nT = Vec3::Zero();
  for (const Vec3& offset : cross.position_array_m) {
    B_nT.push_back(dipole_field_nT(d, center + offset));
    B_center_nT += B_nT.back() / 4.0;
  }
  return (center + dipole_offset_m(gradient_tensor_nT_per_m(B_nT, cross), B_center_nT) - d.position_nav_m).norm();
}

TEST(DipoleLocalisation, FiniteBaselineErrorIsQuadraticInTheBaseline) {
  // With a the half-baseline and r the range, the cross's mean of four readings is
  // B + (a^2 / 4)(B_xx + B_yy) + O(a^4) and its central differences G + (a^2 / 6) B''' + O(a^4):
  // both are wrong by O((a / r)^2) relative, so the position by O(a^2 / r). The next order is
  // smaller by about 2.5 (a / r)^2 (the dipole's derivatives along an axis, 1 / x^3: f'''' / f''
  // = 30 / x^2 over 12, f^(5) / f''' = 42 / x^2 over 20): halving a divides the error by 4 to within
  // that; we allow ten times it.
  const Dipole target{Vec3(30.0, 0.0, -1.0), Vec3(0.0, 20.0, -40.0)};  // scenarios/paper.yaml
  const Vec3 center(30.0, 0.0, 1.5);
  const double a = 0.125, r = (center - target.position_nav_m).norm();
  const double e_a = cross_localisation_error_m(target, center, a);
  const double e_half = cross_localisation_error_m(target, center, a / 2);
  EXPECT_GT(e_a, 0.0);
  EXPECT_NEAR(e_a / e_half, 4.0, 4.0 * 10 * 2.5 * (a / r) * (a / r));
  // Its size for the paper's array 2.5 m above the target: below (a / r)^2 r times the O(1)
  // constants above (3.1 mm here: a^2 / (2 r) for this dipole straight below the cross).
  EXPECT_LT(e_a, 10 * (a / r) * (a / r) * r);
}

TEST(Environment, SumsBackgroundTimeVariationAndDipoles) {
  TimeVariation t;
  t.drift_nT_per_h = Vec3(1.0, -2.0, 0.5);
  t.diurnal_amplitude_nT = Vec3(10.0, 0.0, 4.0);
  t.diurnal_phase_deg = Vec3(90.0, 0.0, 0.0);
  const Vec3 B0(100.0, 30000.0, -40000.0);
  const MagneticEnvironment env(BackgroundField(B0, t), kDipoles);
  const double time_s = 6.0 * 3600.0;  // a quarter of the 24 h period
  const Vec3 p = kPoints[1];
  const Vec3 expected_variation = Vec3(6.0, -12.0, 3.0) + Vec3(10.0 * std::sin(0.5 * kPi + 0.5 * kPi), 0.0, 4.0);
  const Vec3 expected = B0 + expected_variation + dipole_field_nT(kDipoles[0], p) + dipole_field_nT(kDipoles[1], p);
  EXPECT_NEAR((env.field_nav_nT(p, time_s) - expected).norm(), 0.0, 8 * kEps * B0.norm());
  EXPECT_NEAR((env.gradient_nav_nT_per_m(p) - dipole_gradient_nT_per_m(kDipoles[0], p) -
               dipole_gradient_nT_per_m(kDipoles[1], p))
                  .norm(),
              0.0, 8 * kEps * env.gradient_nav_nT_per_m(p).norm());
}

TEST(Environment, LocalEnuOfAPointNorthAndAboveTheSite) {
  const Site site;
  // 0.001 deg of latitude is about 110.8 m at 31 N (WGS-84 meridian radius 6.3516e6 m).
  const Vec3 p = local_enu_m(site, site.latitude_deg + 0.001, site.longitude_deg, site.height_m + 10.0);
  EXPECT_NEAR(p.x(), 0.0, 1e-6);
  EXPECT_NEAR(p.y(), 110.86, 0.05);
  EXPECT_NEAR(p.z(), 10.0, 0.01);
  const Dipole d = dipole_at_geodetic(site, site.latitude_deg, site.longitude_deg, site.height_m - 2.0, Vec3(1, 2, 3));
  EXPECT_NEAR((d.position_nav_m - Vec3(0, 0, -2)).norm(), 0.0, 1e-9);
  EXPECT_EQ(d.moment_nav_Am2, Vec3(1, 2, 3));
}

TEST(Environment, BackgroundFromTheModelIsEvaluatedOnceAtTheSite) {
  const GeomagneticModel model;
  const Site site;
  const BackgroundField b = BackgroundField::from_model(model, site, 2025.5);
  EXPECT_EQ(b.B_nav_nT(), model.evaluate(site, 2025.5).B_enu_nT);
  EXPECT_NE(b.description().find("wmm2025"), std::string::npos);
  // Central China mid-2025: F near 50000 nT, pointing north and down.
  EXPECT_GT(b.B_nav_nT().y(), 30000.0);
  EXPECT_LT(b.B_nav_nT().z(), -30000.0);
}

}  // namespace
}  // namespace mgtcal::sim
