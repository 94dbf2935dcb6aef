#include <locus/common/EnumNames.h>
#include <locus/common/Error.h>
#include <locus/simulation/TubeWorld.h>
#include <locus/simulation/UrbanWorld.h>
#include <locus/simulation/WorldParams.h>

#include <cmath>

namespace locus::simulation
{
namespace
{
constexpr auto kWorldKindNames = makeEnumNames<WorldKind>(
    "world",
    {{WorldKind::Tunnel, "tunnel"}, {WorldKind::Cave, "cave"}, {WorldKind::Urban, "urban"}});
}  // namespace

WorldKind parseWorldKind(const std::string& name)
{
    return kWorldKindNames.parse(name);
}

std::string toString(WorldKind kind)
{
    return kWorldKindNames.name(kind);
}

bool WorldParams::inFeaturelessStretch(double s) const
{
    if (featurelessLength <= 0) return false;
    const double u = s - padding - featureLength;  // 0 at the start of the first stretch
    if (u < 0) return false;
    return std::fmod(u, featureLength + featurelessLength) < featurelessLength;
}

namespace detail
{
void validate(const WorldParams& p)
{
    if (!(p.length > 0) || !std::isfinite(p.length) || p.length > 1e6)
        throw Error("world length " + std::to_string(p.length) + ": must be in (0, 1e6] m");
    if (!(p.pathHeight > 0.02 && p.pathHeight < 1.0))
        throw Error("world pathHeight " + std::to_string(p.pathHeight) +
                    ": the base_link height above the floor must be in (0.02, 1.0) m");
    if (!(p.padding >= 5 && p.padding <= 1000))
        throw Error("world padding " + std::to_string(p.padding) + ": must be in [5, 1000] m");
    if (!(p.featuresPer100m >= 0 && p.featuresPer100m <= 200))
        throw Error("world featuresPer100m " + std::to_string(p.featuresPer100m) +
                    ": must be in [0, 200]");
    if (!(p.featurelessLength >= 0 && p.featurelessLength <= 1e6))
        throw Error("world featurelessLength " + std::to_string(p.featurelessLength) +
                    ": must be in [0, 1e6] m");
    if (!(p.featureLength >= 1 && p.featureLength <= 1e6))
        throw Error("world featureLength " + std::to_string(p.featureLength) +
                    ": must be in [1, 1e6] m");
}
}  // namespace detail

std::unique_ptr<World> makeWorld(WorldKind kind, const WorldParams& params)
{
    switch (kind)
    {
        case WorldKind::Tunnel:
            return TubeWorld::tunnel(params);
        case WorldKind::Cave:
            return TubeWorld::cave(params);
        case WorldKind::Urban:
            return UrbanWorld::build(params);
    }
    throw Error("unknown world kind");
}

}  // namespace locus::simulation
