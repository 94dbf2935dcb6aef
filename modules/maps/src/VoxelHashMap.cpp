#include <locus/common/Error.h>
#include <locus/maps/VoxelHashMap.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "InputCheck.h"
#include "Regions.h"

namespace locus
{
namespace
{
constexpr std::size_t kInitialSlots = 1024;
constexpr double kCellMargin = 1e-6;  // in cells: covers the rounding of floor(x / voxelSize)
}  // namespace

class VoxelHashMap::View final : public RegistrationTarget
{
   public:
    explicit View(const VoxelHashMap& m) : m_(m) {}
    std::size_t size() const override { return m_.size(); }
    bool nearest(const float* q, float maxDist2, std::uint32_t& idx, float& dist2) const override
    {
        return m_.nearest(q, maxDist2, idx, dist2);
    }
    Eigen::Vector3d point(std::uint32_t i) const override
    {
        const float* p = m_.pointAt(i);
        return {p[0], p[1], p[2]};
    }
    Eigen::Vector3d normal(std::uint32_t i) const override
    {
        const float* n = m_.normalAt(i);
        return {n[0], n[1], n[2]};
    }
    double normalTilt(std::uint32_t i) const override { return m_.tiltAt(i); }

   private:
    const VoxelHashMap& m_;
};

VoxelHashMap::VoxelHashMap(const LocalMapParams& params)
    : params_(params),
      window_(params.windowHalfSize, params.recenterDistance),
      inv_(1.0 / params.voxelSize),
      table_(kInitialSlots),
      view_(std::make_unique<View>(*this))
{
    if (!(params.voxelSize > 0)) throw Error("VoxelHashMap: voxelSize must be > 0");
    if (params.voxelMaxPoints < 1 || params.voxelMaxPoints > 65535)
        throw Error("VoxelHashMap: voxelMaxPoints must be in [1, 65535]");
    for (auto& s : table_) s.used = 0;
}

VoxelHashMap::~VoxelHashMap() = default;

void VoxelHashMap::cellOf(const float* p, std::int32_t* k) const
{
    for (int a = 0; a < 3; a++) k[a] = static_cast<std::int32_t>(std::floor(double(p[a]) * inv_));
}

std::size_t VoxelHashMap::hashOf(const std::int32_t* k) const
{
    std::uint64_t h = std::uint64_t(std::uint32_t(k[0])) * 0x9E3779B97F4A7C15ull;
    h ^= std::uint64_t(std::uint32_t(k[1])) * 0xC2B2AE3D27D4EB4Full;
    h ^= std::uint64_t(std::uint32_t(k[2])) * 0x165667B19E3779F9ull;
    h ^= h >> 29;
    return static_cast<std::size_t>(h) & (table_.size() - 1);
}

std::size_t VoxelHashMap::find(const std::int32_t* k) const
{
    const std::size_t mask = table_.size() - 1;
    for (std::size_t i = hashOf(k);; i = (i + 1) & mask)
    {
        const Slot& s = table_[i];
        if (!s.used) return table_.size();
        if (s.k[0] == k[0] && s.k[1] == k[1] && s.k[2] == k[2]) return i;
    }
}

std::size_t VoxelHashMap::findOrAdd(const std::int32_t* k)
{
    const std::size_t f = find(k);
    if (f != table_.size()) return f;
    if (2 * (used_ + 1) > table_.size()) grow();
    const std::size_t mask = table_.size() - 1;
    std::size_t i = hashOf(k);
    while (table_[i].used) i = (i + 1) & mask;
    Slot& s = table_[i];
    s.k[0] = k[0];
    s.k[1] = k[1];
    s.k[2] = k[2];
    s.head = kNil;
    s.count = 0;
    s.used = 1;
    used_++;
    for (int a = 0; a < 3; a++)
    {
        bbLo_[a] = used_ == 1 ? k[a] : std::min(bbLo_[a], k[a]);
        bbHi_[a] = used_ == 1 ? k[a] : std::max(bbHi_[a], k[a]);
    }
    return i;
}

void VoxelHashMap::grow()
{
    std::vector<Slot> old(table_.size() * 2);
    for (auto& s : old) s.used = 0;
    old.swap(table_);
    const std::size_t mask = table_.size() - 1;
    for (const Slot& s : old)
    {
        if (!s.used) continue;
        std::size_t i = hashOf(s.k);
        while (table_[i].used) i = (i + 1) & mask;
        table_[i] = s;
    }
}

void VoxelHashMap::eraseSlot(std::size_t i)
{
    // Backward-shift deletion: no tombstones, probe chains stay short.
    const std::size_t mask = table_.size() - 1;
    table_[i].used = 0;
    used_--;
    for (std::size_t j = (i + 1) & mask; table_[j].used; j = (j + 1) & mask)
    {
        const std::size_t home = hashOf(table_[j].k);
        // The entry at j may move to the hole at i unless its home lies cyclically in (i, j].
        const bool stays = (i <= j) ? (home > i && home <= j) : (home > i || home <= j);
        if (stays) continue;
        table_[i] = table_[j];
        table_[j].used = 0;
        i = j;
    }
}

void VoxelHashMap::cellBounds(const std::int32_t* k, float* lo, float* hi) const
{
    const double v = params_.voxelSize, pad = kCellMargin * v;
    for (int a = 0; a < 3; a++)
    {
        lo[a] = static_cast<float>(double(k[a]) * v - pad);
        hi[a] = static_cast<float>(double(k[a] + 1) * v + pad);
        // float rounding of the bounds must not shrink the cell
        if (double(lo[a]) > double(k[a]) * v - pad)
            lo[a] = std::nextafter(lo[a], -std::numeric_limits<float>::infinity());
        if (double(hi[a]) < double(k[a] + 1) * v + pad)
            hi[a] = std::nextafter(hi[a], std::numeric_limits<float>::infinity());
    }
}

void VoxelHashMap::insertPoint(const float* p, const float* n, float tilt)
{
    std::int32_t k[3];
    cellOf(p, k);
    const std::size_t si = findOrAdd(k);
    Slot& s = table_[si];
    if (s.count >= params_.voxelMaxPoints) return;
    if (params_.voxelLeaf > 0)
    {
        const float l2 = static_cast<float>(params_.voxelLeaf * params_.voxelLeaf);
        for (std::uint32_t j = s.head; j != kNil; j = pool_[j].next)
            if (squaredDistance(p, pool_[j].p[0], pool_[j].p[1], pool_[j].p[2]) < l2) return;
    }
    std::uint32_t r;
    if (freeHead_ != kNil)
    {
        r = freeHead_;
        freeHead_ = pool_[r].next;
    }
    else
    {
        if (pool_.size() >= kNil) throw Error("VoxelHashMap: too many points");
        r = static_cast<std::uint32_t>(pool_.size());
        pool_.emplace_back();
    }
    PointRec& rec = pool_[r];
    for (int a = 0; a < 3; a++)
    {
        rec.p[a] = p[a];
        rec.n[a] = n[a];
    }
    rec.tilt = tilt;
    if (tilt != 0.0f) anyTilt_ = true;
    rec.next = s.head;
    s.head = r;
    s.count++;
    live_++;
}

void VoxelHashMap::insert(const PointCloud& pts)
{
    if (pts.empty()) return;
    detail::requireNormals(pts, "VoxelHashMap::insert");
    window_.ensureCentered();
    const bool withTilt = pts.hasTilt();
    for (std::size_t i = 0; i < pts.size(); i++)
    {
        if (!window_.contains(pts.x[i], pts.y[i], pts.z[i])) continue;
        const float p[3] = {pts.x[i], pts.y[i], pts.z[i]};
        const float n[3] = {pts.nx[i], pts.ny[i], pts.nz[i]};
        insertPoint(p, n, withTilt ? pts.tilt[i] : 0.0f);
    }
}

template <class Region>
bool VoxelHashMap::filterVoxel(std::size_t si, const Region& r)
{
    Slot& s = table_[si];
    float lo[3], hi[3];
    cellBounds(s.k, lo, hi);
    if (r.disjoint(lo, hi)) return false;
    const bool all = r.covers(lo, hi);
    std::uint32_t* link = &s.head;
    while (*link != kNil)
    {
        const std::uint32_t j = *link;
        if (all || r.contains(pool_[j].p))
        {
            *link = pool_[j].next;
            pool_[j].next = freeHead_;
            freeHead_ = j;
            s.count--;
            live_--;
        }
        else
            link = &pool_[j].next;
    }
    return s.count == 0;
}

bool VoxelHashMap::cellRange(const float* q, float r, std::int32_t* lo, std::int32_t* hi) const
{
    double cells = 1;
    for (int a = 0; a < 3; a++)
    {
        const double l = std::floor((double(q[a]) - double(r)) * inv_ - kCellMargin);
        const double h = std::floor((double(q[a]) + double(r)) * inv_ + kCellMargin);
        cells *= h - l + 1;
        if (cells > double(table_.size() / 4) || l < -2147483647.0 || h > 2147483647.0)
            return false;
        lo[a] = static_cast<std::int32_t>(l);
        hi[a] = static_cast<std::int32_t>(h);
    }
    return true;
}

template <class Fn>
void VoxelHashMap::forEachInCells(const std::int32_t* lo, const std::int32_t* hi, Fn&& fn) const
{
    std::int32_t k[3];
    for (k[0] = lo[0]; k[0] <= hi[0]; k[0]++)
        for (k[1] = lo[1]; k[1] <= hi[1]; k[1]++)
            for (k[2] = lo[2]; k[2] <= hi[2]; k[2]++)
            {
                const std::size_t s = find(k);
                if (s != table_.size()) fn(table_[s]);
            }
}

template <class Region>
void VoxelHashMap::removeRegion(const Region& r, const Eigen::AlignedBox3d* bounds)
{
    if (live_ == 0) return;
    if (bounds)
    {
        // Few cells: look each up (erasing right away is safe, every lookup is by key).
        const Eigen::Vector3d c = bounds->center(), h = 0.5 * bounds->sizes();
        const float q[3] = {float(c.x()), float(c.y()), float(c.z())};
        std::int32_t lo[3], hi[3];
        // The cube of half-size max(h) + 1 cell around the centre contains the region.
        const float rr = float(h.maxCoeff() + params_.voxelSize);
        if (cellRange(q, rr, lo, hi))
        {
            std::int32_t k[3];
            for (k[0] = lo[0]; k[0] <= hi[0]; k[0]++)
                for (k[1] = lo[1]; k[1] <= hi[1]; k[1]++)
                    for (k[2] = lo[2]; k[2] <= hi[2]; k[2]++)
                    {
                        const std::size_t s = find(k);
                        if (s != table_.size() && filterVoxel(s, r)) eraseSlot(s);
                    }
            return;
        }
    }
    // Full scan; empty voxels are erased afterwards (erasing shifts entries).
    scratch_.clear();
    for (std::size_t s = 0; s < table_.size(); s++)
        if (table_[s].used && filterVoxel(s, r)) scratch_.push_back(table_[s]);
    for (const Slot& e : scratch_) eraseSlot(find(e.k));
    recomputeBounds();
}

void VoxelHashMap::recomputeBounds()
{
    bool first = true;
    for (const Slot& s : table_)
    {
        if (!s.used) continue;
        for (int a = 0; a < 3; a++)
        {
            bbLo_[a] = first ? s.k[a] : std::min(bbLo_[a], s.k[a]);
            bbHi_[a] = first ? s.k[a] : std::max(bbHi_[a], s.k[a]);
        }
        first = false;
    }
}

void VoxelHashMap::removeBox(const Eigen::AlignedBox3d& box)
{
    if (box.isEmpty()) return;
    removeRegion(detail::BoxRegion{box}, &box);
}

void VoxelHashMap::removeRadius(const Eigen::Vector3d& center, double radius)
{
    if (!(radius >= 0)) return;
    const Eigen::Vector3d h = Eigen::Vector3d::Constant(radius);
    const Eigen::AlignedBox3d bounds(center - h, center + h);
    removeRegion(detail::BallRegion{center, radius * radius}, &bounds);
}

void VoxelHashMap::updateRobotPosition(const Eigen::Vector3d& p)
{
    if (window_.update(p))
        removeRegion(detail::OutsideRegion{detail::BoxRegion{window_.box()}}, nullptr);
}

bool VoxelHashMap::nearest(const float* q, float maxDist2, std::uint32_t& idx, float& dist2) const
{
    if (live_ == 0 || !(maxDist2 >= 0)) return false;
    bool found = false;
    float best = maxDist2;
    auto visit = [&](const Slot& s)
    {
        for (std::uint32_t j = s.head; j != kNil; j = pool_[j].next)
        {
            const float d2 = squaredDistance(q, pool_[j].p[0], pool_[j].p[1], pool_[j].p[2]);
            if (d2 < best || (!found && d2 <= best))
            {
                best = d2;
                idx = j;
                found = true;
            }
        }
    };
    std::int32_t lo[3], hi[3];
    if (cellRange(q, std::sqrt(maxDist2), lo, hi))
        forEachInCells(lo, hi, visit);
    else
        for (const Slot& s : table_)
            if (s.used) visit(s);
    if (found) dist2 = best;
    return found;
}

std::size_t VoxelHashMap::radiusSearch(const Eigen::Vector3f& query, float radius,
                                       std::vector<MapNeighbor>& out) const
{
    out.clear();
    if (live_ == 0 || !(radius > 0)) return 0;
    const float* q = query.data();
    const float r2 = radius * radius;
    auto visit = [&](const Slot& s)
    {
        for (std::uint32_t j = s.head; j != kNil; j = pool_[j].next)
        {
            const PointRec& pr = pool_[j];
            const float d2 = squaredDistance(q, pr.p[0], pr.p[1], pr.p[2]);
            if (!(d2 < r2)) continue;
            MapNeighbor m;
            m.point = Eigen::Vector3f(pr.p[0], pr.p[1], pr.p[2]);
            m.normal = Eigen::Vector3f(pr.n[0], pr.n[1], pr.n[2]);
            m.dist2 = d2;
            out.push_back(m);
        }
    };
    std::int32_t lo[3], hi[3];
    if (cellRange(q, radius, lo, hi))
        forEachInCells(lo, hi, visit);
    else
        for (const Slot& s : table_)
            if (s.used) visit(s);
    std::sort(out.begin(), out.end(),
              [](const MapNeighbor& a, const MapNeighbor& b) { return a.dist2 < b.dist2; });
    return out.size();
}

std::size_t VoxelHashMap::knn(const Eigen::Vector3f& query, std::size_t k,
                              std::vector<MapNeighbor>& out) const
{
    out.clear();
    if (k == 0 || live_ == 0) return 0;
    const float* q = query.data();
    thread_local std::vector<std::pair<float, std::uint32_t>> heap;
    heap.clear();
    auto visit = [&](const Slot& s)
    {
        for (std::uint32_t j = s.head; j != kNil; j = pool_[j].next)
        {
            const float d2 = squaredDistance(q, pool_[j].p[0], pool_[j].p[1], pool_[j].p[2]);
            if (heap.size() < k)
            {
                heap.push_back({d2, j});
                std::push_heap(heap.begin(), heap.end());
            }
            else if (d2 < heap.front().first)
            {
                std::pop_heap(heap.begin(), heap.end());
                heap.back() = {d2, j};
                std::push_heap(heap.begin(), heap.end());
            }
        }
    };
    std::int32_t kq[3];
    cellOf(q, kq);
    // Shells are clipped to the bounding box of the occupied cells: shells below s0 are empty, and
    // after sMax every voxel has been visited.
    std::int64_t lo[3], hi[3], s0 = 0, sMax = 0;
    for (int a = 0; a < 3; a++)
    {
        lo[a] = std::int64_t(bbLo_[a]) - kq[a];
        hi[a] = std::int64_t(bbHi_[a]) - kq[a];
        s0 = std::max({s0, lo[a], -hi[a]});
        sMax = std::max({sMax, -lo[a], hi[a]});
    }
    const double v = params_.voxelSize;
    for (std::int64_t s = s0; s <= sMax; s++)
    {
        // Clipped ranges of the block of radius s; the shell is that block minus radius s - 1.
        std::int64_t l[3], h[3];
        double outer = 1, inner = 1;
        for (int a = 0; a < 3; a++)
        {
            l[a] = std::max(-s, lo[a]);
            h[a] = std::min(s, hi[a]);
            outer *= double(std::max<std::int64_t>(0, h[a] - l[a] + 1));
            inner *= s == 0 ? 0.0
                            : double(std::max<std::int64_t>(
                                  0, std::min(s - 1, hi[a]) - std::max(1 - s, lo[a]) + 1));
        }
        if (outer - inner > double(table_.size() / 4))
        {
            // The shell costs more lookups than a scan of the whole table: scan it.
            heap.clear();
            for (const Slot& sl : table_)
                if (sl.used) visit(sl);
            break;
        }
        auto lookup = [&](std::int64_t dx, std::int64_t dy, std::int64_t dz)
        {
            const std::int32_t c[3] = {std::int32_t(kq[0] + dx), std::int32_t(kq[1] + dy),
                                       std::int32_t(kq[2] + dz)};
            const std::size_t f = find(c);
            if (f != table_.size()) visit(table_[f]);
        };
        for (std::int64_t dx = l[0]; dx <= h[0]; dx++)
            for (std::int64_t dy = l[1]; dy <= h[1]; dy++)
            {
                if (dx == -s || dx == s || dy == -s || dy == s)
                    for (std::int64_t dz = l[2]; dz <= h[2]; dz++) lookup(dx, dy, dz);
                else
                {
                    // Interior column: only its two ends belong to the shell.
                    if (-s >= l[2] && -s <= h[2]) lookup(dx, dy, -s);
                    if (s != 0 && s >= l[2] && s <= h[2]) lookup(dx, dy, s);
                }
            }
        if (heap.size() < k) continue;
        // Clearance: distance from q to the faces of the block of radius s (every unvisited
        // point lies outside it).
        double clear = std::numeric_limits<double>::infinity();
        for (int a = 0; a < 3; a++)
        {
            const double bl = double(kq[a] - s) * v, bh = double(kq[a] + s + 1) * v;
            clear = std::min({clear, double(q[a]) - bl, bh - double(q[a])});
        }
        clear -= kCellMargin * v;
        if (clear > 0 && double(heap.front().first) * (1 + 1e-6) <= clear * clear) break;
    }
    std::sort_heap(heap.begin(), heap.end());
    out.resize(heap.size());
    for (std::size_t j = 0; j < heap.size(); j++)
    {
        const PointRec& pr = pool_[heap[j].second];
        out[j].point = Eigen::Vector3f(pr.p[0], pr.p[1], pr.p[2]);
        out[j].normal = Eigen::Vector3f(pr.n[0], pr.n[1], pr.n[2]);
        out[j].dist2 = heap[j].first;
    }
    return out.size();
}

std::shared_ptr<const RegistrationTarget> VoxelHashMap::target()
{
    // Non-owning: the view lives as long as the map.
    return std::shared_ptr<const RegistrationTarget>(std::shared_ptr<const void>(), view_.get());
}

void VoxelHashMap::exportPoints(PointCloud& out)
{
    out.clear();
    out.reserve(live_);
    for (auto* v : {&out.nx, &out.ny, &out.nz}) v->reserve(live_);
    for (const Slot& s : table_)
    {
        if (!s.used) continue;
        for (std::uint32_t j = s.head; j != kNil; j = pool_[j].next)
        {
            const PointRec& pr = pool_[j];
            out.push_back(pr.p[0], pr.p[1], pr.p[2]);
            out.nx.push_back(pr.n[0]);
            out.ny.push_back(pr.n[1]);
            out.nz.push_back(pr.n[2]);
            if (anyTilt_) out.tilt.push_back(pr.tilt);
        }
    }
}

MapMemory VoxelHashMap::memory() const
{
    MapMemory m;
    m.points = pool_.capacity() * 7 * sizeof(float);
    m.index = pool_.capacity() * sizeof(std::uint32_t) + table_.capacity() * sizeof(Slot);
    m.buffers = scratch_.capacity() * sizeof(Slot) + sizeof(View);
    return m;
}

}  // namespace locus
