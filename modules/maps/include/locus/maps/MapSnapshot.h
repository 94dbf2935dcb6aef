#pragma once
#include <locus/common/KdTree.h>
#include <locus/common/PointCloud.h>
#include <locus/registration/RegistrationTarget.h>

namespace locus
{
/// An immutable, indexed set of map points with normals: what registration queries.
class MapSnapshot final : public RegistrationTarget
{
   public:
    /// Takes the cloud (moved in) and builds its k-d tree.
    explicit MapSnapshot(PointCloud&& cloud);
    std::size_t size() const override { return cloud_.size(); }
    bool nearest(const float* q, float maxDist2, std::uint32_t& idx, float& dist2) const override
    {
        return tree_.nearest(q, maxDist2, idx, dist2);
    }
    Eigen::Vector3d point(std::uint32_t i) const override { return cloud_.pointd(i); }
    Eigen::Vector3d normal(std::uint32_t i) const override { return cloud_.normald(i); }
    const PointCloud& cloud() const { return cloud_; }
    const KdTree& tree() const { return tree_; }
    std::size_t memoryBytes() const;

   private:
    PointCloud cloud_;
    KdTree tree_;
};

}  // namespace locus
