#include <locus/common/Error.h>
#include <locus/maps/DoubleBufferedMap.h>
#include <locus/maps/IncrementalKdTreeMap.h>
#include <locus/maps/LocalMap.h>
#include <locus/maps/MapAdapter.h>
#include <locus/maps/MapInspection.h>
#include <locus/maps/VoxelHashMap.h>

#include <cmath>
#include <string>

namespace locus
{
std::unique_ptr<InspectableMap> makeInspectableMap(const LocalMapParams& p)
{
    if (!(p.windowHalfSize > 0) || !std::isfinite(p.windowHalfSize))
        throw Error("LocalMap: windowHalfSize must be a finite value > 0");
    if (!(p.recenterDistance > 0) || p.recenterDistance > p.windowHalfSize)
        throw Error("LocalMap: recenterDistance must be in (0, windowHalfSize]");
    if (!(p.voxelLeaf >= 0) || !std::isfinite(p.voxelLeaf))
        throw Error("LocalMap: voxelLeaf must be a finite value >= 0");
    if (p.type == DoubleBufferedMap::kTypeName)
    {
        if (p.kdLeafMaxSize < 1) throw Error("LocalMap: kdLeafMaxSize must be >= 1");
        if (p.refineNormalsK != 0 && p.refineNormalsK < 3)
            throw Error("LocalMap: refineNormalsK must be 0 (off) or >= 3, got " +
                        std::to_string(p.refineNormalsK));
        if (p.refineNormalsK2d != 0 && p.refineNormalsK2d < 3)
            throw Error("LocalMap: refineNormalsK2d must be 0 (refineNormalsK) or >= 3, got " +
                        std::to_string(p.refineNormalsK2d));
        if (!(p.refineBudget >= 0) || !std::isfinite(p.refineBudget))
            throw Error("LocalMap: refineBudget must be a finite value >= 0");
        return std::make_unique<MapAdapter<DoubleBufferedMap>>(p);
    }
    if (p.refineNormalsK != 0)
        throw Error("LocalMap: refineNormalsK is implemented by the " +
                    std::string(DoubleBufferedMap::kTypeName) + " map only, not " + p.type);
    if (p.type == IncrementalKdTreeMap::kTypeName)
    {
        if (!(p.ikdDeleteRatio > 0 && p.ikdDeleteRatio < 1))
            throw Error("LocalMap: ikdDeleteRatio must be in (0, 1)");
        if (!(p.ikdBalanceRatio >= 0.5 && p.ikdBalanceRatio < 1))
            throw Error("LocalMap: ikdBalanceRatio must be in [0.5, 1)");
        if (p.ikdBackgroundRebuildSize < 0)
            throw Error("LocalMap: ikdBackgroundRebuildSize must be >= 0, got " +
                        std::to_string(p.ikdBackgroundRebuildSize));
        return std::make_unique<MapAdapter<IncrementalKdTreeMap>>(p);
    }
    if (p.type == VoxelHashMap::kTypeName)
    {
        if (!(p.voxelSize > 0) || !std::isfinite(p.voxelSize))
            throw Error("LocalMap: voxelSize must be a finite value > 0");
        if (p.voxelMaxPoints < 1 || p.voxelMaxPoints > 65535)
            throw Error("LocalMap: voxelMaxPoints must be in [1, 65535]");
        return std::make_unique<MapAdapter<VoxelHashMap>>(p);
    }
    throw Error("LocalMap: unknown map type '" + p.type +
                "' (double_buffered, ikd_tree, voxel_hash)");
}

std::unique_ptr<LocalMap> makeLocalMap(const LocalMapParams& params)
{
    return makeInspectableMap(params);
}

}  // namespace locus
