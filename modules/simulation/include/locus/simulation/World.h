#pragma once
// A procedural underground world: analytic / implicit geometry that can be ray-cast exactly.
#include <locus/simulation/CentreLine.h>

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <string>

namespace locus::simulation
{
/// The first surface point along a ray.
struct RayHit
{
    double range = 0;                                   ///< metres along the (unit) direction
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< surface normal facing the ray
    float reflectivity = 0.5f;                          ///< diffuse albedo in [0, 1]
};

/// A ray origin located in the world's free space (a cell index the ray walk starts from).
struct RayStart
{
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
    std::size_t cell = 0;
    bool inFreeSpace = false;
    double cached = 0;  ///< world-specific value at the point (cave: the surface residual)
};

/// The geometry is a chain of cells along a CentreLine (segments of a tube, boxes of a building);
/// a ray walks from cell to cell until it meets a surface, so a cast costs a few cells, not a
/// search over the whole world. The world frame is the robot's start pose (the centre-line
/// position at robotStart() is the origin, heading and pitch zero there).
class World
{
   public:
    virtual ~World() = default;
    World(const World&) = delete;
    World& operator=(const World&) = delete;

    /// "tunnel", "cave" or "urban".
    virtual std::string kind() const = 0;

    /// Locates p, searching near the centre-line arc length sHint. inFreeSpace is false when p is
    /// inside rock / walls / obstacles (or farther than a few cells from sHint).
    virtual RayStart locate(const Eigen::Vector3d& p, double sHint) const = 0;
    /// First hit of from.point + t * dir, t in (0, maxRange] (dir must be a unit vector).
    /// False when nothing is hit within maxRange or when the origin is not in free space.
    virtual bool castRay(const RayStart& from, const Eigen::Vector3d& dir, double maxRange,
                         RayHit& hit) const = 0;

    bool castRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double maxRange,
                 RayHit& hit, double sHint) const
    {
        return castRay(locate(origin, sHint), dir, maxRange, hit);
    }

    /// The path the robot's base_link follows (heightAboveFloor() above the floor).
    const CentreLine& centreLine() const { return line_; }
    /// Arc length where the robot starts (the world origin) and the last one it may reach.
    double robotStart() const { return line_.origin(); }
    double robotEnd() const { return robotEnd_; }
    double heightAboveFloor() const { return pathHeight_; }

   protected:
    World(CentreLine line, double robotEnd, double pathHeight)
        : line_(std::move(line)), robotEnd_(robotEnd), pathHeight_(pathHeight)
    {
    }

    CentreLine line_;
    double robotEnd_ = 0, pathHeight_ = 0;
};

}  // namespace locus::simulation
