#pragma once
#include <locus/maps/MapInspection.h>

#include <type_traits>
#include <utility>

namespace locus
{
/// Whether a map class has insertLaggable() of its own (else the adapter inserts at once).
template <class Map, class = void>
inline constexpr bool kHasInsertLaggable = false;
template <class Map>
inline constexpr bool kHasInsertLaggable<
    Map,
    std::void_t<decltype(std::declval<Map&>().insertLaggable(std::declval<const PointCloud&>()))>> =
    true;

/// Gives a concrete map class (DoubleBufferedMap, IncrementalKdTreeMap, VoxelHashMap) the
/// LocalMap and MapInspection interfaces by forwarding each call to the member function of the
/// same name: the one place where the interfaces are implemented, so the map classes themselves
/// are plain classes without virtual functions. makeInspectableMap builds these; code that also
/// needs a map's own members (the ikd-tree's invariants, the double-buffered map's rebuild times)
/// builds the adapter of that type itself and reaches them through map().
template <class Map>
class MapAdapter final : public InspectableMap
{
   public:
    explicit MapAdapter(const LocalMapParams& params) : map_(params) {}

    Map& map() { return map_; }
    const Map& map() const { return map_; }

    void insert(const PointCloud& worldPoints) override { map_.insert(worldPoints); }
    void insertLaggable(const PointCloud& worldPoints) override
    {
        if constexpr (kHasInsertLaggable<Map>)
            map_.insertLaggable(worldPoints);
        else
            map_.insert(worldPoints);
    }
    void updateRobotPosition(const Eigen::Vector3d& p) override { map_.updateRobotPosition(p); }
    std::shared_ptr<const RegistrationTarget> target() override { return map_.target(); }
    std::size_t size() const override { return map_.size(); }
    MapMemory memory() const override { return map_.memory(); }
    void exportPoints(PointCloud& out) override { map_.exportPoints(out); }
    void sync() override { map_.sync(); }

    std::size_t knn(const Eigen::Vector3f& query, std::size_t k,
                    std::vector<MapNeighbor>& out) const override
    {
        return map_.knn(query, k, out);
    }
    std::size_t radiusSearch(const Eigen::Vector3f& query, float radius,
                             std::vector<MapNeighbor>& out) const override
    {
        return map_.radiusSearch(query, radius, out);
    }
    void removeBox(const Eigen::AlignedBox3d& box) override { map_.removeBox(box); }
    void removeRadius(const Eigen::Vector3d& center, double radius) override
    {
        map_.removeRadius(center, radius);
    }
    Eigen::Vector3d windowCenter() const override { return map_.windowCenter(); }
    std::size_t rebuilds() const override { return map_.rebuilds(); }
    const char* typeName() const override { return Map::kTypeName; }

   private:
    Map map_;
};

}  // namespace locus
