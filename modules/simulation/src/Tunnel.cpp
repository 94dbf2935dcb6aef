// The tunnel world: the paper's degenerate case, a long self-similar tube of constant section.
#include <locus/common/Error.h>
#include <locus/simulation/Random.h>
#include <locus/simulation/TubeWorld.h>

#include <Eigen/Geometry>
#include <cmath>

namespace locus::simulation
{
namespace detail
{
void validate(const WorldParams& p);
}

std::unique_ptr<TubeWorld> TubeWorld::tunnel(const WorldParams& params, const TunnelShape& shape)
{
    detail::validate(params);
    if (!(shape.radius > 1.0 && shape.radius < 50))
        throw Error("tunnel radius " + std::to_string(shape.radius) + ": must be in (1, 50) m");
    if (!(shape.centreAboveFloor > params.pathHeight + 0.5 &&
          shape.centreAboveFloor < shape.radius))
        throw Error("tunnel centreAboveFloor " + std::to_string(shape.centreAboveFloor) +
                    ": must be above the robot (pathHeight + 0.5 m) and below the radius");
    if (!(shape.cellLength >= 0.5 && shape.cellLength <= 50))
        throw Error("tunnel cellLength " + std::to_string(shape.cellLength) +
                    ": must be in [0.5, 50] m");

    const double total = params.length + 2 * params.padding;
    const double origin = params.padding;
    Rng rng = Rng::stream(params.seed, "world/tunnel");
    // Gentle bends: heading changes of 5..25 deg spread over 40..100 m (curvature <= 1/45 m^-1),
    // separated by 20..60 m of straight tunnel.
    SmoothSteps heading(0.0);
    if (!params.straight)
    {
        double s = origin + 10;
        while (true)
        {
            s += rng.uniform(20, 60);
            const double w = rng.uniform(40, 100);
            const double delta = rng.sign() * rng.uniform(5, 25) * M_PI / 180;
            if (s + w > total) break;
            heading.addStep(s, w, delta);
            s += w;
        }
    }
    CentreLine line(heading, SmoothSteps(0.0), total, origin);
    std::unique_ptr<TubeWorld> w(
        new TubeWorld(std::move(line), origin + params.length, params.pathHeight, true));
    w->shape_ = shape;
    w->axisHeight_ = shape.centreAboveFloor - params.pathHeight;
    w->buildCells(shape.cellLength);

    // Wall features: boxes half sunk into the wall (cabinets, junction boxes, niche frames).
    if (params.featuresPer100m > 0)
    {
        Rng frng = Rng::stream(params.seed, "world/tunnel/features");
        const double meanGap = 100.0 / params.featuresPer100m;
        double s = 2.0;
        while (true)
        {
            s += -meanGap * std::log(1.0 - frng.uniform());
            if (s > total - 2.0) break;
            const std::size_t k = std::min(
                w->cells_.size() - 1, static_cast<std::size_t>(s / (total / w->cells_.size())));
            const Cell& c = w->cells_[k];
            const double u = s - c.s0;
            const Eigen::Vector3d axis = c.c0 + u * c.T + w->axisHeight_ * c.N;
            const double side = frng.sign();
            const double heightOverFloor = frng.uniform(0.1, 2.6);
            const double zRel = heightOverFloor - shape.centreAboveFloor;
            const double y = side * std::sqrt(shape.radius * shape.radius - zRel * zRel);
            const Eigen::Vector3d wall = axis + y * c.B + zRel * c.N;
            const Eigen::Vector3d inward = -(y * c.B + zRel * c.N).normalized();
            Feature f;
            f.axes.col(0) = c.T;
            f.axes.col(1) = inward;
            f.axes.col(2) = c.T.cross(inward);
            f.halfSize = {frng.uniform(0.15, 0.8), frng.uniform(0.1, 0.35),
                          frng.uniform(0.15, 0.6)};
            f.centre = wall;  // half of the box inside the rock: it protrudes halfSize.y()
            f.reflectivity = static_cast<float>(frng.uniform(0.6, 0.9));
            // Dropped only after every draw: the features outside the stretches are the same.
            if (params.inFeaturelessStretch(s)) continue;
            w->features_.push_back(f);
        }
    }
    w->assignFeatures();
    return w;
}

}  // namespace locus::simulation
