#pragma once
// Deterministic random numbers for the simulator: the same seed gives the same run, bit for bit.
#include <cstdint>
#include <string>

namespace locus::simulation
{
/// xoshiro256** seeded through SplitMix64, with Gaussian samples by Marsaglia's polar method.
/// Unlike the std:: distributions (whose algorithms differ between standard libraries) the
/// sequence depends only on the seed.
class Rng
{
   public:
    explicit Rng(std::uint64_t seed);
    /// A generator for one named stream of a run ("lidar_top", "imu", "world", ...) and an
    /// optional index (e.g. the sweep number): streams are independent of each other and of the
    /// order in which they are used, so dropping a sensor does not change the others' noise.
    static Rng stream(std::uint64_t seed, const std::string& name, std::uint64_t index = 0);

    std::uint64_t next();
    /// Uniform in [0, 1).
    double uniform();
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
    /// Standard normal N(0, 1).
    double gaussian();
    double gaussian(double sigma) { return sigma * gaussian(); }
    /// +1 or -1 with equal probability.
    double sign() { return (next() >> 63) ? 1.0 : -1.0; }

   private:
    std::uint64_t s_[4];
    double spare_ = 0;
    bool hasSpare_ = false;
};

}  // namespace locus::simulation
