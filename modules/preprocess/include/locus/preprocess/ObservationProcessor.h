#pragma once
#include <locus/common/PointCloud.h>
#include <locus/preprocess/AdaptiveVoxelFilter.h>
#include <locus/preprocess/NormalEstimator.h>
#include <locus/preprocess/RangeFilter.h>

#include <Eigen/Core>
#include <cstddef>

namespace mrpt::obs
{
class CObservation;
}

namespace locus
{
/// Parameters of ObservationProcessor: one plain struct per step.
struct ObservationProcessorParams
{
    RangeFilterParams range;
    AdaptiveVoxelFilterParams voxel;
    NormalEstimatorParams normals;
    /// normals.k for clouds of 2D scanners (NormalEstimatorParams::planar): a 2D scan's points lie
    /// on curves, one point per beam, and a neighbourhood of k = 20 (the 3D default, ~2.5 point
    /// spacings around a point of a surface) spans 20 of a 180-beam scan's points, rounding every
    /// corner and tilting the normals of grazing walls. 4 (2D protocol, issue-16 note, session 18:
    /// Radish intel and aces from 6 starts each, with and without odometry; k 3-12): the
    /// translation lost in windows where the estimate sticks (a corridor) goes 36 -> 10 m on intel
    /// and 31 -> 3 m on aces without odometry against k = 8.
    int normals_k_2d = 4;
    bool compute_normals = true;  ///< false: the output carries no normals
    /// [deg] > 0: the field of view of CObservation2DRangeScan rays, replacing the recorded
    /// aperture (0: as recorded). MRPT's carmen2rawlog writes 0.5 deg x beams when the CARMEN log
    /// has no laser_front_laser_resolution PARAM: the Radish logs (180 beams over 180 deg) come out
    /// as 90 deg, which bends every wall.
    double laser_2d_aperture_deg = 0;
};

/// Counters and timings of the last processed observation.
struct PreprocessStats
{
    std::size_t points_in = 0;           ///< points extracted from the observation (sensor frame)
    std::size_t after_range = 0;         ///< after the range filter
    std::size_t after_voxel = 0;         ///< after the adaptive voxel filter (= output size)
    std::size_t degenerate_normals = 0;  ///< points whose normal could not be estimated
    double leaf_size = 0;                ///< [m] voxel leaf used for this scan
    double next_leaf_size = 0;           ///< [m] leaf the next scan starts with
    int voxel_passes = 0;                ///< voxel passes used for this scan
    // Wall-clock times in milliseconds.
    double t_extract_ms = 0, t_range_ms = 0, t_transform_ms = 0, t_voxel_ms = 0, t_normals_ms = 0,
           t_total_ms = 0;
};

/// Turns one MRPT observation into the registration scan in the BODY (robot) frame
/// (LOCUS 2.0 steps 1, 4, 5): extract the points in the sensor frame -> RangeFilter ->
/// transform by obs.sensorPose -> AdaptiveVoxelFilter -> NormalEstimator (viewpoint = sensor
/// origin in the body frame). Internal buffers are reused across scans; one instance per lidar
/// stream (the voxel controller keeps state between scans).
///
/// Supported observations (points in the sensor frame):
///  - mrpt::obs::CObservationPointCloud (lives in mrpt-maps): any CPointsMap; intensity when it is
///  a
///    CPointsMapXYZI. Externally stored clouds are load()ed and unload()ed again afterwards.
///  - mrpt::obs::CObservationVelodyneScan: its point_cloud if populated (intensity 0..255, time if
///    its timestamp vector is filled), otherwise decoded from the raw packets (needs its
///    calibration) on a per-thread copy, so the caller's observation is not modified. MRPT 2.5.8
///    stamps decoded points per packet (packet GPS time), not per firing, and decodes 16 returns
///    per VLP-16 block.
///  - mrpt::obs::CObservation3DRangeScan: points3D_* if hasPoints3D, otherwise the range image
///    unprojected with MRPT's unprojectInto (on an internal copy).
///  - mrpt::obs::CObservation2DRangeScan: valid rays at getScanAngle(i) in the sensor XY plane.
///  - mrpt::obs::CObservationRotatingScan: its range image (row = laser, column = firing), with a
///    per-point time from the column. MRPT 2.5.8 stores no elevation angles in it, so the rows'
///    elevations come from the lidar model (VLP-16, HDL-32E) or a single row is planar; other
///    models throw (the scan is skipped, naming the model).
/// Per-point time is in seconds relative to obs.timestamp.
class ObservationProcessor
{
   public:
    /// Throws locus::Error on invalid parameters.
    explicit ObservationProcessor(const ObservationProcessorParams& params = {});

    /// Returns false (and leaves outBody empty) if the observation type carries no points (IMU,
    /// odometry, ...). Returns true for a supported type even if the scan is empty or every point
    /// was filtered out (outBody then is empty).
    bool process(const mrpt::obs::CObservation& obs, PointCloud& outBody);
    /// Steps 1 and 4 only: the observation's points range-filtered in the sensor frame, then moved
    /// to the body frame by its sensorPose (`body`; `sensorOrigin`: the sensor in the body frame).
    /// Returns false if the type carries no points. Throws locus::Error if they cannot be read.
    bool toBody(const mrpt::obs::CObservation& obs, PointCloud& body,
                Eigen::Vector3f& sensorOrigin);

    /// Steps 4-5 only, for a cloud already range-filtered and in the body frame (e.g. merged
    /// lidars): voxel filter + normals with the given viewpoint. `bodyCloud` and `outBody` may
    /// alias.
    /// `planarNormals`: the cloud comes from 2D scanners (NormalEstimatorParams::planar).
    void processBodyCloud(const PointCloud& bodyCloud, const Eigen::Vector3f& viewpoint,
                          PointCloud& outBody, bool planarNormals = false);

    /// Extracts the points of `obs` in its SENSOR frame into `sensorFrame` (cleared first; no
    /// filtering besides what the driver does). Returns false if the type carries no points.
    /// Thread-safe (per-thread scratch buffers).
    static bool extractSensorPoints(const mrpt::obs::CObservation& obs, PointCloud& sensorFrame);
    /// True if `obs` is of a type this class extracts points from (a lidar or range scan),
    /// without reading any point.
    static bool carriesPoints(const mrpt::obs::CObservation& obs);
    /// True for a 2D scanner: CObservation2DRangeScan, or a single-row CObservationRotatingScan.
    static bool isPlanarScanner(const mrpt::obs::CObservation& obs);

    const PreprocessStats& lastStats() const { return stats_; }
    const ObservationProcessorParams& params() const { return params_; }
    const AdaptiveVoxelFilter& voxelFilter() const { return voxel_; }
    const NormalEstimator& normalEstimator() const { return normals_; }
    /// Hands over the k-d tree the last processBodyCloud built over its output to estimate the
    /// normals (NormalEstimator::releaseTree); an empty tree without normals or when taken.
    KdTree releaseOutputTree();
    /// Restarts the adaptive voxel controller (e.g. at the start of a new sequence).
    void reset() { voxel_.reset(); }

   private:
    void bodySteps(const PointCloud& bodyCloud, const Eigen::Vector3f& viewpoint, PointCloud& out,
                   bool planarNormals);

    ObservationProcessorParams params_;
    RangeFilter range_;
    AdaptiveVoxelFilter voxel_;
    NormalEstimator normals_;
    NormalEstimator planarNormals_;  // 2D scanners
    /// The estimator whose tree indexes the last output (a flag, not a pointer: movable).
    enum class TreeOwner
    {
        None,
        Spatial,
        Planar
    } treeOwner_ = TreeOwner::None;
    PointCloud sensor_;
    PreprocessStats stats_;
};

}  // namespace locus
