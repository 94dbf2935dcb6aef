#include <locus/common/Error.h>
#include <locus/maps/DoubleBufferedMap.h>
#include <locus/maps/LocalMap.h>

namespace locus
{
std::unique_ptr<LocalMap> makeLocalMap(const LocalMapParams& p)
{
    if (!(p.windowHalfSize > 0)) throw Error("LocalMap: windowHalfSize must be > 0");
    if (!(p.recenterDistance > 0) || p.recenterDistance > p.windowHalfSize)
        throw Error("LocalMap: recenterDistance must be in (0, windowHalfSize]");
    if (p.type == "double_buffered") return std::make_unique<DoubleBufferedMap>(p);
    throw Error("LocalMap: unknown map type '" + p.type + "' (double_buffered)");
}

}  // namespace locus
