#include <locus/simulation/Random.h>

#include <cmath>

namespace locus::simulation
{
namespace
{
std::uint64_t splitMix64(std::uint64_t& x)
{
    std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
std::uint64_t rotl(std::uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}
}  // namespace

Rng::Rng(std::uint64_t seed)
{
    std::uint64_t x = seed;
    for (auto& s : s_) s = splitMix64(x);
}

Rng Rng::stream(std::uint64_t seed, const std::string& name, std::uint64_t index)
{
    // FNV-1a over the name, then mixed with the seed and the index.
    std::uint64_t h = 0xCBF29CE484222325ull;
    for (unsigned char c : name)
    {
        h ^= c;
        h *= 0x100000001B3ull;
    }
    std::uint64_t x = seed ^ h;
    std::uint64_t mixed = splitMix64(x);
    x = mixed ^ (index * 0xD1B54A32D192ED03ull);
    return Rng(splitMix64(x));
}

std::uint64_t Rng::next()
{
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
}

double Rng::uniform()
{
    return static_cast<double>(next() >> 11) * 0x1.0p-53;
}

double Rng::gaussian()
{
    if (hasSpare_)
    {
        hasSpare_ = false;
        return spare_;
    }
    double u, v, q;
    do
    {
        u = 2.0 * uniform() - 1.0;
        v = 2.0 * uniform() - 1.0;
        q = u * u + v * v;
    } while (q >= 1.0 || q == 0.0);
    const double f = std::sqrt(-2.0 * std::log(q) / q);
    spare_ = v * f;
    hasSpare_ = true;
    return u * f;
}

}  // namespace locus::simulation
