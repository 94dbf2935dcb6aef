#include <locus/common/Error.h>
#include <locus/common/KdTree.h>
#include <locus/maps/DoubleBufferedMap.h>
#include <locus/preprocess/NormalEstimator.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <utility>

#include "InputCheck.h"

namespace locus
{
namespace
{
void appendPoint(PointCloud& out, const PointCloud& in, std::size_t i)
{
    out.x.push_back(in.x[i]);
    out.y.push_back(in.y[i]);
    out.z.push_back(in.z[i]);
    out.nx.push_back(in.nx[i]);
    out.ny.push_back(in.ny[i]);
    out.nz.push_back(in.nz[i]);
    detail::appendTilt(out, in, i);
    detail::appendSupport(out, in, i);
}

void reserveWithNormals(PointCloud& c, std::size_t n)
{
    for (auto* v : {&c.x, &c.y, &c.z, &c.nx, &c.ny, &c.nz}) v->reserve(n);
}

/// Voxel key: 21 bits per axis (two's complement cell index, wrapped). Wrapping only merges voxels
/// 2^21 cells apart (2 km at a 1 mm leaf), which never share a window.
std::uint64_t voxelKey(float x, float y, float z, double inv)
{
    const auto q = [inv](float v) {
        return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v * inv))) &
               0x1FFFFF;
    };
    return (q(x) << 42) | (q(y) << 21) | q(z);
}

bool removed(const PointCloud& c, std::size_t i, const std::optional<Eigen::AlignedBox3d>& keep,
             const std::vector<DoubleBufferedMap::Removal>& rem)
{
    if (keep && !pointInBox(c.x[i], c.y[i], c.z[i], *keep)) return true;
    for (const auto& r : rem)
        if (r.ball ? pointInBall(c.x[i], c.y[i], c.z[i], r.center, r.radius2)
                   : pointInBox(c.x[i], c.y[i], c.z[i], r.box))
            return true;
    return false;
}

/// Which points refineNormalsAround estimates again.
enum class RefineSet
{
    Fresh,   ///< the points just added
    Around,  ///< their k nearest map points (after a Fresh pass on the same snapshot)
};

/// LocalMapParams::refineNormalsK: the normals (tilts, radii) of the points just added (and, with
/// RefineSet::Around, of their k nearest map points) estimated again from the map's own
/// neighbourhoods. A point first seen far away got its normal from a sparse scan neighbourhood
/// that reaches across rings and onto other surfaces (on a tunnel floor 10-20 m ahead: 7 deg
/// towards the sensor on average); the map holds many scans there, and the neighbourhood of a
/// point inside the map surrounds it. With radii, only points whose normal came from a wider
/// neighbourhood than the map's at the added point are estimated (refine() keeps the others).
/// `search`: an index over `out`'s points (a snapshot's own tree, also for a copy of its cloud);
/// null: a k-d tree is built here. `known` (with `search`): the fresh points' neighbours, filled
/// by the Fresh pass (and used by its refine) and read by an Around pass over the same points
/// and index, which then searches again only around them. Each answer is the search's own, so
/// the results are those without it.
void refineNormalsAround(PointCloud& out, const std::vector<std::uint32_t>& fresh,
                         const LocalMapParams& p, RefineSet set,
                         const NeighbourSearch* search = nullptr, KnownNeighbours* known = nullptr)
{
    if (known && set == RefineSet::Fresh) known->reset(0, 0);  // nothing stale survives
    if (p.refineNormalsK <= 0 || fresh.empty() || out.size() < 3) return;
    // A 2D laser's map (NormalEstimatorParams::planar: every normal exactly in the x-y plane) is
    // refined with the same 2D PCA and the 2D neighbourhood size: the 3D PCA of points in one
    // plane is that plane's normal. A 3D map has a normal with n_z != 0 among its first points
    // (the loop ends there).
    const bool planar =
        std::all_of(out.nz.begin(), out.nz.end(), [](float v) { return v == 0.0f; });
    KdTree own;
    if (!search) own.build(&out);
    const std::size_t k =
        std::size_t(planar && p.refineNormalsK2d > 0 ? p.refineNormalsK2d : p.refineNormalsK);
    std::vector<std::uint32_t> which, idx(k);
    std::vector<float> d2(k);
    which.reserve(fresh.size() * 4);
    const bool withSupport = out.hasSupport();
    // Around: the fresh points themselves are left out. The Fresh pass estimated them on the same
    // points and tree, so the estimate would be the same, and refine() keeps a normal whose new
    // estimate is not strictly better: skipping them changes no result (a sixth of the
    // estimates on balm_os0_indoor, where every scan is a keyframe). A candidate's priority is
    // by how much wider its neighbourhood was than the map's at the fresh point beside it
    // (support / local, the largest over those points; 0: not a candidate, -1: fresh).
    std::vector<float> priority;
    if (set == RefineSet::Around)
    {
        priority.assign(out.size(), 0.0f);
        for (const std::uint32_t f : fresh) priority[f] = -1.0f;
    }
    if (!search) known = nullptr;
    // Around: the Fresh pass's answers, when it left them for these very points.
    const bool reuse = known && set == RefineSet::Around && known->k() == k &&
                       known->points() == out.size() && known->rows() == fresh.size();
    if (known && set == RefineSet::Fresh) known->reset(k, out.size());
    KnnChain chain;  // the fresh points come in voxel order: each bounds the next one's search
    for (const std::uint32_t f : fresh)
    {
        const std::uint32_t* ni = idx.data();
        const float* nd = d2.data();
        std::size_t n = 0;
        if (!(reuse && known->find(f, ni, nd, n)))  // find leaves ni / nd as they were
        {
            const float q[3] = {out.x[f], out.y[f], out.z[f]};
            const float bound2 = chain.bound2(q);
            n = search ? search->knn(q, k, bound2, idx.data(), d2.data())
                       : own.knn(q, k, bound2, idx.data(), d2.data());
            chain.record(q, n, k, d2.data());
            if (known && set == RefineSet::Fresh) known->add(f, idx.data(), d2.data(), n);
        }
        if (n == 0) continue;
        const float local = std::sqrt(nd[n - 1]);
        const auto wider = [&](std::uint32_t i) { return !withSupport || out.support[i] > local; };
        if (set == RefineSet::Fresh)
        {
            if (wider(f)) which.push_back(f);
            continue;
        }
        for (std::size_t j = 0; j < n; j++)
        {
            const std::uint32_t i = ni[j];
            if (priority[i] < 0.0f || !wider(i)) continue;
            if (priority[i] == 0.0f) which.push_back(i);
            const float r = withSupport && local > 0.0f ? out.support[i] / local : 1.0f;
            priority[i] = std::max(priority[i], std::max(r, 1.0f));
        }
    }
    // LocalMapParams::refineBudget: the points whose neighbourhood shrank most first (ties by
    // index, so the choice depends on the map alone); the others keep their normals until a
    // later rebuild adds points beside them again.
    const std::size_t budget = set == RefineSet::Around && p.refineBudget > 0
                                   ? std::size_t(std::ceil(p.refineBudget * double(fresh.size())))
                                   : which.size();
    if (which.size() > budget)
    {
        const auto before = [&](std::uint32_t a, std::uint32_t b)
        { return priority[a] > priority[b] || (priority[a] == priority[b] && a < b); };
        std::nth_element(which.begin(), which.begin() + std::ptrdiff_t(budget), which.end(),
                         before);
        which.resize(budget);
    }
    std::sort(which.begin(), which.end());  // each candidate is listed once (priority above)
    NormalEstimatorParams np;
    np.k = int(k);
    np.tilt_variance = out.hasTilt();
    np.support_radius = out.hasSupport();
    np.planar = planar;
    NormalEstimator est(np);
    if (search && known && set == RefineSet::Fresh)
        est.refine(out, *search, which, *known);  // the answers just found, not searched again
    else if (search)
        est.refine(out, *search, which);
    else
        est.refine(out, own, which);
}

/// The next snapshot's cloud: `base` without the removed points (crop to the windows seen, then the
/// requested removals), plus `added` (already filtered by window and removals at request time).
/// With de-duplication, `base` is sorted by voxel key with unique keys and so is the output.
/// `fresh` gets the output indices of the added points when the map refines normals.
PointCloud buildCloud(const PointCloud& base, const PointCloud& added,
                      const std::optional<Eigen::AlignedBox3d>& keep,
                      const std::vector<DoubleBufferedMap::Removal>& rem, const LocalMapParams& p,
                      std::vector<std::uint32_t>& fresh)
{
    fresh.clear();
    PointCloud out;
    const std::size_t nb = base.size(), na = added.size();
    std::vector<char> keepBase(nb);
    std::size_t kept = 0;
    for (std::size_t i = 0; i < nb; i++)
    {
        keepBase[i] = !removed(base, i, keep, rem);
        kept += keepBase[i];
    }
    if (!(p.voxelLeaf > 0))
    {
        reserveWithNormals(out, kept + na);
        for (std::size_t i = 0; i < nb; i++)
            if (keepBase[i]) appendPoint(out, base, i);
        for (std::size_t i = 0; i < na; i++)
        {
            if (p.refineNormalsK > 0) fresh.push_back(std::uint32_t(out.size()));
            appendPoint(out, added, i);
        }
        return out;
    }
    const double inv = 1.0 / p.voxelLeaf;
    auto baseKey = [&](std::size_t i) { return voxelKey(base.x[i], base.y[i], base.z[i], inv); };
    // New points by (key, insertion order): the first new point of a voxel is the candidate.
    std::vector<std::pair<std::uint64_t, std::uint32_t>> ak(na);
    for (std::size_t i = 0; i < na; i++)
        ak[i] = {voxelKey(added.x[i], added.y[i], added.z[i], inv), std::uint32_t(i)};
    std::sort(ak.begin(), ak.end());
    std::size_t m = 0;
    for (std::size_t j = 0; j < na; j++)
    {
        if (j > 0 && ak[j].first == ak[j - 1].first) continue;
        // Occupied by a surviving base point? (base keys are sorted and unique)
        std::size_t lo = 0, hi = nb;
        while (lo < hi)
        {
            const std::size_t mid = (lo + hi) / 2;
            if (baseKey(mid) < ak[j].first)
                lo = mid + 1;
            else
                hi = mid;
        }
        if (lo < nb && keepBase[lo] && baseKey(lo) == ak[j].first) continue;
        ak[m++] = ak[j];
    }
    ak.resize(m);
    reserveWithNormals(out, kept + m);
    if (p.refineNormalsK > 0) fresh.reserve(m);
    std::size_t i = 0, j = 0;
    while (i < nb || j < m)
    {
        if (i < nb && !keepBase[i])
        {
            i++;
            continue;
        }
        if (j >= m || (i < nb && baseKey(i) < ak[j].first))
            appendPoint(out, base, i++);
        else
        {
            if (p.refineNormalsK > 0) fresh.push_back(std::uint32_t(out.size()));
            appendPoint(out, added, ak[j++].second);
        }
    }
    return out;
}

double threadCpuSeconds()
{
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

std::size_t cloudBytes(const PointCloud& c)
{
    std::size_t b = 0;
    for (const auto* v :
         {&c.x, &c.y, &c.z, &c.nx, &c.ny, &c.nz, &c.tilt, &c.support, &c.intensity, &c.time})
        b += v->capacity() * sizeof(float);
    return b;
}

void filterInPlace(PointCloud& c, const std::optional<Eigen::AlignedBox3d>& keep,
                   const std::vector<DoubleBufferedMap::Removal>& rem)
{
    std::size_t w = 0;
    const bool withTilt = c.hasTilt(), withSupport = c.hasSupport();
    for (std::size_t i = 0; i < c.size(); i++)
    {
        if (removed(c, i, keep, rem)) continue;
        c.x[w] = c.x[i];
        c.y[w] = c.y[i];
        c.z[w] = c.z[i];
        c.nx[w] = c.nx[i];
        c.ny[w] = c.ny[i];
        c.nz[w] = c.nz[i];
        if (withTilt) c.tilt[w] = c.tilt[i];
        if (withSupport) c.support[w] = c.support[i];
        w++;
    }
    for (auto* v : {&c.x, &c.y, &c.z, &c.nx, &c.ny, &c.nz}) v->resize(w);
    if (withTilt) c.tilt.resize(w);
    if (withSupport) c.support.resize(w);
}
}  // namespace

DoubleBufferedMap::DoubleBufferedMap(const LocalMapParams& params)
    : params_(params), window_(params.windowHalfSize, params.recenterDistance)
{
    active_ = std::make_shared<MapSnapshot>(PointCloud(), params_.kdLeafMaxSize);
    newest_ = active_;
    worker_ = std::thread([this] { workerLoop(); });
}

DoubleBufferedMap::~DoubleBufferedMap()
{
    {
        std::lock_guard<std::mutex> lk(mtx_);
        stop_ = true;
    }
    cv_.notify_all();
    worker_.join();
}

void DoubleBufferedMap::closeOpenLocked()
{
    if (open_.empty()) return;
    open_.id = ++closed_;
    queue_.push_back(std::move(open_));
    open_ = Batch();
    cv_.notify_all();
}

void DoubleBufferedMap::insert(const PointCloud& pts)
{
    if (pts.empty()) return;
    detail::requireNormals(pts, "DoubleBufferedMap::insert");
    std::lock_guard<std::mutex> lk(mtx_);
    insertLocked(pts, false);
}

void DoubleBufferedMap::insertLaggable(const PointCloud& pts)
{
    if (pts.empty()) return;
    detail::requireNormals(pts, "DoubleBufferedMap::insertLaggable");
    std::lock_guard<std::mutex> lk(mtx_);
    insertLocked(pts, true);
}

void DoubleBufferedMap::insertLocked(const PointCloud& pts, bool laggable)
{
    window_.ensureCentered();
    for (std::size_t i = 0; i < pts.size(); i++)
        if (window_.contains(pts.x[i], pts.y[i], pts.z[i])) appendPoint(open_.added, pts, i);
    if (open_.added.empty()) return;
    closeOpenLocked();
    if (!laggable) lastUrgent_ = closed_;
}

void DoubleBufferedMap::updateRobotPosition(const Eigen::Vector3d& p)
{
    std::lock_guard<std::mutex> lk(mtx_);
    if (!window_.update(p)) return;
    // Re-centred: everything present now must be cropped to the new box, at the next batch.
    const Eigen::AlignedBox3d box = window_.box();
    open_.keep = open_.keep ? open_.keep->intersection(box) : box;
}

void DoubleBufferedMap::removeLocked(const Removal& r)
{
    // Applied to the base of the batch's rebuild, which holds every point inserted before.
    open_.removals.push_back(r);
    closeOpenLocked();
    lastUrgent_ = closed_;
}

void DoubleBufferedMap::removeBox(const Eigen::AlignedBox3d& box)
{
    Removal r;
    r.box = box;
    std::lock_guard<std::mutex> lk(mtx_);
    removeLocked(r);
}

void DoubleBufferedMap::removeRadius(const Eigen::Vector3d& center, double radius)
{
    if (!(radius >= 0)) return;
    Removal r;
    r.ball = true;
    r.center = center;
    r.radius2 = radius * radius;
    std::lock_guard<std::mutex> lk(mtx_);
    removeLocked(r);
}

std::uint64_t DoubleBufferedMap::floorLocked() const
{
    // The oldest snapshot a target() may still serve: the one the last call wanted (it may be
    // waiting for it), or every batch closed so far before the first call. Later calls want
    // newer ones, and none is older than the active one.
    if (closedAtTarget_.empty()) return closed_;
    return std::max(activeId_, closedAtTarget_.front());
}

void DoubleBufferedMap::workerLoop()
{
    std::unique_lock<std::mutex> lk(mtx_);
    for (;;)
    {
        cv_.wait(lk, [this] { return stop_ || !queue_.empty(); });
        if (stop_) return;
        running_ = std::move(queue_.front());
        queue_.pop_front();
        // Real-time mode: the batches queued behind this one are merged into it (their crops
        // and removals also apply to its points). Deterministic mode: one snapshot per batch.
        while (!params_.deterministic && !queue_.empty())
        {
            Batch& next = queue_.front();
            filterInPlace(running_.added, next.keep, next.removals);
            for (std::size_t i = 0; i < next.added.size(); i++)
                appendPoint(running_.added, next.added, i);
            running_.removals.insert(running_.removals.end(), next.removals.begin(),
                                     next.removals.end());
            if (next.keep)
                running_.keep = running_.keep ? running_.keep->intersection(*next.keep) : next.keep;
            running_.id = next.id;
            queue_.pop_front();
        }
        jobRunning_ = true;
        std::shared_ptr<const MapSnapshot> base = newest_;
        jobBase_ = base;
        lk.unlock();
        const double cpu0 = threadCpuSeconds();
        const auto wall0 = std::chrono::steady_clock::now();
        // The base's refined normals, when the refine after the base's rebuild made them (the
        // same points in the same order: only normals, tilts and radii differ).
        const PointCloud& baseCloud = refinedFor_ == base ? refinedBase_ : base->cloud();
        // With refineNormalsK, the added points' own normals are refined before the snapshot is
        // served (the scans register against them next), on the snapshot's own tree; the
        // neighbourhoods around them after it is served (below).
        const MapSnapshot::Finish refineAdded = [this](PointCloud& c, const MapSnapshot& s)
        { refineNormalsAround(c, fresh_, params_, RefineSet::Fresh, &s, &freshNeighbours_); };
        std::shared_ptr<const MapSnapshot> built = std::make_shared<MapSnapshot>(
            buildCloud(baseCloud, running_.added, running_.keep, running_.removals, params_,
                       fresh_),
            params_.kdLeafMaxSize,
            params_.refineNormalsK > 0 ? refineAdded : MapSnapshot::Finish());
        const double cpu = threadCpuSeconds() - cpu0;
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
        lk.lock();
        rebuildCpu_ += cpu;
        lastRebuildWall_ = wall;
        Batch used = std::move(running_);  // freed outside the mutex, below
        running_ = Batch();
        jobBase_.reset();
        refinedFor_.reset();     // used (or superseded) by this rebuild
        PointCloud usedRefined;  // freed outside the mutex, below
        std::swap(usedRefined, refinedBase_);
        newest_ = built;
        built_ = used.id;
        rebuilds_++;
        // The snapshots target() can no longer serve (real-time mode: all but the newest).
        std::vector<std::shared_ptr<const MapSnapshot>> released;
        const std::uint64_t floor = params_.deterministic ? floorLocked() : built_;
        while (!finished_.empty() && finished_.front().first < floor)
        {
            released.push_back(std::move(finished_.front().second));
            finished_.pop_front();
        }
        if (built_ >= floor) finished_.emplace_back(built_, built);
        // Free superseded buffers outside the mutex, before reporting completion.
        lk.unlock();
        released.clear();
        base.reset();
        usedRefined = PointCloud();
        used = Batch();
        lk.lock();
        jobRunning_ = false;
        cv_.notify_all();
        if (params_.refineNormalsK > 0 && !fresh_.empty())
        {
            // LocalMapParams::refineNormalsK, after the snapshot is served: the normals around
            // its new points are estimated again on a copy, which the next rebuild starts from.
            // Off the scans' path (they wait for rebuilds in deterministic mode: ~14 000 points
            // per keyframe on a 500 m tunnel, ~30 ms, without LocalMapParams::refineBudget), and
            // deterministic: the worker does one thing at a time, and the copy depends only on
            // this snapshot. The next rebuild waits for it, so its cost is what a scan waits
            // for where every scan is a keyframe (balm_os0_indoor every 2nd scan: 27-41 ms per
            // keyframe on a 27 000-61 000 point map without a budget, ~8 ms with budget 1).
            refining_ = true;
            lk.unlock();
            const double rcpu0 = threadCpuSeconds();
            PointCloud refined = built->cloud();  // the same points: the snapshot's tree serves
            refineNormalsAround(refined, fresh_, params_, RefineSet::Around, built.get(),
                                &freshNeighbours_);
            const double rcpu = threadCpuSeconds() - rcpu0;
            lk.lock();
            refinedBase_ = std::move(refined);
            refinedFor_ = built;
            rebuildCpu_ += rcpu;
            refining_ = false;
            cv_.notify_all();
        }
        built.reset();  // newest_ still holds it: never the last reference
    }
}

void DoubleBufferedMap::serveLocked(std::uint64_t wanted, std::unique_lock<std::mutex>& lk,
                                    std::vector<std::shared_ptr<const MapSnapshot>>& released)
{
    // Serves the snapshot of batch `wanted` (deterministic mode: waits for it), or the newest
    // finished one (real-time mode); never an older one than served before.
    if (params_.deterministic)
    {
        wanted = std::max(wanted, activeId_);
        cv_.wait(lk, [&] { return built_ >= wanted; });
        while (!finished_.empty() && finished_.front().first < wanted)
        {
            released.push_back(std::move(finished_.front().second));
            finished_.pop_front();
        }
        if (!finished_.empty() && finished_.front().first == wanted)
        {
            released.push_back(std::move(active_));
            active_ = finished_.front().second;
            activeId_ = wanted;
        }
        return;
    }
    if (finished_.empty()) return;
    released.push_back(std::move(active_));
    active_ = std::move(finished_.back().second);
    activeId_ = finished_.back().first;
    for (auto& f : finished_) released.push_back(std::move(f.second));
    finished_.clear();
}

std::shared_ptr<const MapSnapshot> DoubleBufferedMap::snapshot()
{
    std::vector<std::shared_ptr<const MapSnapshot>> released;  // freed after the mutex
    std::unique_lock<std::mutex> lk(mtx_);
    serveLocked(closed_, lk, released);
    auto s = active_;
    lk.unlock();
    return s;
}

std::shared_ptr<const RegistrationTarget> DoubleBufferedMap::target()
{
    std::vector<std::shared_ptr<const MapSnapshot>> released;  // freed after the mutex
    std::unique_lock<std::mutex> lk(mtx_);
    // LocalMapParams::deterministicLag: the batches closed before the call deterministicLag
    // calls ago (before the first one for the first calls), and those of every insert() and
    // removal so far.
    const std::size_t lag = std::size_t(std::max(0, params_.deterministicLag));
    closedAtTarget_.push_back(closed_);
    while (closedAtTarget_.size() > lag + 1) closedAtTarget_.pop_front();
    serveLocked(std::max(closedAtTarget_.front(), lastUrgent_), lk, released);
    auto s = active_;
    lk.unlock();
    return s;
}

std::size_t DoubleBufferedMap::knn(const Eigen::Vector3f& q, std::size_t k,
                                   std::vector<MapNeighbor>& out) const
{
    std::shared_ptr<const MapSnapshot> s;
    {
        std::unique_lock<std::mutex> lk(mtx_);
        if (params_.deterministic) cv_.wait(lk, [this] { return built_ >= closed_; });
        s = newest_;
    }
    return s->knn(q.data(), k, out);
}

std::size_t DoubleBufferedMap::radiusSearch(const Eigen::Vector3f& q, float radius,
                                            std::vector<MapNeighbor>& out) const
{
    std::shared_ptr<const MapSnapshot> s;
    {
        std::unique_lock<std::mutex> lk(mtx_);
        if (params_.deterministic) cv_.wait(lk, [this] { return built_ >= closed_; });
        s = newest_;
    }
    return s->radius(q.data(), radius, out);
}

void DoubleBufferedMap::sync()
{
    std::vector<std::shared_ptr<const MapSnapshot>> released;  // freed after the mutex
    std::unique_lock<std::mutex> lk(mtx_);
    closeOpenLocked();  // pending window crops too
    cv_.wait(lk, [this] { return queue_.empty() && !jobRunning_ && !refining_; });
    // Everything is visible from now on (a lagged target() never serves an older snapshot).
    if (newest_ != active_)
    {
        released.push_back(std::move(active_));
        active_ = newest_;
        activeId_ = built_;
    }
    for (auto& f : finished_) released.push_back(std::move(f.second));
    finished_.clear();
    lk.unlock();
}

bool DoubleBufferedMap::rebuilding() const
{
    std::lock_guard<std::mutex> lk(mtx_);
    return jobRunning_ || !queue_.empty();
}

double DoubleBufferedMap::rebuildCpuSeconds() const
{
    std::lock_guard<std::mutex> lk(mtx_);
    return rebuildCpu_;
}

double DoubleBufferedMap::lastRebuildSeconds() const
{
    std::lock_guard<std::mutex> lk(mtx_);
    return lastRebuildWall_;
}

std::size_t DoubleBufferedMap::size() const
{
    std::lock_guard<std::mutex> lk(mtx_);
    std::size_t n = newest_->size() + running_.added.size() + open_.added.size();
    for (const auto& b : queue_) n += b.added.size();
    return n;
}

MapMemory DoubleBufferedMap::memory() const
{
    std::lock_guard<std::mutex> lk(mtx_);
    MapMemory m;
    // Every distinct live snapshot: the active one, the built ones target() may still serve, the
    // newest, and the base of the running rebuild.
    std::vector<const MapSnapshot*> snaps{active_.get(), newest_.get(), jobBase_.get()};
    for (const auto& f : finished_) snaps.push_back(f.second.get());
    std::sort(snaps.begin(), snaps.end());
    snaps.erase(std::unique(snaps.begin(), snaps.end()), snaps.end());
    for (const MapSnapshot* s : snaps)
    {
        if (!s) continue;
        const MapMemory sm = s->memory();
        m.points += sm.points;
        m.index += sm.index;
    }
    std::size_t removals = open_.removals.capacity() + running_.removals.capacity();
    m.buffers = cloudBytes(open_.added) + cloudBytes(running_.added) + cloudBytes(refinedBase_);
    for (const auto& b : queue_)
    {
        m.buffers += cloudBytes(b.added);
        removals += b.removals.capacity();
    }
    m.buffers += removals * sizeof(Removal);
    return m;
}

void DoubleBufferedMap::exportPoints(PointCloud& out)
{
    sync();
    std::shared_ptr<const MapSnapshot> s = snapshot();
    out = s->cloud();
}

std::size_t DoubleBufferedMap::rebuilds() const
{
    std::lock_guard<std::mutex> lk(mtx_);
    return rebuilds_;
}

Eigen::Vector3d DoubleBufferedMap::windowCenter() const
{
    std::lock_guard<std::mutex> lk(mtx_);
    return window_.center();
}

}  // namespace locus
