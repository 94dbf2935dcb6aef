#pragma once
// Urban underground: corridors, corners, rooms with pillars, and stairs between levels.
#include <locus/simulation/World.h>
#include <locus/simulation/WorldParams.h>

#include <Eigen/Geometry>
#include <vector>

namespace locus::simulation
{
/// A chain of axis-aligned boxes ("modules") that touch face to face: the opening between two
/// consecutive modules is the overlap of their touching faces (a doorway). The robot path runs
/// through the middle of each module; its heading changes by +-90 deg inside corners and turning
/// rooms (a smooth curve from the middle of the entry face to the middle of a side face), its
/// pitch inside stairwells (the tread edges follow the path). Headings stay within +-90 deg of
/// the start so that the building never folds onto itself; a candidate module that would touch
/// anything but its predecessor is replaced by another choice.
/// Everything is exact: rays walk from box to box (slab tests), pillars and wall cabinets are
/// solid boxes, a stair floor is a step function of the coordinate along the flight.
class UrbanWorld final : public World
{
   public:
    enum class ModuleKind
    {
        Corridor,
        Corner,
        Room,
        Stairs
    };
    struct Module
    {
        ModuleKind kind = ModuleKind::Corridor;
        Eigen::AlignedBox3d box;
        std::vector<Eigen::AlignedBox3d> obstacles;  ///< pillars, crates, wall cabinets
        double s0 = 0, s1 = 0;                       ///< centre-line arc lengths inside
        // Stairs: floor = floorBefore before the first riser, floorAfter[k] past riser k; the
        // risers sit at coordinate risers[k] along world axis `axis`, in travel direction dirSign.
        int axis = 0;
        double dirSign = 1;
        double floorBefore = 0;
        std::vector<double> risers, floorAfter;
    };

    static std::unique_ptr<UrbanWorld> build(const WorldParams& params);

    std::string kind() const override { return "urban"; }
    using World::castRay;
    RayStart locate(const Eigen::Vector3d& p, double sHint) const override;
    bool castRay(const RayStart& from, const Eigen::Vector3d& dir, double maxRange,
                 RayHit& hit) const override;

    const std::vector<Module>& modules() const { return modules_; }
    /// Floor height under p in module m (the stair step function, or the box bottom).
    double floorAt(std::size_t m, const Eigen::Vector3d& p) const;

   private:
    UrbanWorld(CentreLine line, double robotEnd, double pathHeight, std::vector<Module> modules);
    bool stairHit(const Module& m, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t0,
                  double t1, double& tHit, Eigen::Vector3d& normal) const;
    bool freeIn(std::size_t m, const Eigen::Vector3d& p) const;

    std::vector<Module> modules_;
};

}  // namespace locus::simulation
