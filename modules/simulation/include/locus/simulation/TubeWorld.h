#pragma once
// Tunnels and caves: a tube around a polyline axis, cut into mitred straight cells.
#include <locus/simulation/World.h>
#include <locus/simulation/WorldParams.h>

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace locus::simulation
{
/// Cross-section of the tunnel: a circle cut by a flat floor.
struct TunnelShape
{
    double radius = 2.6;            ///< m
    double centreAboveFloor = 1.6;  ///< circle centre height over the floor (m)
    double cellLength = 4.0;        ///< length of the straight cells approximating bends (m)
};

/// The centre-line is sampled every cellLength into knots; cell k is the straight segment between
/// knots k and k+1, bounded by the mitre planes (bisectors) at both knots, with a frame
/// (T along the segment, B to the left, N up) propagated from cell to cell by the minimal
/// rotation between segments. Reflection in a mitre plane maps one cell's frame onto the next,
/// so a section defined in cell coordinates joins continuously across cells.
///  - Tunnel: in each cell the surface is a circular cylinder (axis centreAboveFloor above the
///    floor) and a floor plane: rays are intersected in closed form (exact).
///  - Cave: the surface is r = R(s, phi) in polar coordinates around an axis 1 m above the path,
///    R tabulated per knot over 128 directions (a noisy radius, cut by a bumpy floor) and
///    interpolated bilinearly in (s, pseudo-angle); rays march the residual r - R from cell to
///    cell and refine its first sign change (Illinois) to ~1e-6 m.
/// The two ends of the tube are closed by flat caps. Tunnel walls may carry solid oriented boxes
/// (cabinets, niches' frames): a few features that make the degenerate tunnel observable.
class TubeWorld final : public World
{
   public:
    struct Feature
    {
        Eigen::Vector3d centre = Eigen::Vector3d::Zero();
        Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  ///< columns: box axes (world)
        Eigen::Vector3d halfSize = Eigen::Vector3d::Constant(0.1);
        float reflectivity = 0.8f;
    };

    static std::unique_ptr<TubeWorld> tunnel(const WorldParams& params,
                                             const TunnelShape& shape = {});
    static std::unique_ptr<TubeWorld> cave(const WorldParams& params);

    std::string kind() const override { return analytic_ ? "tunnel" : "cave"; }
    using World::castRay;
    RayStart locate(const Eigen::Vector3d& p, double sHint) const override;
    bool castRay(const RayStart& from, const Eigen::Vector3d& dir, double maxRange,
                 RayHit& hit) const override;

    std::size_t cellCount() const { return cells_.size(); }
    const std::vector<Feature>& features() const { return features_; }
    /// Tunnel: the exact cross-section (meaningless for a cave).
    const TunnelShape& shape() const { return shape_; }

   private:
    struct Cell
    {
        Eigen::Vector3d c0, c1;        ///< knots (axis of the path polyline)
        Eigen::Vector3d T, B, N;       ///< frame
        Eigen::Vector3d mStart, mEnd;  ///< mitre plane normals, pointing along +T
        double s0 = 0, len = 0;
        std::uint32_t featBegin = 0, featEnd = 0;
    };
    /// Section geometry of one cell along a ray, in the cell's coordinates.
    struct LocalRay;

    TubeWorld(CentreLine line, double robotEnd, double pathHeight, bool analytic);
    void buildCells(double cellLength);
    void assignFeatures();
    bool tunnelSectionHit(const Cell& c, const LocalRay& r, double t0, double t1, double& tHit,
                          Eigen::Vector3d& normal, float& refl) const;
    double caveResidual(std::size_t k, double y, double z, double lambda) const;
    /// Gradient of caveResidual across the section (d/dy, d/dz; lambda held).
    Eigen::Vector2d caveGradient(std::size_t k, double y, double z, double lambda) const;
    /// Residual at p, moving k to the cell that contains it (positive past the caps).
    double caveResidualAt(const Eigen::Vector3d& p, std::size_t& k) const;
    bool castCave(const RayStart& from, const Eigen::Vector3d& dir, double maxRange,
                  RayHit& hit) const;
    bool insideTunnelSection(const Cell& c, const Eigen::Vector3d& p) const;
    static bool rayFeature(const Feature& f, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                           double& t, Eigen::Vector3d& n);

    bool analytic_ = true;
    TunnelShape shape_;
    double axisHeight_ = 0;  ///< circle centre / polar origin above the path (along N)
    std::vector<Cell> cells_;
    std::vector<Feature> features_;
    std::vector<std::uint32_t> cellFeatures_;  ///< per cell [featBegin, featEnd)
    // Cave table: (cells + 1) rows of kBins + 1 radii (the last column repeats the first).
    static constexpr int kBins = 128;
    std::vector<float> table_;
};

}  // namespace locus::simulation
