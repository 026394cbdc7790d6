#pragma once

/// @file
/// Seeded randomness. All randomness in adaptbench comes from std::mt19937_64 seeded from the
/// configuration (never Eigen::Random or rand()). Independent streams (one per noise source)
/// are derived from a run seed and a stream name, so adding a stream never shifts the others.

#include <cstdint>
#include <random>
#include <string_view>

namespace adb {

/// Mixes a 64-bit value (SplitMix64 finaliser); a bijection with good avalanche.
std::uint64_t MixBits(std::uint64_t x);

/// The seed of the stream named `stream` under the run seed `seed`.
std::uint64_t DeriveSeed(std::uint64_t seed, std::string_view stream);

/// A seeded generator with the distributions the suite uses.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  Rng(std::uint64_t seed, std::string_view stream) : engine_(DeriveSeed(seed, stream)) {}

  /// A standard normal sample.
  double Gaussian() { return normal_(engine_); }
  /// A sample uniform in [lo, hi).
  double Uniform(double lo, double hi) {
    return lo + (hi - lo) * std::uniform_real_distribution<double>(0.0, 1.0)(engine_);
  }
  /// An integer uniform in [0, n).
  std::uint64_t Index(std::uint64_t n) {
    return std::uniform_int_distribution<std::uint64_t>(0, n - 1)(engine_);
  }
  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace adb
