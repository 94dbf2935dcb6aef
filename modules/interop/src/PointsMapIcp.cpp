#include <locus/common/Error.h>
#include <locus/common/Trajectory.h>
#include <locus/interop/PointsMapIcp.h>
#include <locus/io/PointsMapConversion.h>
#include <locus/odometry/PosePdf.h>
#include <locus/registration/RegistrationTarget.h>

#include <cmath>

namespace locus
{
PointsMapIcp::PointsMapIcp(const PointsMapIcpParams& params)
    : params_(params), normals_(params.normals), registration_(params.threads)
{
}

PointsMapIcpResult PointsMapIcp::align(const mrpt::maps::CPointsMap& reference,
                                       const mrpt::maps::CPointsMap& source,
                                       const mrpt::poses::CPose3D& initialGuess)
{
    return run(reference, source, initialGuess, {});
}

PointsMapIcpResult PointsMapIcp::align(const mrpt::maps::CPointsMap& reference,
                                       const mrpt::maps::CPointsMap& source,
                                       const mrpt::poses::CPose3DPDFGaussian& initialGuess)
{
    RegistrationPriors priors;
    const auto& C = initialGuess.cov;
    const double vt = (C(0, 0) + C(1, 1) + C(2, 2)) / 3, vr = (C(3, 3) + C(4, 4) + C(5, 5)) / 3;
    if (vt > 0 && vr > 0 && std::isfinite(vt) && std::isfinite(vr))
        priors.motion = PosePrior{toIsometry(initialGuess.mean), std::sqrt(vt), std::sqrt(vr)};
    return run(reference, source, initialGuess.mean, priors);
}

PointsMapIcpResult PointsMapIcp::run(const mrpt::maps::CPointsMap& reference,
                                     const mrpt::maps::CPointsMap& source,
                                     const mrpt::poses::CPose3D& guess,
                                     const RegistrationPriors& priors)
{
    fromPointsMap(reference, ref_);
    fromPointsMap(source, src_);
    PointsMapIcpResult out;
    out.pose.mean = guess;
    if (ref_.size() < 3 || src_.size() < 3) return out;  // nothing to register: invalid
    // Normals oriented towards each map's own origin (a scan's sensor, a map's first pose).
    normals_.compute(ref_, Eigen::Vector3f::Zero());
    normals_.compute(src_, Eigen::Vector3f::Zero());
    const CloudTarget target(ref_);
    RegistrationResult r =
        registration_.align(src_, target, toIsometry(guess), params_.registration, priors);
    // Where the surfaces observe the pose less than the guess does, the guess's value (the
    // odometry's rule: GICP's in-plane terms would otherwise pull a corridor's axis).
    if (priors.motion && r.valid) holdUnobservedDirections(r, *priors.motion);
    out.pose = posePdfFromTangent(r.T, r.covariance);
    out.goodness = r.inlierRatio;
    out.iterations = r.iterations;
    out.converged = r.converged;
    out.valid = r.valid;
    out.hessianEigenvalues = r.hessianEigenvalues;
    out.conditionNumber = r.conditionNumber;
    out.weakestDirection = r.weakestTranslationDirection;
    out.finalCost = r.finalCost;
    return out;
}

}  // namespace locus
