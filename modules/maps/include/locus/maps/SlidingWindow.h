#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace locus
{
/// The sliding window of a local map (LOCUS 2.0 Sec. III-D, Fig. 2): an axis-aligned box of
/// half-size h around a centre. The centre stays put until the robot is farther than the re-centre
/// distance (L-inf) from it; then it jumps to the robot and the map drops what is outside the new
/// box. All maps use this class, so they keep exactly the same points.
class SlidingWindow
{
   public:
    SlidingWindow(double halfSize, double recenterDistance)
        : half_(halfSize), recenter_(recenterDistance)
    {
    }

    /// Reports the robot position. The first call centres the window; later calls return true
    /// when the window was re-centred (the caller then drops the points outside box()).
    bool update(const Eigen::Vector3d& robot)
    {
        if (!centered_)
        {
            center_ = robot;
            centered_ = true;
            return false;
        }
        if ((robot - center_).cwiseAbs().maxCoeff() <= recenter_) return false;
        center_ = robot;
        return true;
    }
    /// Fixes the centre (at the origin) if no position was reported yet: called on insert.
    void ensureCentered() { centered_ = true; }

    /// Closed box test, in double (float coordinates convert exactly).
    bool contains(float x, float y, float z) const
    {
        return std::abs(double(x) - center_.x()) <= half_ &&
               std::abs(double(y) - center_.y()) <= half_ &&
               std::abs(double(z) - center_.z()) <= half_;
    }
    Eigen::AlignedBox3d box() const
    {
        const Eigen::Vector3d h = Eigen::Vector3d::Constant(half_);
        return Eigen::AlignedBox3d(center_ - h, center_ + h);
    }
    const Eigen::Vector3d& center() const { return center_; }
    bool centered() const { return centered_; }
    double halfSize() const { return half_; }

   private:
    double half_, recenter_;
    Eigen::Vector3d center_ = Eigen::Vector3d::Zero();
    bool centered_ = false;
};

/// Shared point-in-region predicates (all maps use these, so they delete exactly the same points).
inline bool pointInBox(float x, float y, float z, const Eigen::AlignedBox3d& b)
{
    return double(x) >= b.min().x() && double(x) <= b.max().x() && double(y) >= b.min().y() &&
           double(y) <= b.max().y() && double(z) >= b.min().z() && double(z) <= b.max().z();
}
inline bool pointInBall(float x, float y, float z, const Eigen::Vector3d& c, double r2)
{
    const double dx = double(x) - c.x(), dy = double(y) - c.y(), dz = double(z) - c.z();
    return dx * dx + dy * dy + dz * dz <= r2;
}
/// Squared distance in float, evaluated as nanoflann's L2_Simple_Adaptor does (so all maps rank
/// and threshold neighbours identically).
inline float squaredDistance(const float* q, float x, float y, float z)
{
    const float dx = q[0] - x, dy = q[1] - y, dz = q[2] - z;
    return dx * dx + dy * dy + dz * dz;
}

}  // namespace locus
