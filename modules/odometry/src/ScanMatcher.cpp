#include <locus/common/Error.h>
#include <locus/common/Statistics.h>
#include <locus/odometry/ScanMatcher.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace locus
{
namespace
{
double angleOf(const Eigen::Isometry3d& T)
{
    return Eigen::AngleAxisd(T.linear()).angle();
}

/// Within the stage's speed limits over the step's dt.
bool plausibleStep(const Eigen::Isometry3d& d, const StageParams& s, double dt)
{
    return d.translation().norm() <= s.maxSpeed * dt && angleOf(d) <= s.maxAngularSpeed * dt;
}

/// The soft motion prior around `priorPose` with the prediction's sigmas, if it has them.
std::optional<PosePrior> motionPriorOf(const MotionPrediction& p,
                                       const Eigen::Isometry3d& priorPose)
{
    if (!p.hasSigma()) return std::nullopt;
    return PosePrior{priorPose, p.sigmaTranslation, p.sigmaRotation};
}

bool isSensorPrior(PriorSource s)
{
    return s == PriorSource::Odometry || s == PriorSource::Imu;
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
    double dt;                    ///< s since the previous scan
    const std::optional<GravityPrior>& gravity;
    const MotionPrediction& predicted;  ///< the prediction behind priorPose (its sigmas)
};

/// The stage's settings with its correspondence gate: widened to the voxel leaf of the scan, or
/// (adaptive) the prediction's uncertainty at every point's range.
RegistrationParams ScanMatcher::gated(const StageParams& s, double leafSize,
                                      const MotionPrediction& predicted) const
{
    RegistrationParams r = s.registration;
    r.planar = planar_;
    const double fixedGate = std::max(r.maxCorrespondenceDistance, s.gateLeafFactor * leafSize);
    r.maxCorrespondenceDistance = fixedGate;
    if (s.adaptiveGate && predicted.hasSigma())
    {
        r.maxCorrespondenceDistance =
            std::max(s.gateFloorLeaves * leafSize, s.gateSigmas * predicted.sigmaTranslation);
        r.gateRangeGain = s.gateSigmas * predicted.sigmaRotation;
        if (s.gateCapped)
        {
            r.maxCorrespondenceDistance = std::min(r.maxCorrespondenceDistance, fixedGate);
            r.gateMax = fixedGate;
        }
    }
    return r;
}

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
    priors.motion = motionPriorOf(predicted, predicted.delta);
    RegistrationResult r = registration_.align(scan, previous_, predicted.delta,
                                               gated(s, leafSize, predicted), priors);
    if (priors.motion && params_.priors.holdUnobserved) holdUnobservedDirections(r, *priors.motion);
    st.s2sIterations = r.iterations;
    st.s2sCost = r.finalCost;
    if (r.valid && plausibleStep(r.T, s, predicted.dt)) return r.T;
    st.s2sRejected = true;
    return predicted.delta;
}

MapMatch ScanMatcher::scanToMap(const RegistrationSource& scan, double leafSize,
                                const std::shared_ptr<const RegistrationTarget>& map,
                                const Eigen::Isometry3d& prevPose, const Eigen::Isometry3d& guess,
                                const MotionPrediction& predicted, const MotionPrediction& fallback,
                                const std::optional<GravityPrior>& gravity, ScanStats& st)
{
    MapMatch out;
    out.pose = guess;
    afterRecovery_ = lastRecovered_;
    lastRecovered_ = false;
    const StageParams& s = params_.scanToMap;
    if (!s.enabled) return out;
    // Classic GICP needs the covariance of every map point from its map neighbourhood.
    const std::shared_ptr<const RegistrationTarget> target =
        s.registration.residual == ResidualType::ClassicGicp
            ? mapCovariances_.withCovariances(map, params_.preprocess.normals.k,
                                              s.registration.covarianceEpsilon, params_.threads)
            : map;
    const MapCall call{scan,         leafSize, *target,  prevPose, prevPose * predicted.delta,
                       predicted.dt, gravity,  predicted};
    const std::optional<PosePrior> motion = motionPriorOf(predicted, call.priorPose);
    RegistrationResult r = alignToMap(call, guess, motion);
    bool ok = acceptable(call, r, motion, st);
    // The lidar disagrees with the odometry/IMU prior: try the lidar's own motion model. If that
    // is consistent, the sensor prior was wrong (jump, freeze, bias): it is rejected (counted).
    MapCall cv{scan,         leafSize, *target, prevPose, prevPose * fallback.delta,
               predicted.dt, gravity,  fallback};
    const MapCall* active = &call;
    if (!ok && isSensorPrior(predicted.source) && fallback.source == PriorSource::ConstantVelocity)
    {
        // Should nothing be accepted, the scan keeps the lidar's own prediction, not the sensor's.
        out.pose = cv.priorPose;
        const std::optional<PosePrior> cvMotion = motionPriorOf(fallback, cv.priorPose);
        RegistrationResult rc = alignToMap(cv, cv.priorPose, cvMotion);
        ScanStats stc = st;
        if (acceptable(cv, rc, cvMotion, stc))
        {
            st = stc;
            st.priorRejected = true;
            active = &cv;
            r = rc;
            ok = true;
        }
    }
    if (params_.recovery.enabled && (!ok || looksWrong(r)))
    {
        // The prior is confirmed where the test had its full power: the lidar at least as
        // informative as the prior in every free direction (3 planar, 6 otherwise). A test over
        // fewer directions leaves the rest of the prior untested (Radish aces with odometry: a
        // 95 deg turn in 1 s, the wheels one scan late, the result in hand tested in 1 of 3).
        const bool priorHeld = ok && st.innovationDof == (planar_ ? 3 : 6);
        recover(*active, motionPriorOf(active == &call ? predicted : fallback, active->priorPose),
                r, st, priorHeld);
        lastRecovered_ = st.recovered;
        ok = r.valid && plausibleStep(prevPose.inverse() * r.T, s, call.dt);
    }
    st.s2mIterations = r.iterations;
    st.s2mCost = r.finalCost;
    st.s2mInlierRatio = r.inlierRatio;
    st.conditionNumber =
        r.normalScatterEigenvalues(2) / std::max(r.normalScatterEigenvalues(0), 1e-12);
    if (!ok)
    {
        st.s2mRejected = out.rejected = true;
        return out;
    }
    out.pose = r.T;
    out.covariance = r.covariance;
    if (params_.degeneracy.enabled)
        st.degenerateDirections = remapDegenerate(r, active->priorPose, out);
    const Eigen::Matrix<double, 6, 6>& P = *out.covariance;
    const Eigen::Matrix3d Pt = P.topLeftCorner<3, 3>(), Pr = P.bottomRightCorner<3, 3>();
    st.sdTranslation = std::sqrt(
        std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(Pt, Eigen::EigenvaluesOnly)
                          .eigenvalues()(2)));
    st.sdRotation = std::sqrt(
        std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(Pr, Eigen::EigenvaluesOnly)
                          .eigenvalues()(2)));
    recentInliers_.push_back(r.inlierRatio);
    if (recentInliers_.size() > 15) recentInliers_.pop_front();
    return out;
}

bool ScanMatcher::acceptable(const MapCall& call, const RegistrationResult& r,
                             const std::optional<PosePrior>& motion, ScanStats& st) const
{
    if (!r.valid || !plausibleStep(call.prevPose.inverse() * r.T, params_.scanToMap, call.dt))
        return false;
    if (!motion) return true;
    const PriorInnovation in = priorInnovation(r, *motion);
    st.innovationD2 = in.d2;
    st.innovationDof = in.dof;
    return in.consistent;
}

void ScanMatcher::keepAsPrevious(PointCloud& cloud, RegistrationSource& source, KdTree tree)
{
    if (tree.indexedPoints() != 0 && tree.indexedPoints() != cloud.size())
        throw Error("ScanMatcher::keepAsPrevious: the tree indexes " +
                    std::to_string(tree.indexedPoints()) + " points, the scan has " +
                    std::to_string(cloud.size()));  // before the swap: the target stays as it was
    std::swap(previousCloud_, cloud);
    // The normals are kept (computed once per scan), and so is their tree: a second build over
    // the same points cost ~0.3 ms per HDL-64E scan at N_desired 3000, serial.
    previous_.reset(previousCloud_, std::move(tree));
    if (source.hasCovariances()) previous_.setCovariances(source.releaseCovariances());
}

RegistrationResult ScanMatcher::alignToMap(const MapCall& call, const Eigen::Isometry3d& guess,
                                           const std::optional<PosePrior>& motion)
{
    RegistrationPriors priors;
    priors.motion = motion;
    priors.gravity = call.gravity;
    RegistrationResult r =
        registration_.align(call.scan, call.target, guess,
                            gated(params_.scanToMap, call.leafSize, call.predicted), priors);
    if (motion && params_.priors.holdUnobserved) holdUnobservedDirections(r, *motion);
    return r;
}

bool ScanMatcher::looksWrong(const RegistrationResult& r) const
{
    // Optional extra triggers on the inlier ratio (off by default: the innovation test decides).
    if (!r.valid) return true;
    const auto& rp = params_.recovery;
    if (rp.minInlierRatio > 0 && r.inlierRatio < rp.minInlierRatio) return true;
    if (rp.onUnconverged && !r.converged && !r.cycled) return true;
    // against the upper median of the recent ratios (the nearest-rank 50th percentile)
    return rp.relativeInlierDrop > 0 && recentInliers_.size() >= 3 &&
           r.inlierRatio < rp.relativeInlierDrop * percentile(recentInliers_, 0.5);
}

void ScanMatcher::recover(const MapCall& call, const std::optional<PosePrior>& motion,
                          RegistrationResult& best, ScanStats& st, bool priorHeld)
{
    // Re-initialisation with a bounded budget: yaw offsets around the prediction (fast turns at
    // low scan rates put plain ICP 30-45 deg off) and the identity motion, each refined by a few
    // GICP iterations on a subset of the scan (scorePoints points, the wider scan-to-scan gate)
    // and scored there by one association pass; only the best is registered with the whole scan
    // (without the motion prior, which is in doubt) and replaces the result in hand if it scores
    // better on the same subset.
    const auto& rp = params_.recovery;
    std::vector<Eigen::Isometry3d> guesses;
    const int steps = rp.yawStepDeg > 0 ? int(std::floor(rp.maxYawDeg / rp.yawStepDeg + 1e-9)) : 0;
    guesses.push_back(call.priorPose);
    for (int k = 1; k <= steps; k++)
        for (int sgn : {1, -1})
            guesses.push_back(yawAbout(call.priorPose, sgn * k * rp.yawStepDeg * M_PI / 180));
    if (rp.tryIdentity) guesses.push_back(call.prevPose);
    RegistrationParams wide = gated(params_.scanToMap, call.leafSize, call.predicted);
    wide.maxCorrespondenceDistance = std::max(
        wide.maxCorrespondenceDistance, params_.scanToScan.registration.maxCorrespondenceDistance);
    if (wide.residual == ResidualType::ClassicGicp) wide.residual = ResidualType::NormalGicp;
    const PointCloud& cloud = call.scan.cloud();
    if (!cloud.hasNormals()) return;  // the hypotheses are registered with the normals
    const std::size_t stride = std::max<std::size_t>(1, cloud.size() / std::size_t(rp.scorePoints));
    subset_.clear();
    for (std::size_t i = 0; i < cloud.size(); i += stride)
    {
        subset_.push_back(cloud.x[i], cloud.y[i], cloud.z[i]);
        subset_.nx.push_back(cloud.nx[i]);
        subset_.ny.push_back(cloud.ny[i]);
        subset_.nz.push_back(cloud.nz[i]);
        if (cloud.hasTilt()) subset_.tilt.push_back(cloud.tilt[i]);
    }
    // The hypotheses' registrations on the subset are judged by score() alone.
    RegistrationParams converge = wide;
    converge.summarize = false;
    RegistrationParams quick = converge;
    quick.maxIterations = rp.hypothesisIterations;
    scored_.clear();
    for (const auto& g : guesses)
    {
        st.hypotheses++;
        const RegistrationResult h = registration_.align(subset_, call.target, g, quick);
        const Eigen::Isometry3d T = h.valid ? h.T : g;
        const double c = registration_.score(subset_, call.target, T, wide, 1).cost;
        if (c < 2.0) scored_.push_back({c, T});
    }
    if (scored_.empty()) return;
    // Coarse to fine: the best few hypotheses converge on the subset (an iteration there costs
    // about scorePoints / scan size of one on the whole scan) and are compared at their minima,
    // not after the few iterations that ranked them (RecoveryParams::convergedHypotheses; 1 by
    // default, see params/default.yaml); the winner's whole-scan registration below
    // starts next to its minimum and needs few iterations (`wide` has the stage's own limit).
    std::stable_sort(scored_.begin(), scored_.end(),
                     [](const auto& l, const auto& r) { return l.first < r.first; });
    Eigen::Isometry3d pick = scored_.front().second;
    double pickCost = 2.0;
    const std::size_t converging =
        std::min(scored_.size(), std::size_t(std::max(1, rp.convergedHypotheses)));
    for (std::size_t i = 0; i < converging; i++)
    {
        const RegistrationResult hc =
            registration_.align(subset_, call.target, scored_[i].second, converge);
        if (!hc.valid) continue;
        const double c = registration_.score(subset_, call.target, hc.T, wide, 1).cost;
        if (c <= scored_[i].first && c < pickCost)
        {
            pickCost = c;
            pick = hc.T;
        }
    }
    const auto usable = [&](const RegistrationResult& r)
    { return r.valid && plausibleStep(call.prevPose.inverse() * r.T, params_.scanToMap, call.dt); };
    const double current =
        usable(best) ? registration_.score(subset_, call.target, best.T, wide, 1).cost : 2.0;
    RegistrationResult fine = alignToMap(call, pick, std::nullopt);
    // The prior is in doubt where the surfaces observe the pose, not where they do not: there
    // (a tunnel axis) the recovered pose keeps the prior's value as every other result does.
    if (motion && params_.priors.holdUnobserved) holdUnobservedDirections(fine, *motion);
    if (!usable(fine)) return;
    // A prior the result in hand agreed with is evidence against a pose it rules out: in a
    // building of right angles a scan entering unmapped space (its inlier ratio falling) also
    // matches the map turned by 90 deg (Radish intel with wheel odometry: a 92 deg turn in 0.2 s
    // against the wheels' 0.7 deg, 40 sigma, accepted by the scores alone, and the rest of the run
    // mapped turned). Tested as a lidar-only step (`fine` had no prior). A constant-velocity
    // prediction that extrapolates a recovered step is no such evidence: that step re-initialised
    // the pose (a catch-up of what the scans before it missed, or an alias), so the velocity it
    // implies was never tracked (Radish ACES without odometry, scan 6302: a recovered -23 deg
    // turn predicted -23 deg again, the true pose 18 deg off it was vetoed, and the estimate spun
    // for 22 scans while the robot stood).
    const bool evidence = isSensorPrior(call.predicted.source) || !afterRecovery_;
    if (priorHeld && evidence && motion && !priorInnovation(fine, *motion, true).consistent)
    {
        st.recoveryVetoed = true;
        return;
    }
    // Both measures must prefer it: with a partial sweep (Hesai XT32M) a wrong pose can match more
    // of the subset while the whole scan's registration finds fewer inliers there.
    if (!usable(best) ||
        (fine.inlierRatio > best.inlierRatio &&
         registration_.score(subset_, call.target, fine.T, wide, 1).cost < current))
    {
        best = fine;
        st.recovered = true;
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
