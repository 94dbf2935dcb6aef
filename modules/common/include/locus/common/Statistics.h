#pragma once
// Order statistics of a sample (timings, point counts) for reports and benchmarks.
#include <algorithm>
#include <cstddef>
#include <vector>

namespace locus
{
/// Nearest-rank percentile, q in [0, 1]: the element at index round(q * (n - 1)) of the sorted
/// sample (no interpolation, so the answer is always one of the values); 0 for an empty sample.
/// percentile(v, 0.5) is the upper of the two middle values for an even n.
template <class Sample>
double percentile(Sample v, double q)
{
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return v[std::min(n - 1, static_cast<std::size_t>(q * double(n - 1) + 0.5))];
}

/// The median: the middle value, or the mean of the two middle values for an even n; 0 for an
/// empty sample.
template <class Sample>
double median(Sample v)
{
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// Arithmetic mean; 0 for an empty sample.
template <class Sample>
double mean(const Sample& v)
{
    if (v.empty()) return 0;
    double s = 0;
    for (double x : v) s += x;
    return s / double(v.size());
}

}  // namespace locus
