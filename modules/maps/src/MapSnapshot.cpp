#include <locus/common/KdTree.h>
#include <locus/maps/MapSnapshot.h>

#include <algorithm>
#include <limits>
#include <nanoflann.hpp>

namespace locus
{
struct MapSnapshot::Index
    : nanoflann::KDTreeSingleIndexAdaptor<
          nanoflann::L2_Simple_Adaptor<float, MapSnapshot::Adaptor, float, std::uint32_t>,
          MapSnapshot::Adaptor, 3, std::uint32_t>
{
    using Base = nanoflann::KDTreeSingleIndexAdaptor<
        nanoflann::L2_Simple_Adaptor<float, MapSnapshot::Adaptor, float, std::uint32_t>,
        MapSnapshot::Adaptor, 3, std::uint32_t>;
    using Base::Base;
};

namespace
{
/// nanoflann result set that appends every point at squared distance < r2 to a MapNeighbor
/// vector (no intermediate (index, distance) buffer).
class RadiusCollector
{
   public:
    RadiusCollector(float r2, const PointCloud& c, std::vector<MapNeighbor>& out)
        : r2_(r2), c_(c), out_(out)
    {
    }
    std::size_t size() const { return out_.size(); }
    bool full() const { return true; }
    float worstDist() const { return r2_; }
    bool addPoint(float d2, std::uint32_t i)
    {
        if (d2 < r2_)
        {
            MapNeighbor m;
            m.point = c_.point(i);
            m.normal = c_.normal(i);
            m.dist2 = d2;
            out_.push_back(m);
        }
        return true;
    }

   private:
    float r2_;
    const PointCloud& c_;
    std::vector<MapNeighbor>& out_;
};
}  // namespace

MapSnapshot::MapSnapshot(PointCloud&& cloud, std::size_t leafMaxSize, const Finish& finish)
    : cloud_(std::move(cloud))
{
    adaptor_.cloud = &cloud_;
    // The constructor builds the tree.
    index_ = std::make_unique<Index>(
        3, adaptor_,
        nanoflann::KDTreeSingleIndexAdaptorParams(std::max<std::size_t>(1, leafMaxSize)));
    // nanoflann's own count: node pool (used + wasted block space) plus its index array.
    indexBytes_ = index_->usedMemory(*index_) + sizeof(Index);
    if (finish) finish(cloud_, *this);
}

std::size_t MapSnapshot::knn(const float* q, std::size_t k, std::uint32_t* idx, float* d2) const
{
    // unbounded: nanoflann's KNNResultSet answer, ties included (BoundedKnnResultSet)
    return knn(q, k, std::numeric_limits<float>::infinity(), idx, d2);
}

std::size_t MapSnapshot::knn(const float* q, std::size_t k, float bound2, std::uint32_t* idx,
                             float* d2) const
{
    if (cloud_.empty() || k == 0) return 0;
    BoundedKnnResultSet rs(k, idx, d2, bound2);
    index_->findNeighbors(rs, q, nanoflann::SearchParams());
    return rs.size();
}

MapSnapshot::~MapSnapshot() = default;

bool MapSnapshot::nearest(const float* q, float maxDist2, std::uint32_t& idx, float& dist2) const
{
    if (cloud_.empty()) return false;
    NearestWithinResultSet rs(maxDist2);
    index_->findNeighbors(rs, q, nanoflann::SearchParams());
    if (!rs.found()) return false;
    idx = rs.index();
    dist2 = rs.dist2();
    return true;
}

std::size_t MapSnapshot::knn(const float* q, std::size_t k, std::vector<MapNeighbor>& out) const
{
    out.clear();
    if (cloud_.empty() || k == 0) return 0;
    // Per-thread scratch: queries stay allocation-free after the first call with this k.
    thread_local std::vector<std::uint32_t> idx;
    thread_local std::vector<float> d2;
    idx.resize(k);
    d2.resize(k);
    const std::size_t n = knn(q, k, idx.data(), d2.data());
    out.resize(n);
    for (std::size_t j = 0; j < n; j++)
    {
        out[j].point = cloud_.point(idx[j]);
        out[j].normal = cloud_.normal(idx[j]);
        out[j].dist2 = d2[j];
    }
    return n;
}

std::size_t MapSnapshot::radius(const float* q, float r, std::vector<MapNeighbor>& out) const
{
    out.clear();
    if (cloud_.empty() || !(r > 0)) return 0;
    RadiusCollector rc(r * r, cloud_, out);
    index_->findNeighbors(rc, q, nanoflann::SearchParams());
    std::sort(out.begin(), out.end(),
              [](const MapNeighbor& a, const MapNeighbor& b) { return a.dist2 < b.dist2; });
    return out.size();
}

MapMemory MapSnapshot::memory() const
{
    MapMemory m;
    for (const auto* v : {&cloud_.x, &cloud_.y, &cloud_.z, &cloud_.nx, &cloud_.ny, &cloud_.nz,
                          &cloud_.tilt, &cloud_.support, &cloud_.intensity, &cloud_.time})
        m.points += v->capacity() * sizeof(float);
    m.index = indexBytes_;
    return m;
}

}  // namespace locus
