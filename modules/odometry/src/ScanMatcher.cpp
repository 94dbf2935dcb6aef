#include <locus/common/Statistics.h>
#include <locus/odometry/ScanMatcher.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace locus
{
namespace
{
double angleOf(const Eigen::Isometry3d& T)
{
    return Eigen::AngleAxisd(T.linear()).angle();
}

bool plausibleStep(const Eigen::Isometry3d& d, const StageParams& s)
{
    return d.translation().norm() <= s.maxTranslation && angleOf(d) <= s.maxRotation;
}

/// The stage's settings with its correspondence gate widened to the voxel leaf of the scan.
RegistrationParams gated(const StageParams& s, double leafSize)
{
    RegistrationParams r = s.registration;
    r.maxCorrespondenceDistance =
        std::max(r.maxCorrespondenceDistance, s.gateLeafFactor * leafSize);
    return r;
}

/// The stage's soft motion prior around `priorPose`, if the stage has prior sigmas.
std::optional<PosePrior> motionPriorOf(const StageParams& s, const Eigen::Isometry3d& priorPose)
{
    if (!(s.priorSigmaTranslation > 0 && s.priorSigmaRotation > 0)) return std::nullopt;
    return PosePrior{priorPose, s.priorSigmaTranslation, s.priorSigmaRotation};
}

Eigen::Isometry3d yawAbout(const Eigen::Isometry3d& T, double yaw)
{
    Eigen::Isometry3d out = T;
    out.linear() = T.linear() * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return out;
}
}  // namespace

struct ScanMatcher::MapCall
{
    const RegistrationSource& scan;
    double leafSize;
    const RegistrationTarget& target;
    Eigen::Isometry3d prevPose;   ///< T_world_body of the previous scan
    Eigen::Isometry3d priorPose;  ///< prevPose * predicted motion
    const std::optional<GravityPrior>& gravity;
};

ScanMatcher::ScanMatcher(const OdometryParams& params)
    : params_(params), registration_(params.threads)
{
    // Classic GICP's neighbourhoods have the size of the normals' (one k for the pipeline).
    params_.scanToScan.registration.classicNeighbours = params.preprocess.normals.k;
    params_.scanToMap.registration.classicNeighbours = params.preprocess.normals.k;
}

Eigen::Isometry3d ScanMatcher::scanToScan(const RegistrationSource& scan, double leafSize,
                                          const MotionPrediction& predicted, ScanStats& st)
{
    const StageParams& s = params_.scanToScan;
    if (!s.enabled) return predicted.delta;
    RegistrationPriors priors;
    if (predicted.source == PriorSource::Odometry)
        priors.motion = motionPriorOf(s, predicted.delta);
    const RegistrationResult r =
        registration_.align(scan, previous_, predicted.delta, gated(s, leafSize), priors);
    st.s2sIterations = r.iterations;
    st.s2sCost = r.finalCost;
    if (r.valid && plausibleStep(r.T, s)) return r.T;
    st.s2sRejected = true;
    return predicted.delta;
}

MapMatch ScanMatcher::scanToMap(const RegistrationSource& scan, double leafSize,
                                const std::shared_ptr<const RegistrationTarget>& map,
                                const Eigen::Isometry3d& prevPose, const Eigen::Isometry3d& guess,
                                const MotionPrediction& predicted,
                                const std::optional<GravityPrior>& gravity, ScanStats& st)
{
    MapMatch out;
    out.pose = guess;
    const StageParams& s = params_.scanToMap;
    if (!s.enabled) return out;
    // Classic GICP needs the covariance of every map point from its map neighbourhood.
    const std::shared_ptr<const RegistrationTarget> target =
        s.registration.residual == ResidualType::ClassicGicp
            ? mapCovariances_.withCovariances(map, params_.preprocess.normals.k,
                                              s.registration.covarianceEpsilon, params_.threads)
            : map;
    const MapCall call{scan, leafSize, *target, prevPose, prevPose * predicted.delta, gravity};
    RegistrationResult r = alignToMap(call, guess, predicted.source == PriorSource::Odometry);
    if (params_.recovery.enabled && looksWrong(r))
    {
        const double firstInliers = r.valid ? r.inlierRatio : 0.0;
        recover(call, r, st);
        if (r.valid && r.inlierRatio <= firstInliers) st.recovered = false;
    }
    st.s2mIterations = r.iterations;
    st.s2mCost = r.finalCost;
    st.s2mInlierRatio = r.inlierRatio;
    st.conditionNumber =
        r.normalScatterEigenvalues(2) / std::max(r.normalScatterEigenvalues(0), 1e-12);
    if (!r.valid || !plausibleStep(prevPose.inverse() * r.T, s))
    {
        st.s2mRejected = out.rejected = true;
        return out;
    }
    out.pose = r.T;
    out.covariance = r.covariance;
    if (params_.degeneracy.enabled)
        st.degenerateDirections = remapDegenerate(r, call.priorPose, out);
    recentInliers_.push_back(r.inlierRatio);
    if (recentInliers_.size() > 15) recentInliers_.pop_front();
    return out;
}

void ScanMatcher::keepAsPrevious(PointCloud& cloud, RegistrationSource& source)
{
    std::swap(previousCloud_, cloud);
    previous_.reset(previousCloud_);  // the normals are kept: computed once per scan
    if (source.hasCovariances()) previous_.setCovariances(source.releaseCovariances());
}

RegistrationResult ScanMatcher::alignToMap(const MapCall& call, const Eigen::Isometry3d& guess,
                                           bool withMotionPrior)
{
    RegistrationPriors priors;
    if (withMotionPrior) priors.motion = motionPriorOf(params_.scanToMap, call.priorPose);
    priors.gravity = call.gravity;
    return registration_.align(call.scan, call.target, guess,
                               gated(params_.scanToMap, call.leafSize), priors);
}

bool ScanMatcher::looksWrong(const RegistrationResult& r) const
{
    if (!r.valid) return true;
    const auto& rp = params_.recovery;
    if (r.inlierRatio < rp.minInlierRatio) return true;
    // against the upper median of the recent ratios (the nearest-rank 50th percentile)
    return recentInliers_.size() >= 3 &&
           r.inlierRatio < rp.relativeInlierDrop * percentile(recentInliers_, 0.5);
}

void ScanMatcher::recover(const MapCall& call, RegistrationResult& best, ScanStats& st)
{
    // Multi-hypothesis re-initialisation: yaw offsets around the prediction (fast turns at low
    // scan rates put plain ICP 30-45 deg off), plus the identity motion. Each hypothesis is
    // registered with the wider scan-to-scan gate, then refined scan-to-submap; the one with the
    // most inliers wins.
    const auto& rp = params_.recovery;
    std::vector<Eigen::Isometry3d> guesses;
    const int steps = rp.yawStepDeg > 0 ? int(std::floor(rp.maxYawDeg / rp.yawStepDeg + 1e-9)) : 0;
    for (int k = 1; k <= steps; k++)
        for (int sgn : {1, -1})
            guesses.push_back(yawAbout(call.priorPose, sgn * k * rp.yawStepDeg * M_PI / 180));
    if (rp.tryIdentity) guesses.push_back(call.prevPose);
    RegistrationParams wide = params_.scanToMap.registration;
    wide.maxCorrespondenceDistance = std::max(
        wide.maxCorrespondenceDistance, params_.scanToScan.registration.maxCorrespondenceDistance);
    for (const auto& g : guesses)
    {
        st.hypotheses++;
        const RegistrationResult coarse = registration_.align(call.scan, call.target, g, wide);
        if (!coarse.valid) continue;
        const RegistrationResult fine = alignToMap(call, coarse.T, false);
        if (fine.valid && (!best.valid || fine.inlierRatio > best.inlierRatio))
        {
            best = fine;
            st.recovered = true;
        }
    }
}

int ScanMatcher::remapDegenerate(const RegistrationResult& r, const Eigen::Isometry3d& priorPose,
                                 MapMatch& out) const
{
    // Solution remapping (Zhang et al. 2016) on the translation: along eigen-directions of the
    // point-to-plane observability (target-normal scatter) that are too weak (tunnel axis), keep
    // the prior's position; that direction's uncertainty is then the prior's: inflate it.
    const Eigen::Vector3d lambda = r.normalScatterEigenvalues;
    const Eigen::Matrix3d& V = r.normalScatterEigenvectors;
    const double lmax = lambda(2);
    if (!(lmax > 0)) return 0;
    int weak = 0;
    Eigen::Vector3d d = out.pose.translation() - priorPose.translation();
    for (int k = 0; k < 3; k++)
    {
        if (lambda(k) * params_.degeneracy.conditionThreshold >= lmax) continue;
        const Eigen::Vector3d u = V.col(k);
        d -= u.dot(d) * u;
        out.covariance->topLeftCorner<3, 3>() += 1e-2 * u * u.transpose();
        weak++;
    }
    if (weak) out.pose.translation() = priorPose.translation() + d;
    return weak;
}

}  // namespace locus
