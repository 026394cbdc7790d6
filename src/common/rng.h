#pragma once

/// @file
/// Seeded randomness. All randomness in adaptbench comes from std::mt19937_64 seeded from the
/// configuration (never Eigen::Random or rand()). Independent streams (one per noise source)
/// are derived from a run seed and a stream name, so adding a stream never shifts the others.
///
/// The draws are computed here from the engine's raw 64-bit output, whose sequence the C++
/// standard specifies, and never through the standard library's distributions or shuffle, whose
/// algorithms each library chooses: a seed gives the same numbers with any library (up to the C
/// library's log, which the normal draws call).

#include <cstdint>
#include <iterator>
#include <random>
#include <string_view>
#include <utility>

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

  /// A standard normal sample: Marsaglia's polar method on two Uniform01 draws per attempt;
  /// each accepted pair gives two samples, the second returned by the next call.
  double Gaussian();
  /// A sample uniform in [0, 1): the engine's top 53 bits times 2^-53 (one engine draw).
  double Uniform01() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// A sample uniform in [lo, hi): lo + (hi - lo) Uniform01().
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform01(); }
  /// An integer uniform in [0, n), n >= 1: Lemire's nearly divisionless method (the high word
  /// of the 128-bit product of an engine draw and n, rejecting the draws whose low word falls
  /// below 2^64 mod n).
  /// @throws std::exception if n == 0.
  std::uint64_t Index(std::uint64_t n);
  /// The raw engine (its output sequence is the standard's); never hand it to the standard
  /// library's distributions or shuffle.
  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;  // the second normal of the last accepted pair
  bool has_spare_ = false;
};

/// Shuffles [first, last) uniformly (Fisher–Yates from the back: position i swaps with
/// rng->Index(i + 1)), the same permutation with any standard library.
template <typename RandomIt>
void Shuffle(RandomIt first, RandomIt last, Rng* rng) {
  const auto n = static_cast<std::uint64_t>(std::distance(first, last));
  for (std::uint64_t i = n; i > 1; --i) {
    const std::uint64_t j = rng->Index(i);
    if (j != i - 1) {
      using std::swap;
      swap(first[static_cast<std::ptrdiff_t>(i - 1)], first[static_cast<std::ptrdiff_t>(j)]);
    }
  }
}

}  // namespace adb
