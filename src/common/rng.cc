#include "common/rng.h"

#include <cmath>

#include "common/check.h"

namespace adb {
namespace {

// the full 128-bit product a b as (high, low) words, by 32-bit halves (exact on any compiler)
void Multiply128(std::uint64_t a, std::uint64_t b, std::uint64_t* hi, std::uint64_t* lo) {
  const std::uint64_t a_lo = a & 0xffffffffULL, a_hi = a >> 32;
  const std::uint64_t b_lo = b & 0xffffffffULL, b_hi = b >> 32;
  const std::uint64_t ll = a_lo * b_lo, lh = a_lo * b_hi, hl = a_hi * b_lo, hh = a_hi * b_hi;
  const std::uint64_t mid = (ll >> 32) + (lh & 0xffffffffULL) + (hl & 0xffffffffULL);
  *lo = (mid << 32) | (ll & 0xffffffffULL);
  *hi = hh + (lh >> 32) + (hl >> 32) + (mid >> 32);
}

}  // namespace

std::uint64_t MixBits(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t DeriveSeed(std::uint64_t seed, std::string_view stream) {
  // fnv-1a over the stream name, then mixed with the run seed
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : stream) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return MixBits(MixBits(seed) ^ h);
}

double Rng::Gaussian() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // a point uniform in the unit disc (not its centre), by rejection from the square
  double u = 0.0, v = 0.0, s = 0.0;
  do {
    u = 2.0 * Uniform01() - 1.0;
    v = 2.0 * Uniform01() - 1.0;
    s = u * u + v * v;  // rounded after each operation (rng.cc builds with -ffp-contract=off)
  } while (s >= 1.0 || s == 0.0);
  // its radius mapped to a Rayleigh one: (u, v) f is a pair of independent standard normals
  const double f = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = v * f;
  has_spare_ = true;
  return u * f;
}

std::uint64_t Rng::Index(std::uint64_t n) {
  ADB_THROW_UNLESS_MSG(n > 0, "Rng::Index needs n >= 1");
  std::uint64_t hi = 0, lo = 0;
  Multiply128(engine_(), n, &hi, &lo);
  if (lo < n) {
    // reject the low words below 2^64 mod n, so each result has the same number of draws
    const std::uint64_t threshold = (0 - n) % n;
    while (lo < threshold) Multiply128(engine_(), n, &hi, &lo);
  }
  return hi;
}

}  // namespace adb
