#include <locus/common/Error.h>
#include <locus/common/ThreadPool.h>
#include <locus/preprocess/AdaptiveVoxelFilter.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <tuple>
#include <utility>

namespace locus
{
namespace
{
void require(bool ok, const std::string& what)
{
    if (!ok) throw Error("AdaptiveVoxelFilter: " + what);
}
bool finite3(float a, float b, float c)
{
    return std::isfinite(a) && std::isfinite(b) && std::isfinite(c);
}
// floor(v * inv) as a 64-bit cell index, saturated far outside any physical extent.
std::int64_t cellOf(float v, double inv)
{
    constexpr double kLim = 4.0e18;
    const double c = std::floor(double(v) * inv);
    return std::int64_t(std::clamp(c, -kLim, kLim));
}
}  // namespace

AdaptiveVoxelFilter::AdaptiveVoxelFilter(const AdaptiveVoxelFilterParams& p) : params_(p)
{
    require(p.n_desired >= 1, "n_desired must be >= 1, got " + std::to_string(p.n_desired));
    require(std::isfinite(p.min_leaf) && p.min_leaf > 0,
            "min_leaf must be > 0, got " + std::to_string(p.min_leaf));
    require(std::isfinite(p.max_leaf) && p.max_leaf >= p.min_leaf,
            "max_leaf must be >= min_leaf, got " + std::to_string(p.max_leaf));
    require(std::isfinite(p.initial_leaf) && p.initial_leaf >= p.min_leaf &&
                p.initial_leaf <= p.max_leaf,
            "initial_leaf must be in [min_leaf, max_leaf], got " + std::to_string(p.initial_leaf));
    require(std::isfinite(p.gain) && p.gain > 0, "gain must be > 0, got " + std::to_string(p.gain));
    require(p.max_passes >= 1, "max_passes must be >= 1, got " + std::to_string(p.max_passes));
    require(std::isfinite(p.tolerance) && p.tolerance >= 0,
            "tolerance must be >= 0, got " + std::to_string(p.tolerance));
    require(p.threads >= 1, "threads must be >= 1, got " + std::to_string(p.threads));
    pool_ = std::make_unique<ThreadPool>(p.threads);
    reset();
}

AdaptiveVoxelFilter::~AdaptiveVoxelFilter() = default;
AdaptiveVoxelFilter::AdaptiveVoxelFilter(AdaptiveVoxelFilter&&) noexcept = default;
AdaptiveVoxelFilter& AdaptiveVoxelFilter::operator=(AdaptiveVoxelFilter&&) noexcept = default;

void AdaptiveVoxelFilter::reset()
{
    leaf_ = nextLeaf_ = params_.initial_leaf;
    passes_ = 0;
}

double AdaptiveVoxelFilter::updatedLeaf(double leaf, std::size_t count) const
{
    if (count == 0) return leaf;
    // LOCUS 2.0: d_{t+1} = d_t * N / N_desired; generalised with an exponent (see header).
    const double ratio = double(count) / double(params_.n_desired);
    const double d = params_.gain == 1.0 ? leaf * ratio : leaf * std::pow(ratio, params_.gain);
    return std::clamp(d, params_.min_leaf, params_.max_leaf);
}

std::size_t AdaptiveVoxelFilter::filter(const PointCloud& in, PointCloud& out)
{
    in.checkConsistent();
    const Bounds b = computeBounds(in);
    double d = nextLeaf_;
    leaf_ = d;
    if (b.finite == 0)
    {
        out.clear();
        passes_ = 0;
        return 0;
    }
    std::size_t n = voxelizeChecked(in, d, b, out);
    passes_ = 1;
    if (!params_.adaptive) return n;

    const double nd = double(params_.n_desired);
    while (passes_ < params_.max_passes && std::abs(double(n) - nd) > params_.tolerance * nd)
    {
        const double d2 = updatedLeaf(d, n);
        if (d2 == d) break;  // clamped at a limit: another pass would give the same result
        d = d2;
        n = voxelizeChecked(in, d, b, out);
        passes_++;
    }
    leaf_ = d;
    nextLeaf_ = updatedLeaf(d, n);
    return n;
}

std::size_t AdaptiveVoxelFilter::voxelize(const PointCloud& in, double leaf, PointCloud& out)
{
    require(std::isfinite(leaf) && leaf > 0, "leaf must be > 0, got " + std::to_string(leaf));
    in.checkConsistent();
    return voxelizeChecked(in, leaf, computeBounds(in), out);
}

std::size_t AdaptiveVoxelFilter::voxelizeChecked(const PointCloud& in, double leaf, const Bounds& b,
                                                 PointCloud& out)
{
    if (&in != &out) return voxelizeInto(in, leaf, b, out);
    const std::size_t n = voxelizeInto(in, leaf, b, scratch_);
    std::swap(out, scratch_);
    return n;
}

AdaptiveVoxelFilter::Bounds AdaptiveVoxelFilter::computeBounds(const PointCloud& in)
{
    // Min / max and the finite count over fixed chunks, combined in chunk order (exact, so the
    // same for any thread count).
    constexpr std::size_t kChunk = 8192;
    const std::size_t n = in.size(), chunks = (n + kChunk - 1) / kChunk;
    chunkBounds_.assign(chunks, Bounds{});
    pool_->parallelFor(
        chunks,
        [&](std::size_t cb, std::size_t ce)
        {
            for (std::size_t c = cb; c < ce; c++)
            {
                Bounds& b = chunkBounds_[c];
                const std::size_t e = std::min(n, (c + 1) * kChunk);
                for (std::size_t i = c * kChunk; i < e; i++)
                {
                    const float p[3] = {in.x[i], in.y[i], in.z[i]};
                    if (!finite3(p[0], p[1], p[2])) continue;
                    for (int a = 0; a < 3; a++)
                    {
                        if (b.finite == 0 || p[a] < b.min[a]) b.min[a] = p[a];
                        if (b.finite == 0 || p[a] > b.max[a]) b.max[a] = p[a];
                    }
                    b.finite++;
                }
            }
        },
        1);
    Bounds all;
    for (const Bounds& b : chunkBounds_)
    {
        if (b.finite == 0) continue;
        for (int a = 0; a < 3; a++)
        {
            if (all.finite == 0 || b.min[a] < all.min[a]) all.min[a] = b.min[a];
            if (all.finite == 0 || b.max[a] > all.max[a]) all.max[a] = b.max[a];
        }
        all.finite += b.finite;
    }
    return all;
}

std::size_t AdaptiveVoxelFilter::voxelizeInto(const PointCloud& in, double leaf, const Bounds& b,
                                              PointCloud& out)
{
    out.clear();
    if (b.finite == 0) return 0;
    const double inv = 1.0 / leaf;

    // Cell index ranges; floor(v * inv) is monotonic in v, so every finite point falls inside.
    std::int64_t c0[3], dims[3];
    double cells = 1;
    for (int a = 0; a < 3; a++)
    {
        c0[a] = cellOf(b.min[a], inv);
        dims[a] = cellOf(b.max[a], inv) - c0[a] + 1;
        cells *= double(dims[a]);
    }

    if (cells < 4.0e18)
        return accumulateHashed(in, inv, c0, std::uint64_t(dims[0]), std::uint64_t(dims[1]), out);

    // Fallback: extents too large for a 62-bit linear key.
    keys_.resize(b.finite);
    idx_.resize(b.finite);
    sortCellsFallback(in, leaf);
    // Accumulate runs of equal keys into centroids (double sums, deterministic order).
    const bool withI = in.hasIntensity(), withT = in.hasTime();
    const std::size_t m = keys_.size();
    for (std::size_t i = 0; i < m;)
    {
        const std::uint64_t key = keys_[i];
        double sx = 0, sy = 0, sz = 0, si = 0, st = 0;
        std::size_t j = i;
        for (; j < m && keys_[j] == key; j++)
        {
            const std::uint32_t k = idx_[j];
            sx += in.x[k];
            sy += in.y[k];
            sz += in.z[k];
            if (withI) si += in.intensity[k];
            if (withT) st += in.time[k];
        }
        const double w = 1.0 / double(j - i);
        out.push_back(float(sx * w), float(sy * w), float(sz * w));
        if (withI) out.intensity.push_back(float(si * w));
        if (withT) out.time.push_back(float(st * w));
        i = j;
    }
    return out.size();
}

namespace
{
constexpr std::uint32_t kEmptySlot = 0xFFFFFFFFu;
constexpr std::uint64_t kNoKey = ~std::uint64_t(0);  // a non-finite point (keys are < 2^62)
/// Fibonacci hashing of a linear voxel key into a table of 2^bits slots.
inline std::size_t slotOf(std::uint64_t key, int shift)
{
    return std::size_t((key * 0x9E3779B97F4A7C15ull) >> shift);
}
int log2Of(std::size_t pow2)
{
    int b = 0;
    while ((std::size_t(1) << b) < pow2) b++;
    return b;
}
}  // namespace

void AdaptiveVoxelFilter::growTable()
{
    const std::size_t cap = std::max<std::size_t>(table_.size() * 2, 4096);
    table_.assign(cap, kEmptySlot);
    const int shift = 64 - log2Of(cap);
    const std::size_t mask = cap - 1;
    for (std::uint32_t v = 0; v < sums_.size(); v++)
    {
        std::size_t h = slotOf(sums_[v].key, shift);
        while (table_[h] != kEmptySlot) h = (h + 1) & mask;
        table_[h] = v;
    }
}

std::size_t AdaptiveVoxelFilter::accumulateHashed(const PointCloud& in, double inv,
                                                  const std::int64_t c0[3], std::uint64_t nx,
                                                  std::uint64_t ny, PointCloud& out)
{
    // Two passes: the linear voxel key of every point (in parallel; kNoKey if not finite), then
    // one serial pass adding each point to its voxel's sums in input order (an open-addressing
    // table from key to voxel). The voxels are emitted in key order (z, y, x), so the output does
    // not depend on the table size; with the keys computed per point it is bit-identical for any
    // thread count. (Splitting the second pass by key shares, each share scanning all keys, was
    // measured slower on 2 cores.)
    const std::size_t n = in.size();
    keys_.resize(n);
    pool_->parallelFor(
        n,
        [&](std::size_t b, std::size_t e)
        {
            for (std::size_t i = b; i < e; i++)
            {
                const float px = in.x[i], py = in.y[i], pz = in.z[i];
                if (!finite3(px, py, pz))
                {
                    keys_[i] = kNoKey;
                    continue;
                }
                const std::uint64_t cx = std::uint64_t(cellOf(px, inv) - c0[0]);
                const std::uint64_t cy = std::uint64_t(cellOf(py, inv) - c0[1]);
                const std::uint64_t cz = std::uint64_t(cellOf(pz, inv) - c0[2]);
                keys_[i] = cx + nx * (cy + ny * cz);  // < 2^62
            }
        },
        1024);
    sums_.clear();
    if (table_.empty())
        growTable();
    else
        std::fill(table_.begin(), table_.end(), kEmptySlot);
    int shift = 64 - log2Of(table_.size());
    std::size_t mask = table_.size() - 1;
    const bool withI = in.hasIntensity(), withT = in.hasTime();
    // Consecutive returns (one firing column, one ring) often share a voxel: remember the last one.
    std::uint64_t lastKey = kNoKey;
    std::uint32_t lastVoxel = 0;
    for (std::size_t i = 0; i < n; i++)
    {
        const std::uint64_t key = keys_[i];
        if (key == kNoKey) continue;
        std::uint32_t v = lastVoxel;
        std::size_t h = key == lastKey ? 0 : slotOf(key, shift);
        while (key != lastKey)
        {
            v = table_[h];
            if (v == kEmptySlot)
            {
                v = std::uint32_t(sums_.size());
                sums_.push_back({key, 0, 0, 0, 0, 0, 0});
                table_[h] = v;
                if (2 * sums_.size() > table_.size())  // keep the load factor <= 1/2
                {
                    growTable();
                    shift = 64 - log2Of(table_.size());
                    mask = table_.size() - 1;
                }
                break;
            }
            if (sums_[v].key == key) break;
            h = (h + 1) & mask;
        }
        lastKey = key;
        lastVoxel = v;
        VoxelSum& s = sums_[v];
        s.x += in.x[i];
        s.y += in.y[i];
        s.z += in.z[i];
        if (withI) s.intensity += in.intensity[i];
        if (withT) s.time += in.time[i];
        s.count++;
    }
    order_.resize(sums_.size());
    for (std::uint32_t v = 0; v < order_.size(); v++) order_[v] = v;
    std::sort(order_.begin(), order_.end(),
              [&](std::uint32_t a, std::uint32_t b) { return sums_[a].key < sums_[b].key; });
    out.reserve(sums_.size());
    if (withI) out.intensity.reserve(sums_.size());
    if (withT) out.time.reserve(sums_.size());
    for (const std::uint32_t v : order_)
    {
        const VoxelSum& s = sums_[v];
        const double w = 1.0 / double(s.count);
        out.push_back(float(s.x * w), float(s.y * w), float(s.z * w));
        if (withI) out.intensity.push_back(float(s.intensity * w));
        if (withT) out.time.push_back(float(s.time * w));
    }
    return out.size();
}

void AdaptiveVoxelFilter::sortCellsFallback(const PointCloud& in, double leaf)
{
    // Extents too large for a 62-bit linear key (e.g. far outliers with a tiny leaf): sort the
    // cell triples themselves, then replace them by run numbers so the accumulation is shared.
    const double inv = 1.0 / leaf;
    cells_.clear();
    for (std::size_t i = 0; i < in.size(); i++)
    {
        const float px = in.x[i], py = in.y[i], pz = in.z[i];
        if (!finite3(px, py, pz)) continue;
        cells_.push_back({cellOf(pz, inv), cellOf(py, inv), cellOf(px, inv), std::uint32_t(i)});
    }
    std::sort(cells_.begin(), cells_.end(),
              [](const Cell& a, const Cell& b)
              { return std::tie(a.cz, a.cy, a.cx, a.idx) < std::tie(b.cz, b.cy, b.cx, b.idx); });
    std::uint64_t run = 0;
    for (std::size_t r = 0; r < cells_.size(); r++)
    {
        if (r > 0 && (cells_[r].cz != cells_[r - 1].cz || cells_[r].cy != cells_[r - 1].cy ||
                      cells_[r].cx != cells_[r - 1].cx))
            run++;
        keys_[r] = run;
        idx_[r] = cells_[r].idx;
    }
}

}  // namespace locus
