#include <locus/preprocess/MotionCompensation.h>

#include <algorithm>
#include <cmath>

namespace locus
{
Eigen::Isometry3d MotionCompensation::constantTwist(const Eigen::Vector3d& v,
                                                    const Eigen::Vector3d& w, double t)
{
    // First-order: rotation Exp(w t), translation v t (the sweep is short: 0.1 s).
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d phi = w * t;
    const double th = phi.norm();
    if (th > 1e-12) T.linear() = Eigen::AngleAxisd(th, phi / th).toRotationMatrix();
    T.translation() = v * t;
    return T;
}

bool MotionCompensation::apply(PointCloud& c,
                               const std::function<Eigen::Isometry3d(double)>& motion)
{
    if (!c.hasTime() || c.empty()) return false;
    const auto [mn, mx] = std::minmax_element(c.time.begin(), c.time.end());
    const double t0 = *mn, t1 = *mx;
    const int bins = std::max(1, bins_);
    const double span = std::max(t1 - t0, 1e-9);
    R_.resize(bins);
    t_.resize(bins);
    for (int b = 0; b < bins; b++)
    {
        const double t = t0 + span * (b + 0.5) / bins;
        const Eigen::Isometry3d T = motion(t);
        R_[b] = T.linear().cast<float>();
        t_[b] = T.translation().cast<float>();
    }
    const bool withN = c.hasNormals();
    for (std::size_t i = 0; i < c.size(); i++)
    {
        const int b = std::min(bins - 1, std::max(0, int((c.time[i] - t0) / span * bins)));
        const Eigen::Vector3f p = R_[b] * c.point(i) + t_[b];
        c.x[i] = p.x();
        c.y[i] = p.y();
        c.z[i] = p.z();
        if (withN)
        {
            const Eigen::Vector3f n = R_[b] * c.normal(i);
            c.nx[i] = n.x();
            c.ny[i] = n.y();
            c.nz[i] = n.z();
        }
    }
    return true;
}

}  // namespace locus
