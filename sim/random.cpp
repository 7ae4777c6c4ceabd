#include "sim/random.hpp"

#include <algorithm>
#include <cmath>

#include <Random123/boxmuller.hpp>
#include <Random123/uniform.hpp>

namespace mgtcal::sim {

RandomStream::RandomStream(const StreamId& id, std::uint32_t substream) {
  key_ = {{id.seed, id.stream}};
  counter_ = {{0u, substream, static_cast<std::uint32_t>(id.trial), static_cast<std::uint32_t>(id.trial >> 32)}};
}

std::uint64_t RandomStream::next_u64() {
  if (words_left_ == 0) {
    block_ = philox_(counter_, key_);
    ++counter_[0];
    words_left_ = 2;
  }
  const int i = 2 * (2 - words_left_);
  --words_left_;
  return (static_cast<std::uint64_t>(block_[i]) << 32) | block_[i + 1];
}

double RandomStream::uniform01() { return r123::u01<double>(next_u64()); }

double RandomStream::uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }

void RandomStream::normal_pair(double* first, double* second) {
  const std::uint64_t u0 = next_u64();
  const std::uint64_t u1 = next_u64();
  const r123::double2 z = r123::boxmuller(u0, u1);
  *first = z.x;
  *second = z.y;
}

double RandomStream::normal() {
  double z0, z1;
  normal_pair(&z0, &z1);
  return z0;
}

void RandomStream::fill_normal(double* out, std::size_t n) {
  std::size_t i = 0;
  for (; i + 1 < n; i += 2) normal_pair(out + i, out + i + 1);
  if (i < n) out[i] = normal();
}

Vec3 RandomStream::unit_vector() {
  // Archimedes: z uniform in [-1, 1] and an independent uniform azimuth give a uniform sphere.
  const double z = 2.0 * uniform01() - 1.0;
  const double azimuth = 2.0 * kPi * uniform01();
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return Vec3(r * std::cos(azimuth), r * std::sin(azimuth), z);
}

Mat3 RandomStream::uniform_rotation() {
  // K. Shoemake, "Uniform random rotations", Graphics Gems III (1992).
  const double u1 = uniform01();
  const double a = 2.0 * kPi * uniform01();
  const double b = 2.0 * kPi * uniform01();
  const double r1 = std::sqrt(1.0 - u1);
  const double r2 = std::sqrt(u1);
  const Eigen::Quaterniond q(r2 * std::cos(b), r1 * std::sin(a), r1 * std::cos(a), r2 * std::sin(b));
  return q.toRotationMatrix();
}

}  // namespace mgtcal::sim
