#pragma once
// Parameters shared by the procedural worlds, and the world factory.
#include <cstdint>
#include <memory>
#include <string>

namespace locus::simulation
{
class World;

enum class WorldKind
{
    Tunnel,  ///< long, self-similar, straight or gently curving, constant cross-section
    Cave,    ///< irregular tube: radius and centre-line varying smoothly, large vertical changes
    Urban,   ///< rooms, corridors, corners and stairs
};

/// "tunnel" | "cave" | "urban"; anything else throws locus::Error naming the value.
WorldKind parseWorldKind(const std::string& name);
std::string toString(WorldKind kind);

struct WorldParams
{
    double length = 100;         ///< metres of centre-line the robot drives (> 0)
    std::uint64_t seed = 1;      ///< the whole world is a function of the seed
    double pathHeight = 0.15;    ///< height of the robot's base_link above the floor (m)
    double padding = 30;         ///< world before the start and after the end (m)
    double featuresPer100m = 4;  ///< tunnel wall boxes / urban wall cabinets per 100 m (0: none,
                                 ///< the tunnel is then perfectly self-similar)
    bool straight = false;       ///< tunnel only: no bends
    /// Tunnel only: featureless stretches of this many metres (0: none) that alternate with
    /// featureLength metres carrying wall features, from featureLength past the start: wall
    /// boxes falling in a stretch are dropped (the others stay exactly where they were).
    double featurelessLength = 0;
    double featureLength = 100;  ///< tunnel only: metres with features between the stretches

    /// Whether arc length s (world coordinates: 0 at the far end of the start padding) lies in
    /// a featureless stretch.
    bool inFeaturelessStretch(double s) const;
};

/// Builds a world; throws locus::Error on invalid parameters (naming the parameter).
std::unique_ptr<World> makeWorld(WorldKind kind, const WorldParams& params);

}  // namespace locus::simulation
