#include <locus/common/Error.h>
#include <locus/maps/MapSnapshot.h>
#include <locus/odometry/LidarOdometry.h>
#include <locus/preprocess/NormalEstimator.h>
#include <locus/registration/GicpCovariance.h>
#include <mrpt/obs/CObservationIMU.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CObservationRobotPose.h>
#include <mrpt/poses/CPose3D.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>

namespace locus
{
namespace
{
using Clock = std::chrono::steady_clock;
double threadCpuMs()
{
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return 1e3 * double(ts.tv_sec) + 1e-6 * double(ts.tv_nsec);
}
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
      rangeFilter_(params.preprocess.range),
      bodyFilter_(params.bodyFilter),
      merger_(params.lidars),
      deskew_(params.deskew.bins),
      priors_(params.priors),
      registration_(params.threads),
      map_(makeLocalMap(params.map))
{
}

LidarOdometry::~LidarOdometry() = default;

bool LidarOdometry::skipLocked(double stamp, const std::string& why)
{
    stats_ = ScanStats();
    stats_.index = scanCounter_++;
    stats_.stamp = stamp;
    stats_.skipped = true;
    stats_.skipReason = why;
    skipped_++;
    return false;
}

bool LidarOdometry::process(const mrpt::obs::CObservation::Ptr& obs)
{
    if (!obs) return false;
    std::lock_guard<std::mutex> lk(mtx_);
    callbackStart_ = Clock::now();
    callbackCpuStart_ = threadCpuMs();
    // INVALID_TIMESTAMP (0 = year 1601) would otherwise define the clock with a 400-year step.
    const double stamp = obs->timestamp == INVALID_TIMESTAMP
                             ? std::numeric_limits<double>::quiet_NaN()
                             : mrpt::Clock::toDouble(obs->timestamp);

    // Sensor priors (LOCUS 2.0 step 6); a prior without a valid time is useless.
    if (const auto* imu = dynamic_cast<const mrpt::obs::CObservationIMU*>(obs.get()))
    {
        if (!imu->has(mrpt::obs::IMU_WX) || !imu->has(mrpt::obs::IMU_WY) ||
            !imu->has(mrpt::obs::IMU_WZ))
            return false;
        mrpt::poses::CPose3D imuPose;
        imu->getSensorPose(imuPose);
        const Eigen::Matrix3d Rbi = toIsometry(imuPose).linear();  // IMU in the body frame
        const Eigen::Vector3d w =
            Rbi * Eigen::Vector3d(imu->get(mrpt::obs::IMU_WX), imu->get(mrpt::obs::IMU_WY),
                                  imu->get(mrpt::obs::IMU_WZ));
        if (imu->has(mrpt::obs::IMU_ORI_QUAT_W))
        {
            const Eigen::Quaterniond qwi(
                imu->get(mrpt::obs::IMU_ORI_QUAT_W), imu->get(mrpt::obs::IMU_ORI_QUAT_X),
                imu->get(mrpt::obs::IMU_ORI_QUAT_Y), imu->get(mrpt::obs::IMU_ORI_QUAT_Z));
            // R_world_body = R_world_imu R_body_imu^T
            const Eigen::Quaterniond qwb(qwi.normalized().toRotationMatrix() * Rbi.transpose());
            priors_.addImu(stamp, w, &qwb);
        }
        else
            priors_.addImu(stamp, w, nullptr);
        return false;
    }
    if (const auto* rp = dynamic_cast<const mrpt::obs::CObservationRobotPose*>(obs.get()))
    {
        priors_.addOdometry(stamp, toIsometry(rp->pose.mean));
        return false;
    }
    if (const auto* od = dynamic_cast<const mrpt::obs::CObservationOdometry*>(obs.get()))
    {
        priors_.addOdometry(stamp, toIsometry(mrpt::poses::CPose3D(od->odometry)));
        return false;
    }

    // Lidar: sensor-frame points -> range filter -> body frame -> body filter -> merger.
    bool isCloud = false;
    try
    {
        isCloud = ObservationProcessor::extractSensorPoints(*obs, sensorPoints_);
    }
    catch (const std::exception& e)
    {
        return skipLocked(stamp, std::string("cannot read the points: ") + e.what());
    }
    if (!isCloud) return false;
    if (!std::isfinite(stamp)) return skipLocked(stamp, "bad timestamp");
    const std::size_t raw = sensorPoints_.size();
    rangeFilter_.filter(sensorPoints_);
    mrpt::poses::CPose3D sensorPose;
    obs->getSensorPose(sensorPose);
    const Eigen::Isometry3d Tbs = toIsometry(sensorPose);
    transformCloud(sensorPoints_, Tbs.linear(), Tbs.translation(), bodyPoints_);
    bodyFilter_.filter(bodyPoints_);
    pendingRawPoints_ += raw;
    if (!merger_.add(obs->sensorLabel, stamp, bodyPoints_, Tbs.translation().cast<float>(),
                     merged_))
        return false;
    const std::size_t rawInScan = pendingRawPoints_;
    pendingRawPoints_ = 0;
    return processMergedLocked(merged_, rawInScan);
}

bool LidarOdometry::flush()
{
    std::lock_guard<std::mutex> lk(mtx_);
    callbackStart_ = Clock::now();
    callbackCpuStart_ = threadCpuMs();
    if (!merger_.flush(merged_)) return false;
    const std::size_t raw = pendingRawPoints_;
    pendingRawPoints_ = 0;
    return processMergedLocked(merged_, raw);
}

std::vector<LidarHealthEvent> LidarOdometry::lidarEvents() const
{
    std::lock_guard<std::mutex> lk(mtx_);
    return merger_.events();
}

bool LidarOdometry::processMergedLocked(MergedScan& m, std::size_t rawPoints)
{
    const auto t0 = callbackStart_;
    if (havePrev_ && !(m.stamp > prevStamp_))
        return skipLocked(m.stamp, "timestamp not after the previous scan");
    // Motion-distortion correction: each point back to the body frame at the scan stamp, with the
    // motion PREDICTED for this sweep (odometry > IMU rotation > constant velocity, the same prior
    // the registration starts from). Deskewing with the lidar's own last estimate instead feeds
    // pose errors back through the velocity (an error e becomes e/dt of velocity) and oscillates.
    bool deskewed = false;
    if (params_.deskew.enabled && m.body.hasTime() && havePrev_ && m.stamp > prevStamp_)
    {
        PriorSource src = PriorSource::None;
        const Eigen::Isometry3d pred = predictLocked(m.stamp, src);
        if (src != PriorSource::None)
        {
            const Eigen::Matrix<double, 6, 1> xi = logSE3(pred) / (m.stamp - prevStamp_);
            const Eigen::Vector3d v = xi.head<3>();
            Eigen::Vector3d w = xi.tail<3>();
            priors_.angularVelocity(m.stamp, w);  // the IMU rate, when fresh, is the best rate
            deskewed = deskew_.apply(
                m.body, [&](double t) { return MotionCompensation::constantTwist(v, w, t); });
        }
    }
    stats_ = ScanStats();
    preprocessor_.processBodyCloud(m.body, m.viewpoint, scan_);
    stats_.msPreprocess = msSince(t0);
    stats_.leafSize = preprocessor_.lastStats().leaf_size;
    stats_.lidars = m.lidars.size();
    stats_.deskewed = deskewed;
    return processScanLocked(m.stamp, rawPoints);
}

bool LidarOdometry::processBodyCloud(const PointCloud& body, double stamp,
                                     const Eigen::Vector3f& viewpoint)
{
    std::lock_guard<std::mutex> lk(mtx_);
    callbackStart_ = Clock::now();
    callbackCpuStart_ = threadCpuMs();
    merged_.body = body;
    merged_.stamp = stamp;
    merged_.viewpoint = viewpoint;
    merged_.lidars = {"body"};
    return processMergedLocked(merged_, body.size());
}

Eigen::Isometry3d LidarOdometry::predictLocked(double stamp, PriorSource& src) const
{
    // Priority: odometry > IMU rotation (+ model translation) > constant velocity > none. A failed
    // lookup falls through to the next source; the scan is never skipped for it.
    const double dt = stamp - prevStamp_;
    Eigen::Isometry3d cv = Eigen::Isometry3d::Identity();
    const bool haveCv = params_.motionModel == "constant_velocity" && motion_.valid();
    if (haveCv) cv = motion_.predict(dt);
    Eigen::Isometry3d d;
    if (priors_.odometryDelta(prevStamp_, stamp, d))
    {
        src = PriorSource::Odometry;
        return d;
    }
    Eigen::Matrix3d R;
    if (priors_.imuRotation(prevStamp_, stamp, R))
    {
        src = PriorSource::Imu;
        cv.linear() = R;
        return cv;
    }
    src = haveCv ? PriorSource::ConstantVelocity : PriorSource::None;
    return cv;
}

bool LidarOdometry::plausibleStep(const Eigen::Isometry3d& d, const StageParams& s) const
{
    return d.translation().norm() <= s.maxTranslation && angleOf(d) <= s.maxRotation;
}

std::shared_ptr<const RegistrationTarget> LidarOdometry::classicMapTarget(
    const std::shared_ptr<const RegistrationTarget>& snap)
{
    // Classic GICP needs the covariance of every map point from its map neighbourhood; they are
    // recomputed whenever the map snapshot changes (as a GICP whose target is replaced does).
    if (snap.get() == classicMapBase_.get() && classicMapTarget_) return classicMapTarget_;
    classicMapBase_ = snap;
    const auto* ms = dynamic_cast<const MapSnapshot*>(snap.get());
    if (!ms)
    {
        classicMapTarget_ = snap;  // other map types: covariances from the normals
        return snap;
    }
    std::vector<Eigen::Matrix3d> covs;
    if (!ms->cloud().empty())
    {
        KdTree tree(&ms->cloud());
        computeNeighbourhoodCovariances(ms->cloud(), tree, params_.preprocess.normals.k, covs,
                                        params_.threads);
        for (auto& C : covs)
            C = regularizeCovariance(C, params_.scanToMap.registration.covarianceEpsilon);
    }
    classicMapTarget_ = std::make_shared<TargetWithCovariances>(snap, std::move(covs));
    return classicMapTarget_;
}

int LidarOdometry::remapDegenerate(const RegistrationResult& r, const Eigen::Isometry3d& prior,
                                   Eigen::Isometry3d& pose)
{
    // Solution remapping (Zhang et al. 2016) on the translation: along eigen-directions of the
    // point-to-plane observability (target-normal scatter) that are too weak (tunnel axis), keep
    // the prior's position.
    const Eigen::Vector3d lambda = r.normalScatterEigenvalues;
    const Eigen::Matrix3d& V = r.normalScatterEigenvectors;
    const double lmax = lambda(2);
    if (!(lmax > 0)) return 0;
    int weak = 0;
    Eigen::Vector3d d = pose.translation() - prior.translation();
    for (int k = 0; k < 3; k++)
    {
        if (lambda(k) * params_.degeneracy.conditionThreshold >= lmax) continue;
        const Eigen::Vector3d u = V.col(k);
        d -= u.dot(d) * u;
        // that direction's uncertainty is now the prior's: inflate it
        covariance_.topLeftCorner<3, 3>() += 1e-2 * u * u.transpose();
        weak++;
    }
    if (weak) pose.translation() = prior.translation() + d;
    return weak;
}

RegistrationParams LidarOdometry::gated(const StageParams& s) const
{
    RegistrationParams r = s.registration;
    r.maxCorrespondenceDistance =
        std::max(r.maxCorrespondenceDistance, s.gateLeafFactor * stats_.leafSize);
    return r;
}

RegistrationParams LidarOdometry::withPrior(const StageParams& s,
                                            const Eigen::Isometry3d* prior) const
{
    RegistrationParams r = gated(s);
    if (prior && s.priorSigmaTranslation > 0 && s.priorSigmaRotation > 0)
    {
        r.hasPrior = true;
        r.prior = *prior;
        r.priorSigmaTranslation = s.priorSigmaTranslation;
        r.priorSigmaRotation = s.priorSigmaRotation;
    }
    return r;
}

RegistrationResult LidarOdometry::scanToMap(const Eigen::Isometry3d& guess,
                                            const Eigen::Isometry3d* prior)
{
    const bool classic = params_.scanToMap.registration.residual == ResidualType::ClassicGicp;
    RegistrationParams rp = withPrior(params_.scanToMap, prior);
    Eigen::Vector3d upBody;
    if (params_.priors.gravitySigma > 0 && haveUpWorld_ && priors_.upInBody(stats_.stamp, upBody))
    {
        rp.hasGravity = true;
        rp.upTarget = upWorld_;
        rp.upSource = upBody;
        rp.gravitySigma = params_.priors.gravitySigma;
    }
    return registration_.align(scan_, *mapTarget_, guess, rp, classic ? &scanCovs_ : nullptr);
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
        RegistrationResult coarse =
            registration_.align(scan_, *mapTarget_, g, wide,
                                wide.residual == ResidualType::ClassicGicp ? &scanCovs_ : nullptr);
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

    // Classic GICP (Segal et al.): covariances from the k neighbours of every scan point,
    // recomputed for each scan (what GICP-from-normals avoids, LOCUS 2.0 Sec. III-B). The previous
    // scan keeps its covariances as the scan-to-scan target's.
    const bool classic = params_.scanToScan.registration.residual == ResidualType::ClassicGicp ||
                         params_.scanToMap.registration.residual == ResidualType::ClassicGicp;
    if (classic)
    {
        classicTree_.build(&scan_);
        computeNeighbourhoodCovariances(scan_, classicTree_, params_.preprocess.normals.k,
                                        scanCovs_, params_.threads);
        for (auto& C : scanCovs_)
            C = regularizeCovariance(C, params_.scanToScan.registration.covarianceEpsilon);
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
        PriorSource src = PriorSource::None;
        const Eigen::Isometry3d predicted = predictLocked(stamp, src);
        st.prior = toString(src);
        const Eigen::Isometry3d prevPose = pose_;

        // Scan-to-scan GICP against the previous scan, seeded with the prior (LOCUS 2.0 step 7).
        Eigen::Isometry3d delta = predicted;
        if (params_.scanToScan.enabled)
        {
            const auto ts = Clock::now();
            const bool odom = src == PriorSource::Odometry;
            const auto r =
                registration_.align(scan_, prevTarget_, predicted,
                                    withPrior(params_.scanToScan, odom ? &predicted : nullptr),
                                    classic ? &scanCovs_ : nullptr);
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
            if (params_.scanToMap.registration.residual == ResidualType::ClassicGicp)
                mapTarget_ = classicMapTarget(mapTarget_);
            const Eigen::Isometry3d priorPose = prevPose * predicted;
            RegistrationResult r =
                scanToMap(newPose, src == PriorSource::Odometry ? &priorPose : nullptr);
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
            st.conditionNumber =
                r.normalScatterEigenvalues(2) / std::max(r.normalScatterEigenvalues(0), 1e-12);
            const Eigen::Isometry3d step = prevPose.inverse() * r.T;
            if (r.valid && plausibleStep(step, params_.scanToMap))
            {
                newPose = r.T;
                covariance_ = r.covariance;
                if (params_.degeneracy.enabled)
                    st.degenerateDirections = remapDegenerate(r, prevPose * predicted, newPose);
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
        // A scan whose scan-to-submap registration failed keeps the prior's pose but never
        // enters the map: garbage (a blinded or corrupted sweep) must not poison the re-acquisition
        // of the next scans.
        if (!st.s2mRejected && (sinceKf.translation().norm() > params_.keyframes.translation ||
                                angleOf(sinceKf) > params_.keyframes.rotation))
        {
            transformCloud(scan_, pose_.linear(), pose_.translation(), worldScan_);
            map_->insert(worldScan_);
            lastKeyframe_ = pose_;
            st.keyframe = true;
        }
        st.msMapUpdate = msSince(tu);
    }

    // Gravity prior: "up" in the world frame from the first scan with an IMU orientation.
    if (!haveUpWorld_ && params_.priors.gravitySigma > 0)
    {
        Eigen::Vector3d upBody;
        if (priors_.upInBody(stamp, upBody))
        {
            upWorld_ = (pose_.linear() * upBody).normalized();
            haveUpWorld_ = true;
        }
    }

    // The current scan becomes the scan-to-scan target of the next one (normals kept).
    std::swap(prevScan_, scan_);
    prevTarget_.reset(prevScan_);
    if (classic) prevTarget_.setCovariances(scanCovs_);
    havePrev_ = true;
    prevStamp_ = stamp;
    processed_++;
    st.mapPoints = map_->size();
    st.msTotal = st.msPreprocess + msSince(t0);
    st.cpuMs = threadCpuMs() - callbackCpuStart_;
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
