#include <locus/common/Error.h>
#include <locus/eval/Umeyama.h>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <string>

namespace locus
{
// Notation follows Umeyama (1991): x_i = src, y_i = dst, n points in m = 3 dimensions.
UmeyamaResult umeyama(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst, bool withScale)
{
    if (src.cols() != dst.cols())
        throw Error("umeyama: point sets differ in size (" + std::to_string(src.cols()) + " vs " +
                    std::to_string(dst.cols()) + ")");
    const Eigen::Index n = src.cols();
    if (n == 0) throw Error("umeyama: no points to align");

    // Eqs. 34-35: means. Eqs. 36-37: variances (only sigma_x^2 is needed for the scale).
    const Eigen::Vector3d muX = src.rowwise().mean();
    const Eigen::Vector3d muY = dst.rowwise().mean();
    const Eigen::Matrix3Xd xc = src.colwise() - muX;
    const Eigen::Matrix3Xd yc = dst.colwise() - muY;
    const double sigmaX2 = xc.squaredNorm() / static_cast<double>(n);
    // Eq. 38: cross-covariance Sigma_xy = 1/n sum (y_i - mu_y)(x_i - mu_x)^T.
    const Eigen::Matrix3d sigmaXY = yc * xc.transpose() / static_cast<double>(n);

    // Eq. 39-40: Sigma_xy = U D V^T, R = U S V^T with S = diag(1, 1, -1) when the best orthogonal
    // matrix would be a reflection. Using det(U) det(V) (eq. 43) instead of det(Sigma_xy) (eq. 39)
    // also covers the rank-2 case (coplanar points).
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigmaXY, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Matrix3d& U = svd.matrixU();
    const Eigen::Matrix3d& V = svd.matrixV();
    const Eigen::Vector3d D = svd.singularValues();
    Eigen::Vector3d S(1.0, 1.0, 1.0);
    if (U.determinant() * V.determinant() < 0) S(2) = -1.0;

    UmeyamaResult out;
    // Rank < 2 (collinear or coincident points): the rotation is not unique.
    out.degenerate = !(D(1) > 1e-12 * D(0)) || D(0) == 0.0;
    out.transform.R = U * S.asDiagonal() * V.transpose();
    if (withScale)
    {
        if (!(sigmaX2 > 0)) throw Error("umeyama: all source points coincide, scale is undefined");
        // Eq. 42: c = tr(D S) / sigma_x^2.
        out.transform.s = D.dot(S) / sigmaX2;
    }
    // Eq. 41: t = mu_y - c R mu_x.
    out.transform.t = muY - out.transform.s * out.transform.R * muX;
    return out;
}

}  // namespace locus
