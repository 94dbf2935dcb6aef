#include <locus/common/Error.h>
#include <locus/eval/Association.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace locus
{
namespace
{
bool byTime(const StampedPose& a, const StampedPose& b)
{
    return a.t < b.t;
}

std::string timeRange(const Trajectory& tr)
{
    if (tr.empty()) return "no poses";
    char buf[96];
    std::snprintf(buf, sizeof(buf), "t %.3f .. %.3f s", tr.front().t, tr.back().t);
    return buf;
}
}  // namespace

PosePairs associate(const Trajectory& gtIn, const Trajectory& estIn, double maxDt)
{
    if (!(maxDt >= 0) || !std::isfinite(maxDt))
        throw Error("max-dt: must be a finite value >= 0, got " + std::to_string(maxDt));
    // Work on time-sorted views (copies only when needed).
    Trajectory gtSorted, estSorted;
    const Trajectory* gt = &gtIn;
    const Trajectory* est = &estIn;
    if (!std::is_sorted(gtIn.begin(), gtIn.end(), byTime))
    {
        gtSorted = gtIn;
        std::stable_sort(gtSorted.begin(), gtSorted.end(), byTime);
        gt = &gtSorted;
    }
    if (!std::is_sorted(estIn.begin(), estIn.end(), byTime))
    {
        estSorted = estIn;
        std::stable_sort(estSorted.begin(), estSorted.end(), byTime);
        est = &estSorted;
    }

    PosePairs pairs;
    pairs.reserve(std::min(gt->size(), est->size()));
    std::size_t firstFree = 0;  // gt poses before this index are used or skipped for good
    for (const StampedPose& e : *est)
    {
        if (firstFree >= gt->size()) break;
        // First unused gt stamp >= e.t, and its predecessor (if unused): the nearest is one of
        // them.
        const auto it =
            std::lower_bound(gt->begin() + static_cast<std::ptrdiff_t>(firstFree), gt->end(), e.t,
                             [](const StampedPose& p, double t) { return p.t < t; });
        std::size_t best = gt->size();
        double bestDt = maxDt;
        const std::size_t k = static_cast<std::size_t>(it - gt->begin());
        if (k < gt->size() && std::abs((*gt)[k].t - e.t) <= bestDt)
        {
            best = k;
            bestDt = std::abs((*gt)[k].t - e.t);
        }
        if (k > firstFree && std::abs((*gt)[k - 1].t - e.t) <= bestDt) best = k - 1;
        if (best == gt->size()) continue;
        pairs.push_back({(*gt)[best], e});
        firstFree = best + 1;
    }

    if (pairs.size() < 2)
        throw Error("only " + std::to_string(pairs.size()) + " pose(s) matched within max-dt " +
                    std::to_string(maxDt) + " s (need 2): estimate has " +
                    std::to_string(est->size()) + " poses, " + timeRange(*est) +
                    "; ground truth has " + std::to_string(gt->size()) + " poses, " +
                    timeRange(*gt) + " (different clocks?)");
    return pairs;
}

}  // namespace locus
