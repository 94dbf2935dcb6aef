#include <locus/common/EnumNames.h>
#include <locus/eval/Alignment.h>

namespace locus
{
namespace
{
constexpr auto kAlignmentNames =
    makeEnumNames<Alignment>("alignment", {{Alignment::None, "none"},
                                           {Alignment::Origin, "origin"},
                                           {Alignment::SE3, "se3"},
                                           {Alignment::Sim3, "sim3"}});
}  // namespace

Alignment parseAlignment(const std::string& name)
{
    return kAlignmentNames.parse(name);
}

const char* alignmentName(Alignment a)
{
    return kAlignmentNames.name(a);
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
