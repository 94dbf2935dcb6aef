#include <locus/common/Error.h>
#include <locus/io/RawlogReader.h>
#include <locus/preprocess/ObservationProcessor.h>
#include <locus/viz/MapAssembly.h>
#include <mrpt/poses/CPose3D.h>
#include <mrpt/system/datetime.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>

namespace locus
{
namespace
{
/// Keeps the first point of every voxel among the points of `c` (21-bit signed voxel
/// coordinates per axis; points outside +-2^20 voxels are dropped). Reorders `c` by voxel.
void voxelDedup(PointCloud& c, double voxel, std::vector<std::uint64_t>& keys,
                std::vector<std::uint32_t>& order, PointCloud& tmp)
{
    const std::size_t n = c.size();
    const bool withI = c.hasIntensity();
    keys.resize(n);
    constexpr std::int64_t kHalf = 1 << 20;
    const double inv = 1.0 / voxel;
    for (std::size_t i = 0; i < n; i++)
    {
        const std::int64_t ix = static_cast<std::int64_t>(std::floor(c.x[i] * inv)) + kHalf;
        const std::int64_t iy = static_cast<std::int64_t>(std::floor(c.y[i] * inv)) + kHalf;
        const std::int64_t iz = static_cast<std::int64_t>(std::floor(c.z[i] * inv)) + kHalf;
        const bool inside =
            ix >= 0 && iy >= 0 && iz >= 0 && ix < 2 * kHalf && iy < 2 * kHalf && iz < 2 * kHalf;
        keys[i] = inside ? (std::uint64_t(ix) << 42 | std::uint64_t(iy) << 21 | std::uint64_t(iz))
                         : ~std::uint64_t(0);
    }
    order.resize(n);
    std::iota(order.begin(), order.end(), 0u);
    // Stable: among points of one voxel the earliest (first inserted) wins.
    std::stable_sort(order.begin(), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return keys[a] < keys[b]; });
    tmp.clear();
    tmp.reserve(n);
    if (withI) tmp.intensity.reserve(n);
    for (std::size_t k = 0; k < n; k++)
    {
        const std::uint32_t i = order[k];
        if (keys[i] == ~std::uint64_t(0)) break;  // out-of-range keys sort last
        if (k > 0 && keys[order[k - 1]] == keys[i]) continue;
        tmp.push_back(c.x[i], c.y[i], c.z[i]);
        if (withI) tmp.intensity.push_back(c.intensity[i]);
    }
    std::swap(c, tmp);
}
}  // namespace

PointCloud assembleMapFromRawlog(const std::string& rawlogPath, const Trajectory& trajIn,
                                 const MapAssemblyOptions& opt, MapAssemblyStats* statsOut)
{
    if (trajIn.empty()) throw Error("map assembly: the trajectory has no poses");
    if (!(opt.maxDt >= 0) || !std::isfinite(opt.maxDt))
        throw Error("map assembly: max time difference must be finite and >= 0");
    if (opt.scanStep == 0) throw Error("map assembly: scan step must be at least 1");
    if (!(opt.voxel >= 0) || !std::isfinite(opt.voxel))
        throw Error("map assembly: voxel size must be finite and >= 0");
    if (!(opt.minRange >= 0) || !(opt.maxRange >= 0))
        throw Error("map assembly: ranges must be >= 0");

    Trajectory traj = trajIn;
    std::sort(traj.begin(), traj.end(),
              [](const StampedPose& a, const StampedPose& b) { return a.t < b.t; });

    RawlogReader reader(rawlogPath);
    MapAssemblyStats st;
    PointCloud map, scan, tmp;
    std::vector<std::uint64_t> keys;
    std::vector<std::uint32_t> order;
    bool allIntensity = true;
    std::size_t compactedSize = 0;
    double firstStamp = NAN, lastStamp = NAN;
    mrpt::obs::CObservation::Ptr obs;
    while (reader.next(obs))
    {
        if (!ObservationProcessor::extractSensorPoints(*obs, scan)) continue;
        const std::size_t idx = st.scansRead++;
        if (opt.maxScans > 0 && st.scansRead > opt.maxScans) break;
        if (idx % opt.scanStep != 0) continue;
        const double t = mrpt::Clock::toDouble(obs->timestamp);
        if (std::isnan(firstStamp)) firstStamp = t;
        lastStamp = t;
        // Nearest pose in time.
        auto it = std::lower_bound(traj.begin(), traj.end(), t,
                                   [](const StampedPose& p, double v) { return p.t < v; });
        const StampedPose* best = nullptr;
        if (it != traj.end()) best = &*it;
        if (it != traj.begin() && (!best || std::abs(std::prev(it)->t - t) < std::abs(best->t - t)))
            best = &*std::prev(it);
        if (!best || std::abs(best->t - t) > opt.maxDt)
        {
            st.scansWithoutPose++;
            continue;
        }
        mrpt::poses::CPose3D sensorPose;
        obs->getSensorPose(sensorPose);
        const Eigen::Isometry3d T = best->T * toIsometry(sensorPose);
        const Eigen::Matrix3f R = T.linear().cast<float>();
        const Eigen::Vector3f tr = T.translation().cast<float>();
        const bool withI = scan.hasIntensity();
        if (!withI && allIntensity)
        {
            allIntensity = false;
            map.intensity.clear();
        }
        const double min2 = opt.minRange * opt.minRange, max2 = opt.maxRange * opt.maxRange;
        for (std::size_t i = 0; i < scan.size(); i++)
        {
            const Eigen::Vector3f p(scan.x[i], scan.y[i], scan.z[i]);
            const double r2 = p.squaredNorm();
            if (!p.allFinite() || r2 < min2 || (opt.maxRange > 0 && r2 > max2)) continue;
            const Eigen::Vector3f w = R * p + tr;
            map.push_back(w.x(), w.y(), w.z());
            if (allIntensity) map.intensity.push_back(scan.intensity[i]);
        }
        st.scansUsed++;
        st.pointsIn += scan.size();
        // Decimate whenever the map doubled since the last pass (amortised O(N log N)).
        if (opt.voxel > 0 && map.size() > 2 * compactedSize + 2000000)
        {
            voxelDedup(map, opt.voxel, keys, order, tmp);
            compactedSize = map.size();
        }
    }
    if (st.scansUsed == 0)
    {
        char buf[256];
        std::snprintf(buf, sizeof(buf),
                      "%zu scans, none within %.3f s of a pose (scan times %.3f..%.3f, poses "
                      "%.3f..%.3f)",
                      st.scansRead, opt.maxDt, firstStamp, lastStamp, traj.front().t,
                      traj.back().t);
        throw Error(rawlogPath + ": " + buf);
    }
    if (opt.voxel > 0) voxelDedup(map, opt.voxel, keys, order, tmp);
    st.pointsOut = map.size();
    if (statsOut) *statsOut = st;
    return map;
}

}  // namespace locus
