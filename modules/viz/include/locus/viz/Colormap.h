#pragma once
// Colours of the visualisations: a perceptually ordered colour map for point heights/intensities
// and fixed palettes for trajectory layers.
#include <mrpt/img/TColor.h>

#include <cstddef>

namespace locus
{
/// Colour of `t` in [0, 1] (clamped) on a viridis-like map: dark violet -> blue -> teal -> green ->
/// yellow. Monotonic in lightness, so heights stay readable in grey-scale prints.
mrpt::img::TColor colormapViridis(double t);

/// The map colour of snapshots: colormapViridis over [0.2, 1], because the darkest fifth of viridis
/// is invisible on the dark snapshot background.
mrpt::img::TColor colormapMap(double t);

/// The i-th trajectory colour for a dark background (snapshots); cycles after 6 colours. None of
/// them is close to a colour of colormapViridis(), so trajectories stand out from the map.
mrpt::img::TColor trajectoryColorOnDark(std::size_t i);

/// The i-th series colour for a white background (plots); cycles after 8 colours.
mrpt::img::TColor seriesColorOnLight(std::size_t i);

}  // namespace locus
