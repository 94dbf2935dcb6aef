#pragma once
#include <locus/common/KdTree.h>
#include <locus/common/PointCloud.h>

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

namespace locus
{
/// What registration needs from a target (a previous scan or a local map): nearest-neighbour
/// queries in the target frame, and each target point's position and unit normal (and, for classic
/// GICP, its neighbourhood covariance). Maps implement this so that registration never copies them.
/// Queries must be thread-safe (const).
class RegistrationTarget
{
   public:
    virtual ~RegistrationTarget() = default;
    virtual std::size_t size() const = 0;
    virtual bool nearest(const float* q, float maxDist2, std::uint32_t& idx,
                         float& dist2) const = 0;
    virtual Eigen::Vector3d point(std::uint32_t idx) const = 0;
    virtual Eigen::Vector3d normal(std::uint32_t idx) const = 0;
    /// Variance [rad^2] of the normal's tilt (PointCloud::tilt); 0 when the target has none.
    virtual double normalTilt(std::uint32_t) const { return 0.0; }
    /// Per-point covariance (classic GICP); nullptr if this target has none.
    virtual const Eigen::Matrix3d* covariance(std::uint32_t) const { return nullptr; }
    /// The target's points as one cloud when it holds them so (indices as point()), else nullptr:
    /// what classic GICP needs to compute neighbourhood covariances of the target.
    virtual const PointCloud* pointCloud() const { return nullptr; }
};

/// A point cloud with normals as registration target, indexed by its own k-d tree.
class CloudTarget final : public RegistrationTarget
{
   public:
    CloudTarget() = default;
    /// Keeps a reference to `cloud` (must outlive this object) and builds the k-d tree.
    explicit CloudTarget(const PointCloud& cloud) { reset(cloud); }
    void reset(const PointCloud& cloud);
    /// The same with `tree`, built over exactly these points in this order (e.g. by the normal
    /// estimator, for the cloud before a swap or a move): it is rebound to `cloud`, not rebuilt.
    /// An empty tree (never built) is built here; a tree over a different number of points throws.
    void reset(const PointCloud& cloud, KdTree tree);
    /// Classic GICP: per-point covariances (size() entries).
    void setCovariances(std::vector<Eigen::Matrix3d> covs) { covs_ = std::move(covs); }

    std::size_t size() const override { return cloud_ ? cloud_->size() : 0; }
    bool nearest(const float* q, float maxDist2, std::uint32_t& idx, float& dist2) const override
    {
        return tree_.nearest(q, maxDist2, idx, dist2);
    }
    Eigen::Vector3d point(std::uint32_t i) const override { return cloud_->pointd(i); }
    Eigen::Vector3d normal(std::uint32_t i) const override { return cloud_->normald(i); }
    double normalTilt(std::uint32_t i) const override
    {
        return cloud_->hasTilt() ? double(cloud_->tilt[i]) : 0.0;
    }
    const Eigen::Matrix3d* covariance(std::uint32_t i) const override
    {
        return covs_.empty() ? nullptr : &covs_[i];
    }
    const PointCloud* pointCloud() const override { return cloud_; }
    const KdTree& tree() const { return tree_; }
    const PointCloud* cloud() const { return cloud_; }

   private:
    const PointCloud* cloud_ = nullptr;
    KdTree tree_;
    std::vector<Eigen::Matrix3d> covs_;
};

/// Any target plus per-point covariances (classic GICP against a map: the covariances of the map
/// points computed from their map neighbourhoods). Keeps the base target alive.
class TargetWithCovariances final : public RegistrationTarget
{
   public:
    TargetWithCovariances(std::shared_ptr<const RegistrationTarget> base,
                          std::vector<Eigen::Matrix3d> covs)
        : base_(std::move(base)), covs_(std::move(covs))
    {
    }
    std::size_t size() const override { return base_->size(); }
    bool nearest(const float* q, float maxDist2, std::uint32_t& idx, float& dist2) const override
    {
        return base_->nearest(q, maxDist2, idx, dist2);
    }
    Eigen::Vector3d point(std::uint32_t i) const override { return base_->point(i); }
    Eigen::Vector3d normal(std::uint32_t i) const override { return base_->normal(i); }
    double normalTilt(std::uint32_t i) const override { return base_->normalTilt(i); }
    const Eigen::Matrix3d* covariance(std::uint32_t i) const override
    {
        return i < covs_.size() ? &covs_[i] : nullptr;
    }
    const RegistrationTarget* base() const { return base_.get(); }

   private:
    std::shared_ptr<const RegistrationTarget> base_;
    std::vector<Eigen::Matrix3d> covs_;
};

}  // namespace locus
