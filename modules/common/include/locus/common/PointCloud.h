#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace locus
{
/// A lidar scan (or map chunk) in structure-of-arrays layout: coordinates in metres, optional unit
/// normals, the normals' tilt variance, intensity and per-point time (seconds relative to the scan
/// timestamp). Optional channels are either empty or have exactly size() elements.
struct PointCloud
{
    std::vector<float> x, y, z;
    std::vector<float> nx, ny, nz;
    /// Variance [rad^2] of the angle between each estimated normal and the true one, from the
    /// noise of its own neighbourhood (NormalEstimatorParams::tilt_variance); travels with the
    /// normal into the maps. Empty: the normals are taken as exact.
    std::vector<float> tilt;
    /// Radius [m] of the neighbourhood each normal was fitted to (distance to its farthest
    /// neighbour; NormalEstimatorParams::support_radius), +inf for a normal that is not a fit;
    /// travels with the normal into the maps. Empty: unknown.
    std::vector<float> support;
    std::vector<float> intensity;
    std::vector<float> time;

    std::size_t size() const { return x.size(); }
    bool empty() const { return x.empty(); }
    bool hasNormals() const { return !nx.empty() && nx.size() == x.size(); }
    bool hasTilt() const { return !tilt.empty() && tilt.size() == x.size(); }
    bool hasSupport() const { return !support.empty() && support.size() == x.size(); }
    bool hasIntensity() const { return !intensity.empty() && intensity.size() == x.size(); }
    bool hasTime() const { return !time.empty() && time.size() == x.size(); }

    /// Clears all channels but keeps their capacity (buffers are reused across scans).
    void clear();
    void reserve(std::size_t n);
    /// Resizes the coordinate channels (and every optional channel that is in use).
    void resize(std::size_t n);
    void push_back(float px, float py, float pz)
    {
        x.push_back(px);
        y.push_back(py);
        z.push_back(pz);
    }

    Eigen::Vector3f point(std::size_t i) const { return {x[i], y[i], z[i]}; }
    Eigen::Vector3f normal(std::size_t i) const { return {nx[i], ny[i], nz[i]}; }
    Eigen::Vector3d pointd(std::size_t i) const { return {x[i], y[i], z[i]}; }
    Eigen::Vector3d normald(std::size_t i) const { return {nx[i], ny[i], nz[i]}; }

    /// Sanity check of the channel sizes (throws locus::Error naming the bad channel).
    void checkConsistent() const;
};

/// out = R * in + t for points, R * n for normals (normals travel with their points; LOCUS 2.0
/// never recomputes them, and the original's bug of not rotating them with the prior is avoided
/// here).
void transformCloud(const PointCloud& in, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                    PointCloud& out);

}  // namespace locus
