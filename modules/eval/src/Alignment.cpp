#include <locus/common/Error.h>
#include <locus/eval/Alignment.h>

namespace locus
{
Alignment parseAlignment(const std::string& name)
{
    if (name == "none") return Alignment::None;
    if (name == "origin") return Alignment::Origin;
    if (name == "se3") return Alignment::SE3;
    if (name == "sim3") return Alignment::Sim3;
    throw Error("align: unknown alignment '" + name + "' (expected none, origin, se3 or sim3)");
}

const char* alignmentName(Alignment a)
{
    switch (a)
    {
        case Alignment::None:
            return "none";
        case Alignment::Origin:
            return "origin";
        case Alignment::SE3:
            return "se3";
        case Alignment::Sim3:
            return "sim3";
    }
    return "?";
}

AlignmentResult alignTrajectory(PosePairs& pairs, Alignment mode)
{
    AlignmentResult out;
    if (pairs.empty() || mode == Alignment::None) return out;
    if (mode == Alignment::Origin)
    {
        // est' = gt_0 * est_0^-1 * est, written as a left transform [R | t].
        const Eigen::Isometry3d A = pairs.front().gt.T * pairs.front().est.T.inverse();
        out.transform.R = A.linear();
        out.transform.t = A.translation();
    }
    else
    {
        Eigen::Matrix3Xd src(3, static_cast<Eigen::Index>(pairs.size()));
        Eigen::Matrix3Xd dst(3, static_cast<Eigen::Index>(pairs.size()));
        for (std::size_t i = 0; i < pairs.size(); i++)
        {
            src.col(static_cast<Eigen::Index>(i)) = pairs[i].est.T.translation();
            dst.col(static_cast<Eigen::Index>(i)) = pairs[i].gt.T.translation();
        }
        const UmeyamaResult fit = umeyama(src, dst, mode == Alignment::Sim3);
        out.transform = fit.transform;
        out.degenerate = fit.degenerate;
    }
    for (PosePair& p : pairs)
    {
        const Eigen::Vector3d pos = out.transform.apply(p.est.T.translation());
        p.est.T.linear() = out.transform.R * p.est.T.linear();
        p.est.T.translation() = pos;
    }
    return out;
}

}  // namespace locus
