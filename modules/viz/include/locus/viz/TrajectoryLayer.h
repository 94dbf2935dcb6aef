#pragma once
#include <locus/common/Trajectory.h>
#include <mrpt/img/TColor.h>

#include <optional>
#include <string>

namespace locus
{
/// A trajectory drawn over a map or in a plot.
struct TrajectoryLayer
{
    std::string label;
    Trajectory poses;
    /// Default: the palette colour of the layer's position in the list.
    std::optional<mrpt::img::TColor> color;
};

}  // namespace locus
