#include <locus/maps/DoubleBufferedMap.h>

#include <cmath>
#include <cstdint>
#include <unordered_set>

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
}

void appendCloud(PointCloud& out, const PointCloud& in)
{
    for (std::size_t i = 0; i < in.size(); i++) appendPoint(out, in, i);
}

bool insideBox(const PointCloud& c, std::size_t i, const Eigen::Vector3d& ctr, double h)
{
    return std::abs(c.x[i] - ctr.x()) <= h && std::abs(c.y[i] - ctr.y()) <= h &&
           std::abs(c.z[i] - ctr.z()) <= h;
}

std::uint64_t voxelKey(float x, float y, float z, double inv)
{
    // 21 bits per axis, offset so that +-1e6 voxels fit.
    const auto q = [inv](float v)
    {
        return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v * inv)) +
                                          (1 << 20)) &
               0x1FFFFF;
    };
    return (q(x) << 42) | (q(y) << 21) | q(z);
}

/// Crop `base` to the window, then add `added` (in order), skipping points outside the window and
/// points falling in an occupied voxel.
PointCloud buildCloud(const PointCloud* base, const PointCloud& added, const Eigen::Vector3d& ctr,
                      const LocalMapParams& p)
{
    PointCloud out;
    const std::size_t nBase = base ? base->size() : 0;
    out.reserve(nBase + added.size());
    for (auto* v : {&out.nx, &out.ny, &out.nz}) v->reserve(nBase + added.size());
    const double h = p.windowHalfSize;
    const bool dedup = p.voxelLeaf > 0;
    const double inv = dedup ? 1.0 / p.voxelLeaf : 0.0;
    std::unordered_set<std::uint64_t> occupied;
    if (dedup) occupied.reserve(2 * (nBase + added.size()));
    for (std::size_t i = 0; i < nBase; i++)
        if (insideBox(*base, i, ctr, h))
        {
            appendPoint(out, *base, i);
            if (dedup) occupied.insert(voxelKey(base->x[i], base->y[i], base->z[i], inv));
        }
    for (std::size_t i = 0; i < added.size(); i++)
    {
        if (!insideBox(added, i, ctr, h)) continue;
        if (dedup && !occupied.insert(voxelKey(added.x[i], added.y[i], added.z[i], inv)).second)
            continue;
        appendPoint(out, added, i);
    }
    return out;
}
}  // namespace

DoubleBufferedMap::DoubleBufferedMap(const LocalMapParams& params) : params_(params)
{
    active_ = std::make_shared<MapSnapshot>(PointCloud());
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

void DoubleBufferedMap::insert(const PointCloud& pts)
{
    if (pts.empty()) return;
    std::lock_guard<std::mutex> lk(mtx_);
    centered_ = true;  // without updateRobotPosition() first, the window is centred at the origin
    appendCloud(pending_, pts);
    if (!jobRunning_ && !jobPending_) startRebuildLocked();
}

void DoubleBufferedMap::updateRobotPosition(const Eigen::Vector3d& p)
{
    std::lock_guard<std::mutex> lk(mtx_);
    if (!centered_)
    {
        center_ = p;
        centered_ = true;
        return;
    }
    if ((p - center_).cwiseAbs().maxCoeff() <= params_.recenterDistance) return;
    center_ = p;
    recropNeeded_ = true;
    if (!jobRunning_ && !jobPending_) startRebuildLocked();
}

void DoubleBufferedMap::startRebuildLocked()
{
    // Caller holds mtx_ and no job is running: hand the pending points to the worker.
    std::swap(inFlight_, pending_);
    pending_.clear();
    jobCenter_ = center_;
    recropNeeded_ = false;
    jobPending_ = true;
    cv_.notify_all();
}

void DoubleBufferedMap::workerLoop()
{
    std::unique_lock<std::mutex> lk(mtx_);
    for (;;)
    {
        cv_.wait(lk, [this] { return stop_ || jobPending_; });
        if (stop_) return;
        jobPending_ = false;
        jobRunning_ = true;
        // The base is the newest finished snapshot (ready_ if not yet swapped in).
        std::shared_ptr<const MapSnapshot> base = ready_ ? ready_ : active_;
        const Eigen::Vector3d ctr = jobCenter_;
        lk.unlock();
        auto snap =
            std::make_shared<MapSnapshot>(buildCloud(&base->cloud(), inFlight_, ctr, params_));
        lk.lock();
        inFlight_.clear();
        ready_ = std::move(snap);
        rebuilds_++;
        jobRunning_ = false;
        // Replay what was inserted meanwhile, or a re-crop requested meanwhile.
        if (!pending_.empty() || recropNeeded_) startRebuildLocked();
        cv_.notify_all();
    }
}

void DoubleBufferedMap::swapIfReadyLocked()
{
    if (ready_)
    {
        active_ = std::move(ready_);
        ready_.reset();
    }
}

std::shared_ptr<const RegistrationTarget> DoubleBufferedMap::target()
{
    return snapshot();
}

std::shared_ptr<const MapSnapshot> DoubleBufferedMap::snapshot()
{
    std::unique_lock<std::mutex> lk(mtx_);
    if (params_.deterministic) cv_.wait(lk, [this] { return !jobRunning_ && !jobPending_; });
    swapIfReadyLocked();
    return active_;
}

void DoubleBufferedMap::sync()
{
    std::unique_lock<std::mutex> lk(mtx_);
    cv_.wait(lk, [this] { return !jobRunning_ && !jobPending_; });
    swapIfReadyLocked();
}

std::size_t DoubleBufferedMap::size() const
{
    std::lock_guard<std::mutex> lk(mtx_);
    const auto& newest = ready_ ? ready_ : active_;
    return newest->size() + inFlight_.size() + pending_.size();
}

std::size_t DoubleBufferedMap::memoryBytes() const
{
    std::lock_guard<std::mutex> lk(mtx_);
    std::size_t b = active_->memoryBytes() + (ready_ ? ready_->memoryBytes() : 0);
    for (const PointCloud* c : {&pending_, &inFlight_})
        for (const auto* v : {&c->x, &c->y, &c->z, &c->nx, &c->ny, &c->nz})
            b += v->capacity() * sizeof(float);
    return b;
}

void DoubleBufferedMap::exportPoints(PointCloud& out)
{
    sync();
    std::lock_guard<std::mutex> lk(mtx_);
    out = active_->cloud();
}

std::size_t DoubleBufferedMap::rebuilds() const
{
    std::lock_guard<std::mutex> lk(mtx_);
    return rebuilds_;
}

}  // namespace locus
