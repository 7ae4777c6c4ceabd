#pragma once
// Counter-based random numbers: Random123's Philox4x32, keyed by (seed, stream), counter from
// (trial, substream, block). A trial's numbers depend only on those values, never on which
// thread generates it or in which order trials are generated.
#include <cstdint>

#include <Random123/philox.h>

#include "core/frames.hpp"

namespace mgtcal::sim {

/// Names one independent random sequence. The runner keys by (seed, sweep point, trial).
struct StreamId {
  std::uint32_t seed = 0;    ///< Philox key word 0
  std::uint32_t stream = 0;  ///< Philox key word 1, e.g. the runner's sweep point
  std::uint64_t trial = 0;   ///< Philox counter words 2 and 3
};

/// A sequence of 64-bit words from Philox4x32: counter {block, substream, trial_lo, trial_hi},
/// two words per block. Substreams separate the uses within a trial (the truth, each experiment),
/// so that changing one experiment's length does not shift any other draw. Not thread-safe: one
/// RandomStream per thread and trial; it is cheap to make.
class RandomStream {
 public:
  RandomStream(const StreamId& id, std::uint32_t substream);

  std::uint64_t next_u64();
  /// Uniform in (0, 1], 53 significant bits (never 0, so log() is safe).
  double uniform01();
  /// Uniform in [lo, hi] (up to rounding).
  double uniform(double lo, double hi);
  /// Two independent standard normals from one Box-Muller transform (two words).
  void normal_pair(double* first, double* second);
  /// One standard normal; consumes two words like normal_pair.
  double normal();
  /// n standard normals, consuming ceil(n / 2) Box-Muller pairs.
  void fill_normal(double* out, std::size_t n);
  /// Uniform on the unit sphere (two words).
  Vec3 unit_vector();
  /// Uniform (Haar) on SO(3): Shoemake's uniform unit quaternion (three words).
  Mat3 uniform_rotation();

 private:
  using Philox = r123::Philox4x32;
  Philox philox_;
  Philox::key_type key_;
  Philox::ctr_type counter_;
  Philox::ctr_type block_;
  int words_left_ = 0;
};

}  // namespace mgtcal::sim
