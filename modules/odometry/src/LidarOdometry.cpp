#include <locus/common/Error.h>
#include <locus/odometry/LidarOdometry.h>
#include <mrpt/poses/CPose3D.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace locus
{
namespace
{
using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0)
{
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}
double angleOf(const Eigen::Isometry3d& T)
{
    return Eigen::AngleAxisd(T.linear()).angle();
}

Eigen::Isometry3d yawAbout(const Eigen::Isometry3d& T, double yaw)
{
    Eigen::Isometry3d out = T;
    out.linear() = T.linear() * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return out;
}

double median(std::deque<double> v)
{
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}
}  // namespace

LidarOdometry::LidarOdometry(const OdometryParams& params)
    : params_(params),
      preprocessor_(
          [&]
          {
              params.validate();
              ObservationProcessorParams p = params.preprocess;
              p.normals.threads = params.threads;
              return p;
          }()),
      registration_(params.threads),
      map_(makeLocalMap(params.map))
{
}

LidarOdometry::~LidarOdometry() = default;

bool LidarOdometry::process(const mrpt::obs::CObservation::Ptr& obs)
{
    if (!obs) return false;
    std::lock_guard<std::mutex> lk(mtx_);
    const auto t0 = Clock::now();
    bool isCloud = false;
    try
    {
        isCloud = preprocessor_.process(*obs, scan_);
    }
    catch (const std::exception& e)
    {
        // A scan the preprocessing cannot digest is skipped, never fatal.
        stats_ = ScanStats();
        stats_.index = scanCounter_++;
        stats_.stamp = mrpt::Clock::toDouble(obs->timestamp);
        stats_.skipped = true;
        stats_.skipReason = std::string("preprocessing failed: ") + e.what();
        skipped_++;
        return false;
    }
    if (!isCloud) return false;
    stats_ = ScanStats();
    stats_.msPreprocess = msSince(t0);
    const auto& ps = preprocessor_.lastStats();
    stats_.leafSize = ps.leaf_size;
    return processScanLocked(mrpt::Clock::toDouble(obs->timestamp), ps.points_in);
}

bool LidarOdometry::processBodyCloud(const PointCloud& body, double stamp,
                                     const Eigen::Vector3f& viewpoint)
{
    std::lock_guard<std::mutex> lk(mtx_);
    const auto t0 = Clock::now();
    stats_ = ScanStats();
    preprocessor_.processBodyCloud(body, viewpoint, scan_);
    stats_.msPreprocess = msSince(t0);
    stats_.leafSize = preprocessor_.lastStats().leaf_size;
    return processScanLocked(stamp, body.size());
}

bool LidarOdometry::plausibleStep(const Eigen::Isometry3d& d, const StageParams& s) const
{
    return d.translation().norm() <= s.maxTranslation && angleOf(d) <= s.maxRotation;
}

RegistrationParams LidarOdometry::gated(const StageParams& s) const
{
    RegistrationParams r = s.registration;
    r.maxCorrespondenceDistance =
        std::max(r.maxCorrespondenceDistance, s.gateLeafFactor * stats_.leafSize);
    return r;
}

RegistrationResult LidarOdometry::scanToMap(const Eigen::Isometry3d& guess)
{
    return registration_.align(scan_, *mapTarget_, guess, gated(params_.scanToMap));
}

bool LidarOdometry::looksWrong(const RegistrationResult& r) const
{
    if (!r.valid) return true;
    const auto& rp = params_.recovery;
    if (r.inlierRatio < rp.minInlierRatio) return true;
    if (recentInliers_.size() >= 3 &&
        r.inlierRatio < rp.relativeInlierDrop * median(recentInliers_))
        return true;
    return false;
}

void LidarOdometry::recover(const Eigen::Isometry3d& prevPose, const Eigen::Isometry3d& predicted,
                            RegistrationResult& best, ScanStats& st)
{
    // Multi-hypothesis re-initialisation: yaw offsets around the prediction (fast turns at low
    // scan rates put plain ICP 30-45 deg off), plus the identity motion. Each hypothesis is refined
    // scan-to-submap; the one with the most inliers wins.
    const auto& rp = params_.recovery;
    std::vector<Eigen::Isometry3d> guesses;
    const int steps = rp.yawStepDeg > 0 ? int(std::floor(rp.maxYawDeg / rp.yawStepDeg + 1e-9)) : 0;
    for (int k = 1; k <= steps; k++)
        for (int sgn : {1, -1})
            guesses.push_back(yawAbout(prevPose * predicted, sgn * k * rp.yawStepDeg * M_PI / 180));
    if (rp.tryIdentity) guesses.push_back(prevPose);
    RegistrationParams wide = params_.scanToMap.registration;
    wide.maxCorrespondenceDistance = std::max(
        wide.maxCorrespondenceDistance, params_.scanToScan.registration.maxCorrespondenceDistance);
    for (const auto& g : guesses)
    {
        st.hypotheses++;
        RegistrationResult coarse = registration_.align(scan_, *mapTarget_, g, wide);
        if (!coarse.valid) continue;
        RegistrationResult fine = scanToMap(coarse.T);
        if (fine.valid && (!best.valid || fine.inlierRatio > best.inlierRatio))
        {
            best = fine;
            st.recovered = true;
        }
    }
}

bool LidarOdometry::processScanLocked(double stamp, std::size_t rawPoints)
{
    const auto t0 = Clock::now();
    ScanStats& st = stats_;
    st.index = scanCounter_++;
    st.stamp = stamp;
    st.pointsIn = rawPoints;
    st.pointsFiltered = scan_.size();

    if (scan_.size() < static_cast<std::size_t>(params_.minPoints) || !std::isfinite(stamp))
    {
        st.skipped = true;
        st.skipReason = !std::isfinite(stamp)
                            ? "bad timestamp"
                            : "too few points (" + std::to_string(scan_.size()) + ")";
        skipped_++;
        return false;
    }
    if (havePrev_ && !(stamp > prevStamp_))
    {
        st.skipped = true;
        st.skipReason = "timestamp not after the previous scan";
        skipped_++;
        return false;
    }

    if (!havePrev_)
    {
        // First scan: it defines the world frame and always goes into the map (keyframe).
        const auto tm = Clock::now();
        transformCloud(scan_, pose_.linear(), pose_.translation(), worldScan_);
        map_->updateRobotPosition(pose_.translation());
        map_->insert(worldScan_);
        st.msMapUpdate = msSince(tm);
        st.keyframe = true;
        lastKeyframe_ = pose_;
    }
    else
    {
        const double dt = stamp - prevStamp_;
        Eigen::Isometry3d predicted = Eigen::Isometry3d::Identity();
        if (params_.motionModel == "constant_velocity" && motion_.valid())
        {
            predicted = motion_.predict(dt);
            st.prior = "constant_velocity";
        }
        const Eigen::Isometry3d prevPose = pose_;

        // Scan-to-scan GICP against the previous scan, seeded with the prior (LOCUS 2.0 step 7).
        Eigen::Isometry3d delta = predicted;
        if (params_.scanToScan.enabled)
        {
            const auto ts = Clock::now();
            const auto r =
                registration_.align(scan_, prevTarget_, predicted, params_.scanToScan.registration);
            st.msScanToScan = msSince(ts);
            st.s2sIterations = r.iterations;
            st.s2sCost = r.finalCost;
            if (r.valid && plausibleStep(r.T, params_.scanToScan))
                delta = r.T;
            else
                st.s2sRejected = true;
        }

        // Scan-to-submap GICP seeded with the scan-to-scan result (step 8).
        Eigen::Isometry3d newPose = prevPose * delta;
        if (params_.scanToMap.enabled)
        {
            const auto tm = Clock::now();
            mapTarget_ = map_->target();
            RegistrationResult r = scanToMap(newPose);
            if (params_.recovery.enabled && looksWrong(r))
            {
                const double firstInliers = r.valid ? r.inlierRatio : 0.0;
                recover(prevPose, predicted, r, st);
                if (r.valid && r.inlierRatio <= firstInliers) st.recovered = false;
            }
            st.msScanToMap = msSince(tm);
            st.s2mIterations = r.iterations;
            st.s2mCost = r.finalCost;
            st.s2mInlierRatio = r.inlierRatio;
            st.conditionNumber = r.conditionNumber;
            const Eigen::Isometry3d step = prevPose.inverse() * r.T;
            if (r.valid && plausibleStep(step, params_.scanToMap))
            {
                newPose = r.T;
                covariance_ = r.covariance;
                recentInliers_.push_back(r.inlierRatio);
                if (recentInliers_.size() > 15) recentInliers_.pop_front();
            }
            else
                st.s2mRejected = true;
        }
        pose_ = newPose;
        motion_.update(prevPose.inverse() * pose_, dt);

        // Keyframe decision (step 9) and map insertion.
        const Eigen::Isometry3d sinceKf = lastKeyframe_.inverse() * pose_;
        const auto tu = Clock::now();
        map_->updateRobotPosition(pose_.translation());
        if (sinceKf.translation().norm() > params_.keyframes.translation ||
            angleOf(sinceKf) > params_.keyframes.rotation)
        {
            transformCloud(scan_, pose_.linear(), pose_.translation(), worldScan_);
            map_->insert(worldScan_);
            lastKeyframe_ = pose_;
            st.keyframe = true;
        }
        st.msMapUpdate = msSince(tu);
    }

    // The current scan becomes the scan-to-scan target of the next one (normals kept).
    std::swap(prevScan_, scan_);
    prevTarget_.reset(prevScan_);
    havePrev_ = true;
    prevStamp_ = stamp;
    processed_++;
    st.mapPoints = map_->size();
    st.msTotal = st.msPreprocess + msSince(t0);
    return true;
}

StampedPose LidarOdometry::currentPose() const
{
    std::lock_guard<std::mutex> lk(mtx_);
    StampedPose p;
    p.t = prevStamp_;
    p.T = pose_;
    return p;
}

mrpt::poses::CPose3DPDFGaussian LidarOdometry::currentPosePdf() const
{
    std::lock_guard<std::mutex> lk(mtx_);
    mrpt::poses::CPose3DPDFGaussian pdf;
    pdf.mean = toCPose3D(pose_);
    // Registration covariance is over [t, phi] with R' = Exp(phi) R. MRPT orders x y z yaw pitch
    // roll; map the small world-frame rotation phi to yaw/pitch/roll increments numerically.
    const mrpt::poses::CPose3D base = pdf.mean;
    Eigen::Matrix<double, 6, 6> J = Eigen::Matrix<double, 6, 6>::Zero();
    J.topLeftCorner<3, 3>().setIdentity();
    const double h = 1e-6;
    for (int k = 0; k < 3; k++)
    {
        Eigen::Vector3d phi = Eigen::Vector3d::Zero();
        phi[k] = h;
        Eigen::Isometry3d T = pose_;
        T.linear() = Eigen::AngleAxisd(h, phi / h).toRotationMatrix() * pose_.linear();
        const mrpt::poses::CPose3D q = toCPose3D(T);
        J(3, 3 + k) = mrpt::math::wrapToPi(q.yaw() - base.yaw()) / h;
        J(4, 3 + k) = mrpt::math::wrapToPi(q.pitch() - base.pitch()) / h;
        J(5, 3 + k) = mrpt::math::wrapToPi(q.roll() - base.roll()) / h;
    }
    const Eigen::Matrix<double, 6, 6> C = J * covariance_ * J.transpose();
    for (int r = 0; r < 6; r++)
        for (int c = 0; c < 6; c++) pdf.cov(r, c) = C(r, c);
    return pdf;
}

ScanStats LidarOdometry::lastStats() const
{
    std::lock_guard<std::mutex> lk(mtx_);
    return stats_;
}

std::size_t LidarOdometry::scansProcessed() const
{
    std::lock_guard<std::mutex> lk(mtx_);
    return processed_;
}

std::size_t LidarOdometry::scansSkipped() const
{
    std::lock_guard<std::mutex> lk(mtx_);
    return skipped_;
}

PointCloud LidarOdometry::lastScan() const
{
    std::lock_guard<std::mutex> lk(mtx_);
    return prevScan_;
}

}  // namespace locus
