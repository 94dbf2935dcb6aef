#include <locus/common/Error.h>
#include <locus/eval/Umeyama.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <string>

namespace locus
{
UmeyamaResult umeyama(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst, bool withScale)
{
    if (src.cols() != dst.cols())
        throw Error("umeyama: point sets differ in size (" + std::to_string(src.cols()) + " vs " +
                    std::to_string(dst.cols()) + ")");
    const Eigen::Index n = src.cols();
    if (n == 0) throw Error("umeyama: no points to align");
    const Eigen::Matrix3Xd xc = src.colwise() - src.rowwise().mean();
    const Eigen::Matrix3Xd yc = dst.colwise() - dst.rowwise().mean();
    if (withScale && !(xc.squaredNorm() > 0))
        throw Error("umeyama: all source points coincide, scale is undefined");

    // Eigen::umeyama implements the paper (eqs. 34-43, reflections excluded through det(U) det(V))
    // and returns [c R | t] as a homogeneous matrix; det(c R) = c^3 since det R = +1.
    const Eigen::Matrix4d T = Eigen::umeyama(src, dst, withScale);
    UmeyamaResult out;
    out.transform.s = withScale ? std::cbrt(T.topLeftCorner<3, 3>().determinant()) : 1.0;
    out.transform.R = T.topLeftCorner<3, 3>() / out.transform.s;
    out.transform.t = T.topRightCorner<3, 1>();
    // Rank < 2 of the cross-covariance (eq. 38; collinear or coincident points): the rotation
    // about the degenerate axis is not unique.
    const Eigen::Vector3d D =
        Eigen::JacobiSVD<Eigen::Matrix3d>(yc * xc.transpose() / static_cast<double>(n))
            .singularValues();
    out.degenerate = !(D(1) > 1e-12 * D(0)) || D(0) == 0.0;
    return out;
}

}  // namespace locus
