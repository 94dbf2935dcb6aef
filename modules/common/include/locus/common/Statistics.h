#pragma once
// Order statistics of small samples.
#include <algorithm>
#include <iterator>
#include <vector>

namespace locus
{
/// The upper median (element n/2 of the sorted values); 0 for an empty range.
template <class Container>
double median(const Container& values)
{
    std::vector<double> v(std::begin(values), std::end(values));
    if (v.empty()) return 0;
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    return v[v.size() / 2];
}
}  // namespace locus
