/**
 * @file rng.h
 * @brief Deterministic random numbers for the simulator.
 *
 * std::mt19937_64 is specified bit-exactly by the standard, but the std:: distributions are
 * not, so the uniform and Gaussian transforms are our own: the same seed gives the same
 * bag with any standard library.
 */
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace lidar_tracking
{
namespace sim
{
/// @brief Seeded generator with portable uniform and Gaussian draws.
class Rng
{
public:
  explicit Rng(uint64_t seed) : engine_(seed) {}

  /// @brief Uniform in [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * (1.0 / 9007199254740992.0); }

  /// @brief Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  /// @brief Integer uniform in [lo, hi] (modulo bias is irrelevant at these ranges).
  int uniformInt(int lo, int hi) { return lo + static_cast<int>(engine_() % static_cast<uint64_t>(hi - lo + 1)); }

  /// @brief Standard normal by Box-Muller (one value per call; the pair's twin is dropped
  /// so the stream position never depends on call history).
  double gaussian()
  {
    double u1 = uniform();
    if (u1 < 1e-300)
      u1 = 1e-300;
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }

  /// @brief Normal with the given mean and standard deviation.
  double gaussian(double mean, double sigma) { return mean + sigma * gaussian(); }

  /// @brief True with probability p.
  bool bernoulli(double p) { return uniform() < p; }

private:
  std::mt19937_64 engine_;
};
}  // namespace sim
}  // namespace lidar_tracking
