#include <locus/common/Timing.h>
#include <locus/odometry/LidarOdometry.h>
#include <locus/odometry/PosePdf.h>
#include <locus/preprocess/MotionCompensation.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace locus
{
namespace
{
const OdometryParams& validated(const OdometryParams& p)
{
    p.validate();
    return p;
}

ScanAssemblerParams assemblerParams(const OdometryParams& p)
{
    ScanAssemblerParams a;
    a.preprocess = p.preprocess;
    // The map's normal refinement compares the radii of the scan's and the map's neighbourhoods.
    if (p.map.refineNormalsK > 0) a.preprocess.normals.support_radius = true;
    a.bodyFilter = p.bodyFilter;
    a.lidars = p.lidars;
    a.deskew = p.deskew;
    return a;
}

/// The columns of a scan's stats row that come from preprocessing.
ScanStats statsOf(const Scan& scan)
{
    ScanStats st;
    st.stamp = scan.stamp;
    st.pointsIn = scan.rawPoints;
    st.pointsFiltered = scan.cloud.size();
    st.leafSize = scan.leafSize;
    st.lidars = scan.lidars;
    st.deskewed = scan.deskewed;
    return st;
}
/// The share of the registered step along the odometry's direction that the lidar determined:
/// 1 - posterior / prior variance there (0: the prediction alone; 1: no prior or the lidar alone).
double lidarShareAlong(const MotionPrediction& predicted, const Eigen::Isometry3d& prevPose,
                       const MapMatch& m)
{
    const double s = predicted.sigmaTranslation;
    const double d = predicted.rawOdometryTranslation.norm();
    if (!(s > 0) || !m.covariance) return 1.0;
    if (!(d > 0)) return 0.0;
    const Eigen::Vector3d u = prevPose.linear() * (predicted.rawOdometryTranslation / d);
    const double post = u.dot(m.covariance->topLeftCorner<3, 3>() * u);
    return std::min(1.0, std::max(0.0, 1.0 - post / (s * s)));
}
}  // namespace

LidarOdometry::LidarOdometry(const OdometryParams& params)
    : params_(validated(params)),
      assembler_(assemblerParams(params), params.threads),
      prior_(params.priors, params.motionModel),
      matcher_(params),
      map_(params.map, params.keyframes)
{
}

LidarOdometry::~LidarOdometry() = default;

LidarOdometry::CallbackStart LidarOdometry::callbackStart() const
{
    CallbackStart s;
    s.cpuMs = threadCpuMs();
    s.minorFaults = threadMinorFaults();
    return s;
}

bool LidarOdometry::skipLocked(ScanStats st, const std::string& why)
{
    st.index = scanCounter_++;
    st.skipped = true;
    st.skipReason = why;
    stats_ = std::move(st);
    skipped_++;
    return false;
}

bool LidarOdometry::process(const mrpt::obs::CObservation::Ptr& obs)
{
    if (!obs) return false;
    std::lock_guard<std::mutex> lk(mtx_);
    const CallbackStart start = callbackStart();
    // INVALID_TIMESTAMP (0 = year 1601) would otherwise define the clock with a 400-year step.
    const double stamp = obs->timestamp == INVALID_TIMESTAMP
                             ? std::numeric_limits<double>::quiet_NaN()
                             : mrpt::Clock::toDouble(obs->timestamp);
    if (prior_.add(*obs, stamp)) return false;  // IMU or odometry (LOCUS 2.0 step 6)
    std::string why;
    switch (assembler_.add(*obs, stamp, why))
    {
        case ScanAssembler::Intake::NotLidar:
        case ScanAssembler::Intake::Waiting:
            return false;
        case ScanAssembler::Intake::Unreadable:
        {
            ScanStats st;
            st.stamp = stamp;
            return skipLocked(st, why);
        }
        case ScanAssembler::Intake::CycleReady:
            break;
    }
    return processCycleLocked(start);
}

bool LidarOdometry::processBodyCloud(const PointCloud& body, double stamp,
                                     const Eigen::Vector3f& viewpoint)
{
    std::lock_guard<std::mutex> lk(mtx_);
    const CallbackStart start = callbackStart();
    assembler_.setCycle(body, stamp, viewpoint);
    return processCycleLocked(start);
}

bool LidarOdometry::flush()
{
    std::lock_guard<std::mutex> lk(mtx_);
    const CallbackStart start = callbackStart();
    return assembler_.flush() && processCycleLocked(start);
}

bool LidarOdometry::processCycleLocked(const CallbackStart& start)
{
    const double stamp = assembler_.cycleStamp();
    if (havePrev_ && !(stamp > prevScanStamp_))
    {
        ScanStats st;
        st.stamp = stamp;
        return skipLocked(st, "timestamp not after the previous scan");
    }
    // Steps 4-5: de-skew with the motion predicted for the sweep, voxel grid, normals.
    assembler_.finish(havePrev_ ? prior_.sweepMotion(prevStamp_, stamp) : std::nullopt, scan_);
    if (!std::isfinite(stamp)) return skipLocked(statsOf(scan_), "bad timestamp");
    if (scan_.cloud.size() < static_cast<std::size_t>(params_.minPoints))
        return skipLocked(statsOf(scan_),
                          "too few points (" + std::to_string(scan_.cloud.size()) + ")");
    matcher_.setPlanar(params_.planar == "true" ||
                       (params_.planar == "auto" && scan_.planarSensor));
    RegistrationSource source(scan_.cloud);
    ScanStats st = registerScanLocked(scan_, source, start);
    // The scan becomes the scan-to-scan target of the next one (normals kept).
    matcher_.keepAsPrevious(scan_.cloud, source, std::move(scan_.tree));
    havePrev_ = true;
    prevScanStamp_ = stamp;
    prevStamp_ = stamp + scan_.referenceOffset;
    T_ref_stamp_ =
        MotionCompensation::constantTwist(scan_.sweep.v, scan_.sweep.w, -scan_.referenceOffset);
    processed_++;
    st.mapPoints = map_.size();
    st.msTotal = msSince(start.wall);
    st.cpuMs = threadCpuMs() - start.cpuMs;
    st.minorFaults = std::size_t(std::max(0L, threadMinorFaults() - start.minorFaults));
    stats_ = std::move(st);
    return true;
}

ScanStats LidarOdometry::registerScanLocked(const Scan& scan, const RegistrationSource& source,
                                            const CallbackStart& start)
{
    ScanStats st = statsOf(scan);
    st.index = scanCounter_++;
    const double refStamp = scan.stamp + scan.referenceOffset;
    st.msPreprocess = msSince(start.wall);
    if (!havePrev_)
    {
        // The first scan defines the world frame and always goes into the map (keyframe).
        const auto tm = Clock::now();
        map_.start(scan.cloud, pose_);
        st.msMapUpdate = msSince(tm);
        st.keyframe = true;
    }
    else
    {
        // Step 6: the motion prior; 7: scan-to-scan GICP seeded with it; 8: scan-to-submap GICP
        // seeded with the scan-to-scan result; 9: keyframe decision and map insertion.
        // The reference is half a sweep after the scan's stamp: the odometry of that half sweep
        // may still be on its way (a stream ordered by stamps delivers it after the scan; a
        // single 10 Hz lidar stamped at its sweep start never had its odometry prior before).
        const MotionPrediction predicted =
            prior_.predict(prevStamp_, refStamp, scan.referenceOffset);
        st.prior = toString(predicted.source);
        const Eigen::Isometry3d prevPose = pose_;
        auto ts = Clock::now();
        const Eigen::Isometry3d delta = matcher_.scanToScan(source, scan.leafSize, predicted, st);
        if (params_.scanToScan.enabled) st.msScanToScan = msSince(ts);
        ts = Clock::now();
        auto target = map_.target();  // double_buffered: may wait for a rebuild (msMapWait)
        const double msMapWait = msSince(ts);
        const MapMatch m =
            matcher_.scanToMap(source, scan.leafSize, target, prevPose, prevPose * delta, predicted,
                               prior_.predictConstantVelocity(prevStamp_, refStamp),
                               prior_.gravityPrior(refStamp), st);
        target.reset();  // the snapshot is not held through the map update
        if (params_.scanToMap.enabled)
        {
            st.msScanToMap = msSince(ts);
            st.msMapWait = msMapWait;
        }
        pose_ = m.pose;
        if (m.covariance) covariance_ = *m.covariance;
        std::optional<Eigen::Isometry3d> velocityDelta;
        if (m.covariance && !m.rejected && !st.priorRejected && !st.recovered)
            velocityDelta = prior_.velocityStep(predicted, prevPose, pose_, *m.covariance);
        prior_.recordMotion(prevPose.inverse() * pose_, refStamp - prevStamp_, velocityDelta);
        if (!m.rejected && !st.priorRejected && !st.recovered)
            prior_.recordOdometryStep(predicted, prevPose.inverse() * pose_,
                                      lidarShareAlong(predicted, prevPose, m));
        st.odometryScale = prior_.odometryScale();
        const auto tm = Clock::now();
        st.keyframe = map_.update(scan.cloud, pose_, !m.rejected);
        st.msMapUpdate = msSince(tm);
    }
    prior_.anchorGravity(refStamp, pose_);
    return st;
}

std::vector<LidarHealthEvent> LidarOdometry::lidarEvents() const
{
    std::lock_guard<std::mutex> lk(mtx_);
    return assembler_.lidarEvents();
}

StampedPose LidarOdometry::currentPose() const
{
    std::lock_guard<std::mutex> lk(mtx_);
    StampedPose p;
    p.t = prevScanStamp_;
    p.T = pose_ * T_ref_stamp_;
    return p;
}

mrpt::poses::CPose3DPDFGaussian LidarOdometry::currentPosePdf() const
{
    std::lock_guard<std::mutex> lk(mtx_);
    return posePdfFromTangent(pose_ * T_ref_stamp_, covariance_);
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
    return matcher_.previousScan();
}

PointCloud LidarOdometry::lastScanAtStamp() const
{
    std::lock_guard<std::mutex> lk(mtx_);
    const Eigen::Isometry3d T_stamp_ref = T_ref_stamp_.inverse();
    PointCloud out;
    transformCloud(matcher_.previousScan(), T_stamp_ref.rotation(), T_stamp_ref.translation(), out);
    return out;
}

}  // namespace locus
