#pragma once
// Shared helpers of the map tests: clouds whose normals are a known function of the point (so any
// point/normal mix-up is detected), a tiny KITTI .bin reader, brute-force searches and a reference
// model of the sliding-window semantics.
#include <gtest/gtest.h>
#include <locus/maps/MapInspection.h>
#include <locus/maps/SlidingWindow.h>

#include <algorithm>
#include <cstdio>
#include <random>
#include <string>
#include <tuple>
#include <vector>

namespace locus::test
{
/// The stored "normal" of a test point: an exact float function of its coordinates.
inline Eigen::Vector3f normalOf(float x, float y, float z)
{
    return {0.5f * x + 1.0f, 0.25f * y - 2.0f, 0.125f * z + 3.0f};
}

inline void addPoint(PointCloud& c, float x, float y, float z)
{
    c.push_back(x, y, z);
    const Eigen::Vector3f n = normalOf(x, y, z);
    c.nx.push_back(n.x());
    c.ny.push_back(n.y());
    c.nz.push_back(n.z());
}

/// n uniform points in centre +- half (with normals).
inline PointCloud randomCloud(std::size_t n, std::mt19937& rng, const Eigen::Vector3f& centre,
                              float half)
{
    std::uniform_real_distribution<float> u(-half, half);
    PointCloud c;
    for (std::size_t i = 0; i < n; i++)
        addPoint(c, centre.x() + u(rng), centre.y() + u(rng), centre.z() + u(rng));
    return c;
}

/// KITTI .bin (float32 x y z intensity); returns an empty cloud if the file cannot be read.
inline PointCloud readKittiBinWithNormals(const std::string& path)
{
    PointCloud c;
    FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return c;
    float r[4];
    while (std::fread(r, sizeof(float), 4, f) == 4) addPoint(c, r[0], r[1], r[2]);
    std::fclose(f);
    return c;
}

using P3 = std::tuple<float, float, float>;

/// The set of points a map must hold: same window, insertion and removal semantics as the maps
/// (without downsampling).
class ReferenceMap
{
   public:
    ReferenceMap(double half, double recenter) : window_(half, recenter) {}
    void insert(const PointCloud& c)
    {
        window_.ensureCentered();
        for (std::size_t i = 0; i < c.size(); i++)
            if (window_.contains(c.x[i], c.y[i], c.z[i])) pts_.push_back({c.x[i], c.y[i], c.z[i]});
    }
    void update(const Eigen::Vector3d& p)
    {
        if (!window_.update(p)) return;
        const auto box = window_.box();
        erase([&](const P3& q)
              { return !pointInBox(std::get<0>(q), std::get<1>(q), std::get<2>(q), box); });
    }
    void removeBox(const Eigen::AlignedBox3d& b)
    {
        erase([&](const P3& q)
              { return pointInBox(std::get<0>(q), std::get<1>(q), std::get<2>(q), b); });
    }
    void removeRadius(const Eigen::Vector3d& c, double r)
    {
        erase([&](const P3& q)
              { return pointInBall(std::get<0>(q), std::get<1>(q), std::get<2>(q), c, r * r); });
    }
    std::vector<P3> sorted() const
    {
        auto s = pts_;
        std::sort(s.begin(), s.end());
        return s;
    }
    const std::vector<P3>& points() const { return pts_; }
    const SlidingWindow& window() const { return window_; }

   private:
    template <class F>
    void erase(F&& f)
    {
        pts_.erase(std::remove_if(pts_.begin(), pts_.end(), f), pts_.end());
    }
    SlidingWindow window_;
    std::vector<P3> pts_;
};

inline std::vector<P3> sortedPoints(const PointCloud& c)
{
    std::vector<P3> s;
    for (std::size_t i = 0; i < c.size(); i++) s.push_back({c.x[i], c.y[i], c.z[i]});
    std::sort(s.begin(), s.end());
    return s;
}

inline float dist2(const Eigen::Vector3f& q, const P3& p)
{
    return squaredDistance(q.data(), std::get<0>(p), std::get<1>(p), std::get<2>(p));
}

/// Brute-force k smallest squared distances (sorted).
inline std::vector<float> bruteKnn(const std::vector<P3>& pts, const Eigen::Vector3f& q,
                                   std::size_t k)
{
    std::vector<float> d;
    d.reserve(pts.size());
    for (const auto& p : pts) d.push_back(dist2(q, p));
    k = std::min(k, d.size());
    std::partial_sort(d.begin(), d.begin() + k, d.end());
    d.resize(k);
    return d;
}

/// Brute-force points at squared distance < r^2 (sorted by coordinates).
inline std::vector<P3> bruteRadius(const std::vector<P3>& pts, const Eigen::Vector3f& q, float r)
{
    std::vector<P3> out;
    for (const auto& p : pts)
        if (dist2(q, p) < r * r) out.push_back(p);
    std::sort(out.begin(), out.end());
    return out;
}

/// Checks one search result: sorted, true distances, normals carried, points in the map.
inline void expectWellFormed(const std::vector<MapNeighbor>& res, const Eigen::Vector3f& q,
                             const std::vector<P3>& sortedMap, const std::string& what)
{
    for (std::size_t j = 0; j < res.size(); j++)
    {
        const auto& m = res[j];
        const P3 p{m.point.x(), m.point.y(), m.point.z()};
        ASSERT_EQ(m.dist2, dist2(q, p)) << what << " result " << j;
        ASSERT_EQ(m.normal, normalOf(m.point.x(), m.point.y(), m.point.z())) << what;
        ASSERT_TRUE(std::binary_search(sortedMap.begin(), sortedMap.end(), p))
            << what << ": returned a point that is not in the map";
        if (j > 0)
        {
            ASSERT_LE(res[j - 1].dist2, m.dist2) << what << ": not sorted";
        }
    }
}

/// k-NN, radius and registration-target answers of `map` (an InspectableMap or a concrete map
/// class) against brute force over `sortedMap` (one distance pass per query; the answers are
/// derived from it).
template <class Map>
void expectExactSearches(Map& map, const std::vector<P3>& sortedMap,
                         const std::vector<Eigen::Vector3f>& queries)
{
    std::vector<MapNeighbor> res;
    std::vector<float> d, smallest;
    const std::shared_ptr<const RegistrationTarget> target = map.target();
    ASSERT_EQ(target->size(), sortedMap.size());
    const std::size_t kMax = 25;
    for (const auto& q : queries)
    {
        d.clear();
        for (const auto& p : sortedMap) d.push_back(dist2(q, p));
        smallest = d;
        const std::size_t kk = std::min(kMax, smallest.size());
        std::nth_element(smallest.begin(), smallest.begin() + (kk ? kk - 1 : 0), smallest.end());
        smallest.resize(kk);
        std::sort(smallest.begin(), smallest.end());
        for (std::size_t k : {1u, 7u, 25u})
        {
            map.knn(q, k, res);
            ASSERT_EQ(res.size(), std::min(k, sortedMap.size())) << "knn k=" << k;
            expectWellFormed(res, q, sortedMap, "knn");
            for (std::size_t j = 0; j < res.size(); j++)
                ASSERT_EQ(res[j].dist2, smallest[j]) << "knn k=" << k << " rank " << j;
        }
        for (float r : {0.6f, 2.2f})
        {
            map.radiusSearch(q, r, res);
            std::vector<P3> expect;  // sortedMap order: sorted by coordinates
            for (std::size_t i = 0; i < d.size(); i++)
                if (d[i] < r * r) expect.push_back(sortedMap[i]);
            expectWellFormed(res, q, sortedMap, "radius");
            std::vector<P3> got;
            for (const auto& m : res) got.push_back({m.point.x(), m.point.y(), m.point.z()});
            std::sort(got.begin(), got.end());
            ASSERT_EQ(got, expect) << "radius " << r;
        }
        // Registration target: nearest within 1 m, point and normal by index.
        const float maxD2 = 1.0f;
        std::uint32_t idx = 0;
        float d2 = -1;
        const bool expectFound = !smallest.empty() && smallest[0] <= maxD2;
        ASSERT_EQ(target->nearest(q.data(), maxD2, idx, d2), expectFound);
        if (expectFound)
        {
            ASSERT_EQ(d2, smallest[0]);
            const Eigen::Vector3f p = target->point(idx).cast<float>();
            ASSERT_EQ(dist2(q, {p.x(), p.y(), p.z()}), d2);
            ASSERT_EQ(target->normal(idx).cast<float>(), normalOf(p.x(), p.y(), p.z()));
        }
    }
}

inline std::vector<Eigen::Vector3f> randomQueries(std::size_t n, std::mt19937& rng,
                                                  const Eigen::Vector3f& c, float half)
{
    std::uniform_real_distribution<float> u(-half, half);
    std::vector<Eigen::Vector3f> q;
    for (std::size_t i = 0; i < n; i++) q.push_back(c + Eigen::Vector3f(u(rng), u(rng), u(rng)));
    return q;
}

/// Test-name suffix of a parameterised test over map types.
inline std::string mapTypeName(const ::testing::TestParamInfo<std::string>& p)
{
    return p.param;
}

inline LocalMapParams exactParams(const std::string& type)
{
    LocalMapParams p;
    p.type = type;
    p.windowHalfSize = 1e4;
    p.recenterDistance = 1e4;
    p.voxelLeaf = 0;  // keep every point: the map must equal the brute-force set
    p.voxelSize = 0.5;
    p.voxelMaxPoints = 65535;  // never full
    return p;
}

}  // namespace locus::test
