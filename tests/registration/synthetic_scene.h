#pragma once
// A synthetic room with pillars, sampled with exact normals: the test bed of exact-answer
// registration.
#include <locus/common/PointCloud.h>

#include <Eigen/Geometry>
#include <random>

namespace locus::test
{
/// Points on the 6 faces of an axis-aligned box [lo, hi], normals pointing inwards (outwards when
/// `inward` is false, for obstacles).
inline void sampleBox(PointCloud& c, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi,
                      int perFace, bool inward, std::mt19937& rng)
{
    std::uniform_real_distribution<float> U(0, 1);
    for (int axis = 0; axis < 3; axis++)
        for (int side = 0; side < 2; side++)
            for (int k = 0; k < perFace; k++)
            {
                Eigen::Vector3f p;
                for (int d = 0; d < 3; d++) p[d] = lo[d] + U(rng) * (hi[d] - lo[d]);
                p[axis] = side ? hi[axis] : lo[axis];
                Eigen::Vector3f n = Eigen::Vector3f::Zero();
                n[axis] = (side ? -1.f : 1.f) * (inward ? 1.f : -1.f);
                c.push_back(p.x(), p.y(), p.z());
                c.nx.push_back(n.x());
                c.ny.push_back(n.y());
                c.nz.push_back(n.z());
            }
}

/// Room 20 x 14 x 5 m with three pillars and a tilted ramp-like block: constrains all 6 DoF.
inline PointCloud syntheticRoom(unsigned seed = 1, int density = 600)
{
    std::mt19937 rng(seed);
    PointCloud c;
    sampleBox(c, {-10, -7, -1.5f}, {10, 7, 3.5f}, density * 2, true, rng);
    sampleBox(c, {2, 1, -1.5f}, {3, 2.5f, 3.5f}, density / 3, false, rng);
    sampleBox(c, {-4, -3, -1.5f}, {-3.2f, -1, 3.5f}, density / 3, false, rng);
    sampleBox(c, {5, -5, -1.5f}, {7, -4, 0.5f}, density / 3, false, rng);
    return c;
}
}  // namespace locus::test
