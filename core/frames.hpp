#pragma once
// Frames and conventions: the one place where mgtcal fixes them.
//
// Frames
//   nav      Local navigation frame, ENU: x east, y north, z up. Fields B_nav_nT.
//   ins      The INS body frame: x right, y forward, z up when level. The INS attitude
//            (roll, pitch, yaw) gives C_nav_ins, which maps ins-frame vectors into nav.
//   array    The fluxgate array frame, defined as sensor 1's ideal orthogonal frame
//            (after its intrinsic errors are removed). Sensor positions are given in it.
//   sensor v Sensor v's ideal orthogonal frame (after its intrinsic errors are removed).
//   raw v    Sensor v's non-orthogonal, scaled, offset sensing axes: the raw reading.
//
// Rotations are active matrices named C_to_from / R_to_from: v_to = R_to_from * v_from.
//   Stage 2 estimates R_array_sensor[v] (paper eq. 16: B~_v = R(a_v, b_v, g_v) B_v).
//   Stage 3 estimates R_ins_array       (paper eq. 21: B_t = R(psi, theta, phi) B_m).
//
// Euler matrix of the paper (eq. 15 and eq. 20): R(a, b, g) = Rz(g) Ry(b) Rx(a), with the
// right-handed elementary rotations Rx, Ry, Rz below.
//
// INS attitude convention (the paper's eq. 22 with its garbled labels read as yaw, pitch, roll):
//   C_nav_ins = Rz(yaw) Rx(pitch) Ry(roll)
//   yaw   about nav up, counter-clockwise seen from above (yaw = -heading), radians inside;
//   pitch about the ins x (right) axis, nose up positive;
//   roll  about the ins y (forward) axis, right wing down positive.
//   A field fixed in nav, W0 at zero attitude, reads in the ins frame
//   W = C_nav_ins^T W0 = Ry(-roll) Rx(-pitch) Rz(-yaw) W0, which is the paper's eq. (22).
// Units: degrees in files and on the command line, radians inside.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace mgtcal {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegPerRad = 180.0 / kPi;
constexpr double kArcsecPerRad = 3600.0 * kDegPerRad;

inline double deg_to_rad(double deg) { return deg / kDegPerRad; }
inline double rad_to_deg(double rad) { return rad * kDegPerRad; }

Mat3 Rx(double angle_rad);
Mat3 Ry(double angle_rad);
Mat3 Rz(double angle_rad);

/// The paper's Euler angles (alpha about x first, then beta about y, then gamma about z).
struct EulerZYX {
  double alpha_rad = 0.0;
  double beta_rad = 0.0;
  double gamma_rad = 0.0;
};

/// R(a, b, g) = Rz(g) Ry(b) Rx(a) from the cosines and sines of the angles, for a caller that
/// needs them for more (the Euler left Jacobian, say).
template <class T>
Eigen::Matrix<T, 3, 3> euler_zyx_matrix_from_trig(const T& ca, const T& sa, const T& cb, const T& sb, const T& cg,
                                                  const T& sg) {
  Eigen::Matrix<T, 3, 3> R;
  R << cb * cg, sa * sb * cg - ca * sg, ca * sb * cg + sa * sg, cb * sg, sa * sb * sg + ca * cg, ca * sb * sg - sa * cg,
      -sb, sa * cb, ca * cb;
  return R;
}

/// R(a, b, g) = Rz(g) Ry(b) Rx(a) (paper eq. 15), generic in the scalar so that automatic
/// differentiation (ceres::Jet) can run through it.
template <class T>
Eigen::Matrix<T, 3, 3> euler_zyx_matrix(const T& alpha, const T& beta, const T& gamma) {
  using std::cos;
  using std::sin;
  return euler_zyx_matrix_from_trig(cos(alpha), sin(alpha), cos(beta), sin(beta), cos(gamma), sin(gamma));
}
inline Mat3 euler_zyx_matrix(const EulerZYX& e) { return euler_zyx_matrix(e.alpha_rad, e.beta_rad, e.gamma_rad); }
/// Inverse of euler_zyx_matrix, beta in [-pi/2, pi/2].
EulerZYX euler_zyx_angles(const Mat3& R);

/// INS attitude as reported, degrees (the file and command-line unit).
struct InsAttitudeDeg {
  double roll_deg = 0.0;
  double pitch_deg = 0.0;
  double yaw_deg = 0.0;
};

/// C_nav_ins = Rz(yaw) Rx(pitch) Ry(roll).
Mat3 C_nav_ins_from_attitude(const InsAttitudeDeg& attitude);
/// Inverse of C_nav_ins_from_attitude, pitch in [-90, 90] degrees.
InsAttitudeDeg attitude_from_C_nav_ins(const Mat3& C_nav_ins);
/// Tilt-compensated magnetic heading of the ins forward (y) axis, radians clockwise from magnetic
/// north in (-pi, pi]: what a strapdown compass reports from its field reading and the INS roll
/// and pitch (never the yaw). The levelled field b = Rx(pitch) Ry(roll) B_ins = Rz(-yaw) B_nav
/// points to magnetic north at -heading from the forward axis, so heading = atan2(-b_x, b_y).
double magnetic_heading_rad(const Vec3& B_ins_nT, const InsAttitudeDeg& attitude);

Mat3 skew(const Vec3& w);
/// Rodrigues: exp of the rotation vector w (radians).
Mat3 so3_exp(const Vec3& w_rad);
/// Rotation vector of R (radians), the inverse of so3_exp for angles below pi.
Vec3 so3_log(const Mat3& R);
/// Angle of the rotation R in [0, pi] (radians).
double rotation_angle_rad(const Mat3& R);
/// Nearest rotation to M in the Frobenius norm (SVD, determinant forced to +1).
Mat3 nearest_rotation(const Mat3& M);

}  // namespace mgtcal
