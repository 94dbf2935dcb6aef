#include <locus/common/Error.h>
#include <locus/common/Timing.h>
#include <locus/common/Trajectory.h>
#include <locus/preprocess/ObservationProcessor.h>
#include <mrpt/maps/CPointsMapXYZI.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/obs/CObservation3DRangeScan.h>
#include <mrpt/obs/CObservation3DRangeScan_project3D_impl.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/obs/CObservationRotatingScan.h>
#include <mrpt/obs/CObservationVelodyneScan.h>
#include <mrpt/poses/CPose3D.h>
#include <mrpt/system/datetime.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace locus
{
namespace
{
using Clock = MonotonicClock;

template <class V>
void copyXYZ(const V& xs, const V& ys, const V& zs, std::size_t n, PointCloud& out)
{
    out.x.assign(xs.begin(), xs.begin() + std::ptrdiff_t(n));
    out.y.assign(ys.begin(), ys.begin() + std::ptrdiff_t(n));
    out.z.assign(zs.begin(), zs.begin() + std::ptrdiff_t(n));
}

bool extractPointCloud(const mrpt::obs::CObservationPointCloud& obs, PointCloud& out)
{
    const bool loadedHere = obs.isExternallyStored() && !obs.pointcloud;
    if (obs.isExternallyStored()) obs.load();
    if (obs.pointcloud)
    {
        const mrpt::maps::CPointsMap& m = *obs.pointcloud;
        const std::size_t n = m.size();
        copyXYZ(m.getPointsBufferRef_x(), m.getPointsBufferRef_y(), m.getPointsBufferRef_z(), n,
                out);
        if (const auto* xyzi = dynamic_cast<const mrpt::maps::CPointsMapXYZI*>(&m))
        {
            const auto& in = xyzi->getPointsBufferRef_intensity();
            if (in.size() == n) out.intensity.assign(in.begin(), in.end());
        }
    }
    if (loadedHere) obs.unload();
    return true;
}

/// Receives the points generated from raw Velodyne packets directly into a PointCloud.
// MRPT's wrapper base has a non-virtual destructor; this sink is never deleted through a base
// pointer.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnon-virtual-dtor"
struct VelodyneToCloud final : mrpt::obs::CObservationVelodyneScan::PointCloudStorageWrapper
{
    PointCloud* out = nullptr;
    mrpt::system::TTimeStamp t0;
    bool withTime = false;
    void reserve(std::size_t n) override
    {
        out->reserve(n);
        out->intensity.reserve(n);
        if (withTime) out->time.reserve(n);
    }
    void add_point(float px, float py, float pz, uint8_t intensity,
                   const mrpt::system::TTimeStamp& t, const float /*azimuth*/,
                   uint16_t /*laser_id*/) override
    {
        out->push_back(px, py, pz);
        out->intensity.push_back(float(intensity));
        if (withTime) out->time.push_back(float(mrpt::system::timeDifference(t0, t)));
    }
};
#pragma GCC diagnostic pop

bool extractVelodyne(const mrpt::obs::CObservationVelodyneScan& obs, PointCloud& out)
{
    const bool validStamp = obs.timestamp != INVALID_TIMESTAMP;
    const auto& pc = obs.point_cloud;
    if (pc.size() > 0)
    {
        const std::size_t n = pc.size();
        copyXYZ(pc.x, pc.y, pc.z, n, out);
        if (pc.intensity.size() == n)
            out.intensity.assign(pc.intensity.begin(), pc.intensity.end());
        if (validStamp && pc.timestamp.size() == n)
        {
            out.time.resize(n);
            for (std::size_t i = 0; i < n; i++)
                out.time[i] = float(mrpt::system::timeDifference(obs.timestamp, pc.timestamp[i]));
        }
        return true;
    }
    if (obs.scan_packets.empty()) return true;
    // generatePointCloud() is non-const in MRPT 2.5.8: decode on a reused per-thread copy so the
    // caller's observation stays untouched. No range limits here (RangeFilter does it); the
    // sensor's own minRange/maxRange still apply inside MRPT.
    thread_local mrpt::obs::CObservationVelodyneScan scratch;
    scratch = obs;
    scratch.point_cloud.clear();
    mrpt::obs::CObservationVelodyneScan::TGeneratePointCloudParameters gp;
    gp.minDistance = 0.0f;
    gp.maxDistance = std::numeric_limits<float>::max();
    gp.generatePerPointTimestamp = validStamp;
    VelodyneToCloud sink;
    sink.out = &out;
    sink.t0 = obs.timestamp;
    sink.withTime = validStamp;
    scratch.generatePointCloud(sink, gp);
    if (!out.time.empty() && out.time.size() != out.size()) out.time.clear();
    return true;
}

bool extract3DRangeScan(const mrpt::obs::CObservation3DRangeScan& obs, PointCloud& out)
{
    obs.load();  // externally stored points / range images
    if (obs.hasPoints3D)
    {
        const std::size_t n =
            std::min({obs.points3D_x.size(), obs.points3D_y.size(), obs.points3D_z.size()});
        copyXYZ(obs.points3D_x, obs.points3D_y, obs.points3D_z, n, out);
        return true;
    }
    if (!obs.hasRangeImage || obs.rangeImage.rows() == 0 || obs.rangeImage.cols() == 0) return true;
    // unprojectInto() takes a non-const observation (it fills caches): use a per-thread copy.
    thread_local mrpt::obs::CObservation3DRangeScan scratch;
    thread_local mrpt::maps::CSimplePointsMap pts;
    scratch = obs;
    pts.clear();
    mrpt::obs::T3DPointsProjectionParams pp;
    pp.takeIntoAccountSensorPoseOnRobot = false;  // sensor frame
    scratch.unprojectInto(pts, pp);
    copyXYZ(pts.getPointsBufferRef_x(), pts.getPointsBufferRef_y(), pts.getPointsBufferRef_z(),
            pts.size(), out);
    return true;
}

/// Valid rays at getScanAngle(i) in the sensor's XY plane, or over `aperture` rad (> 0) spread
/// like getScanAngle (rays at +-aperture/2, in the scan's direction).
bool extract2DRangeScan(const mrpt::obs::CObservation2DRangeScan& obs, PointCloud& out,
                        double aperture = 0)
{
    const std::size_t n = obs.getScanSize();
    const bool withI = obs.hasIntensity();
    // The byte of `rightToLeft`, not the bool: a corrupted rawlog deserialises any byte into it
    // (MRPT reads it raw), and loading a bool that is neither 0 nor 1 is undefined behaviour.
    unsigned char rightToLeft = 0;
    std::memcpy(&rightToLeft, &obs.rightToLeft, 1);
    const double dir = rightToLeft != 0 ? 1.0 : -1.0;
    for (std::size_t i = 0; i < n; i++)
    {
        if (!obs.getScanRangeValidity(i)) continue;
        const double a = aperture > 0
                             ? dir * (-0.5 * aperture + aperture * double(i) /
                                                            double(std::max<std::size_t>(n - 1, 1)))
                             : obs.getScanAngle(i);
        const double r = obs.getScanRange(i);
        out.push_back(float(r * std::cos(a)), float(r * std::sin(a)), 0.0f);
        if (withI) out.intensity.push_back(float(obs.getScanIntensity(i)));
    }
    return true;
}

/// Elevation (degrees) of each row of a CObservationRotatingScan: MRPT 2.5.8 stores no
/// calibration in it, and its fromVelodyne() fills row = laser id. Laser-id tables from the
/// Velodyne VLP-16 and HDL-32E manuals; one row is a planar scanner (fromScan2D). Empty: unknown.
std::vector<double> rotatingScanElevationsDeg(const mrpt::obs::CObservationRotatingScan& obs)
{
    if (obs.rowCount == 1) return {0.0};
    const std::string& m = obs.lidarModel;
    if (obs.rowCount == 16 && (m == "VLP-16" || m == "VLP16"))
        return {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15};
    if (obs.rowCount == 32 && (m == "HDL-32E" || m == "HDL32"))
    {
        // Laser ids alternate between the lower (-30.67 deg up) and upper (-9.33 deg up) fans,
        // 4/3 deg apart.
        std::vector<double> e(32);
        for (int i = 0; i < 32; i++)
            e[std::size_t(i)] = (i % 2 == 0 ? -30.67 : -9.33) + (i / 2) * (4.0 / 3.0);
        return e;
    }
    return {};
}

/// Range image -> points; 0 = no return. Column c is fired at sweepDuration * c / N after the
/// timestamp, at azimuth startAzimuth + azimuthSpan * c / N, N = columnCount, counter-clockwise
/// from the sensor's x axis as the class documents (what fromScan2D writes). MRPT 2.5.8's
/// fromVelodyne (the only writer of the models "VLP-16" / "HDL-32E") differs, verified on decoded
/// packets (tests/simulation): it sizes the image columnCount = 384 x packets but fills only
/// columnCount / rowCount columns, and its azimuth is Velodyne's, clockwise. Both are undone here.
bool extractRotatingScan(const mrpt::obs::CObservationRotatingScan& obs, PointCloud& out)
{
    const std::size_t rows = obs.rangeImage.rows(), cols = obs.rangeImage.cols();
    if (rows == 0 || cols == 0) return true;
    if (rows != obs.rowCount || cols != obs.columnCount)
        throw Error("range image is " + std::to_string(rows) + "x" + std::to_string(cols) +
                    " but rowCount x columnCount is " + std::to_string(obs.rowCount) + "x" +
                    std::to_string(obs.columnCount));
    const std::vector<double> elev = rotatingScanElevationsDeg(obs);
    if (elev.size() != rows)
        throw Error("lidarModel '" + obs.lidarModel + "' with " + std::to_string(rows) +
                    " rows: MRPT 2.5.8 keeps no elevation angles in CObservationRotatingScan "
                    "and the model is not one of VLP-16, HDL-32E or a single-row scanner");
    const bool fromVelodyne = rows > 1;  // the multi-row models known here come from it
    const double n = fromVelodyne ? double(cols / rows) : double(cols);
    const double turn = fromVelodyne ? -1.0 : 1.0;  // Velodyne's azimuth grows clockwise
    const bool withI = obs.intensityImage.rows() == obs.rangeImage.rows() &&
                       obs.intensityImage.cols() == obs.rangeImage.cols();
    const bool withT = obs.sweepDuration > 0 && std::isfinite(obs.sweepDuration);
    out.reserve(rows * cols);
    for (std::size_t c = 0; c < cols; c++)
    {
        const double f = double(c) / n;
        const double az = obs.startAzimuth + obs.azimuthSpan * f;
        const double ca = std::cos(az), sa = turn * std::sin(az);
        for (std::size_t r = 0; r < rows; r++)
        {
            const auto raw = obs.rangeImage(int(r), int(c));
            if (raw == 0) continue;
            const double d = raw * obs.rangeResolution;
            const double el = elev[r] * M_PI / 180.0;
            const double xy = d * std::cos(el);
            out.push_back(float(xy * ca), float(xy * sa), float(d * std::sin(el)));
            if (withI) out.intensity.push_back(float(obs.intensityImage(int(r), int(c))));
            if (withT) out.time.push_back(float(obs.sweepDuration * f));
        }
    }
    return true;
}

bool extractAny(const mrpt::obs::CObservation& obs, PointCloud& sensorFrame)
{
    sensorFrame.clear();
    if (const auto* pc = dynamic_cast<const mrpt::obs::CObservationPointCloud*>(&obs))
        return extractPointCloud(*pc, sensorFrame);
    if (const auto* v = dynamic_cast<const mrpt::obs::CObservationVelodyneScan*>(&obs))
        return extractVelodyne(*v, sensorFrame);
    if (const auto* r3 = dynamic_cast<const mrpt::obs::CObservation3DRangeScan*>(&obs))
        return extract3DRangeScan(*r3, sensorFrame);
    if (const auto* r2 = dynamic_cast<const mrpt::obs::CObservation2DRangeScan*>(&obs))
        return extract2DRangeScan(*r2, sensorFrame);
    if (const auto* rs = dynamic_cast<const mrpt::obs::CObservationRotatingScan*>(&obs))
        return extractRotatingScan(*rs, sensorFrame);
    return false;
}
}  // namespace

ObservationProcessor::ObservationProcessor(const ObservationProcessorParams& params)
    : params_(params),
      range_(params.range),
      voxel_(params.voxel),
      normals_(params.normals),
      planarNormals_(
          [&]
          {
              NormalEstimatorParams p = params.normals;
              p.k = params.normals_k_2d;
              p.planar = true;
              return p;
          }())
{
}

bool ObservationProcessor::isPlanarScanner(const mrpt::obs::CObservation& obs)
{
    if (dynamic_cast<const mrpt::obs::CObservation2DRangeScan*>(&obs)) return true;
    const auto* rs = dynamic_cast<const mrpt::obs::CObservationRotatingScan*>(&obs);
    return rs && rs->rowCount == 1;
}

bool ObservationProcessor::carriesPoints(const mrpt::obs::CObservation& obs)
{
    return dynamic_cast<const mrpt::obs::CObservationPointCloud*>(&obs) ||
           dynamic_cast<const mrpt::obs::CObservationVelodyneScan*>(&obs) ||
           dynamic_cast<const mrpt::obs::CObservation3DRangeScan*>(&obs) ||
           dynamic_cast<const mrpt::obs::CObservation2DRangeScan*>(&obs) ||
           dynamic_cast<const mrpt::obs::CObservationRotatingScan*>(&obs);
}

bool ObservationProcessor::extractSensorPoints(const mrpt::obs::CObservation& obs,
                                               PointCloud& sensorFrame)
{
    try
    {
        return extractAny(obs, sensorFrame);
    }
    catch (const std::exception& e)
    {
        // MRPT errors (e.g. a missing externally stored file) are multi-line with a backtrace:
        // keep the "Message:" line (or the first line), name the observation class and label.
        sensorFrame.clear();
        const std::string what = oneLine(e.what());
        throw Error(std::string("ObservationProcessor: cannot extract points from ") +
                    obs.GetRuntimeClass()->className + " '" + obs.sensorLabel + "': " + what);
    }
}

bool ObservationProcessor::process(const mrpt::obs::CObservation& obs, PointCloud& outBody)
{
    const auto t0 = Clock::now();
    Eigen::Vector3f sensorOrigin;
    treeOwner_ = TreeOwner::None;
    if (!toBody(obs, sensor_, sensorOrigin))
    {
        outBody.clear();
        stats_.t_total_ms = msSince(t0);
        return false;
    }
    bodySteps(sensor_, sensorOrigin, outBody, isPlanarScanner(obs));
    stats_.t_total_ms = msSince(t0);
    return true;
}

bool ObservationProcessor::toBody(const mrpt::obs::CObservation& obs, PointCloud& body,
                                  Eigen::Vector3f& sensorOrigin)
{
    const auto t0 = Clock::now();
    stats_ = PreprocessStats();
    body.clear();
    if (!extractSensorPoints(obs, sensor_))
    {
        stats_.t_total_ms = msSince(t0);
        return false;
    }
    if (const auto* r2 = dynamic_cast<const mrpt::obs::CObservation2DRangeScan*>(&obs);
        r2 && params_.laser_2d_aperture_deg > 0)
    {
        sensor_.clear();
        extract2DRangeScan(*r2, sensor_, params_.laser_2d_aperture_deg * M_PI / 180.0);
    }
    sensor_.checkConsistent();
    stats_.points_in = sensor_.size();
    stats_.t_extract_ms = msSince(t0);

    // The range is measured from the sensor origin: filter before the extrinsic transform.
    auto t = Clock::now();
    stats_.after_range = range_.filter(sensor_);
    stats_.t_range_ms = msSince(t);

    t = Clock::now();
    mrpt::poses::CPose3D sensorPose;
    obs.getSensorPose(sensorPose);
    const Eigen::Isometry3d Tbs = toIsometry(sensorPose);
    transformCloud(sensor_, Tbs.linear(), Tbs.translation(), body);
    sensorOrigin = Tbs.translation().cast<float>();
    stats_.t_transform_ms = msSince(t);
    stats_.t_total_ms = msSince(t0);
    return true;
}

void ObservationProcessor::processBodyCloud(const PointCloud& bodyCloud,
                                            const Eigen::Vector3f& viewpoint, PointCloud& outBody,
                                            bool planarNormals)
{
    const auto t0 = Clock::now();
    stats_ = PreprocessStats();
    stats_.points_in = stats_.after_range = bodyCloud.size();
    bodySteps(bodyCloud, viewpoint, outBody, planarNormals);
    stats_.t_total_ms = msSince(t0);
}

void ObservationProcessor::bodySteps(const PointCloud& bodyCloud, const Eigen::Vector3f& viewpoint,
                                     PointCloud& outBody, bool planarNormals)
{
    auto t = Clock::now();
    stats_.after_voxel = voxel_.filter(bodyCloud, outBody);
    stats_.leaf_size = voxel_.leafSize();
    stats_.next_leaf_size = voxel_.nextLeafSize();
    stats_.voxel_passes = voxel_.lastPasses();
    stats_.t_voxel_ms = msSince(t);

    t = Clock::now();
    stats_.degenerate_normals = 0;
    treeOwner_ = TreeOwner::None;
    if (params_.compute_normals)
    {
        NormalEstimator& normals = planarNormals ? planarNormals_ : normals_;
        normals.compute(outBody, viewpoint);
        stats_.degenerate_normals = normals.degenerateCount();
        treeOwner_ = planarNormals ? TreeOwner::Planar : TreeOwner::Spatial;
    }
    stats_.t_normals_ms = msSince(t);
}

KdTree ObservationProcessor::releaseOutputTree()
{
    const TreeOwner owner = treeOwner_;
    treeOwner_ = TreeOwner::None;
    if (owner == TreeOwner::None) return KdTree();
    return (owner == TreeOwner::Planar ? planarNormals_ : normals_).releaseTree();
}

}  // namespace locus
