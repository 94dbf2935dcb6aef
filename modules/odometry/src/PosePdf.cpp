#include <locus/common/Trajectory.h>
#include <locus/odometry/PosePdf.h>
#include <mrpt/math/wrap2pi.h>
#include <mrpt/poses/CPose3D.h>

namespace locus
{
mrpt::poses::CPose3DPDFGaussian posePdfFromTangent(const Eigen::Isometry3d& T,
                                                   const Eigen::Matrix<double, 6, 6>& cov)
{
    mrpt::poses::CPose3DPDFGaussian pdf;
    pdf.mean = toCPose3D(T);
    const mrpt::poses::CPose3D base = pdf.mean;
    Eigen::Matrix<double, 6, 6> J = Eigen::Matrix<double, 6, 6>::Zero();
    J.topLeftCorner<3, 3>().setIdentity();
    const double h = 1e-6;
    for (int k = 0; k < 3; k++)
    {
        Eigen::Vector3d phi = Eigen::Vector3d::Zero();
        phi[k] = h;
        Eigen::Isometry3d Tk = T;
        Tk.linear() = Eigen::AngleAxisd(h, phi / h).toRotationMatrix() * T.linear();
        const mrpt::poses::CPose3D q = toCPose3D(Tk);
        J(3, 3 + k) = mrpt::math::wrapToPi(q.yaw() - base.yaw()) / h;
        J(4, 3 + k) = mrpt::math::wrapToPi(q.pitch() - base.pitch()) / h;
        J(5, 3 + k) = mrpt::math::wrapToPi(q.roll() - base.roll()) / h;
    }
    const Eigen::Matrix<double, 6, 6> C = J * cov * J.transpose();
    for (int r = 0; r < 6; r++)
        for (int c = 0; c < 6; c++) pdf.cov(r, c) = C(r, c);
    return pdf;
}
}  // namespace locus
