#pragma once
#include <locus/common/PointCloud.h>
#include <locus/preprocess/BodyFilter.h>
#include <locus/preprocess/CloudMerger.h>
#include <locus/preprocess/MotionCompensation.h>
#include <locus/preprocess/ObservationProcessor.h>

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace mrpt::obs
{
class CObservation;
}

namespace locus
{
/// Motion-distortion correction of clouds with per-point time.
struct DeskewParams
{
    bool enabled = true;
    int bins = 256;  ///< motion samples over a sweep
};

struct ScanAssemblerParams
{
    ObservationProcessorParams preprocess;  ///< range filter, adaptive voxel grid, normals
    BodyFilterParams bodyFilter;
    CloudMergerParams lidars;
    DeskewParams deskew;
};

/// The body motion over one sweep as a constant twist (body frame, per second).
struct SweepMotion
{
    Eigen::Vector3d v = Eigen::Vector3d::Zero();  ///< m/s
    Eigen::Vector3d w = Eigen::Vector3d::Zero();  ///< rad/s
};

/// One registration scan: the merged lidar cycle after every preprocessing step, body frame, with
/// normals.
struct Scan
{
    double stamp = 0;
    PointCloud cloud;
    std::size_t rawPoints = 0;  ///< points of every observation merged into it, before filtering
    std::size_t lidars = 0;     ///< lidars merged into it
    bool deskewed = false;      ///< motion distortion corrected
    double leafSize = 0;        ///< m: the adaptive voxel leaf used
    /// De-skewed scans are expressed in the body frame at stamp + referenceOffset, the middle of
    /// the sweep's point times (0 when not de-skewed): there, an error of the de-skew velocity
    /// displaces the points symmetrically and the registered pose not at all to first order, so
    /// constant-velocity de-skewing from the odometry's own estimates cannot feed back (at the
    /// sweep start the loop is marginally stable and oscillates: issue 14, as KISS-ICP's
    /// de-skewing to the sweep middle, Vizzo et al. 2023, avoids).
    double referenceOffset = 0;  ///< s
    /// The sweep motion used for the de-skew (the body at the stamp is Exp(-referenceOffset xi)
    /// from the reference).
    SweepMotion sweep;
    /// Every lidar of the cycle is a 2D scanner (ObservationProcessor::isPlanarScanner): its
    /// normals lie in the plane, and the odometry registers it in SE(2) (params `planar: auto`).
    bool planarSensor = false;
    /// The k-d tree the normals were estimated with, over `cloud` (empty without normals): the
    /// scan-to-scan target reuses it instead of building its own (KdTree::rebind after a move).
    KdTree tree;
};

/// The front-end of the odometry (LOCUS 2.0 steps 1-5): MRPT lidar observation -> points in the
/// sensor frame -> range filter -> body frame (sensorPose) -> body filter -> multi-lidar merge with
/// the health monitor -> de-skew -> adaptive voxel grid -> normals (computed once, carried into the
/// map). Buffers are reused across scans; one instance per robot (the merger and the voxel
/// controller keep state between scans).
class ScanAssembler
{
   public:
    /// What add() did with an observation.
    enum class Intake
    {
        NotLidar,    ///< carries no points (IMU, odometry, ...): ignored
        Unreadable,  ///< a lidar observation that cannot be used (reason in `why`)
        Waiting,     ///< taken; its cycle waits for more lidars
        CycleReady,  ///< a merged cycle is ready: finish() it
    };

    /// `threads`: for the normals. Throws locus::Error on invalid parameters.
    ScanAssembler(const ScanAssemblerParams& params, int threads);

    /// Steps 1-3 for one observation with its stamp (s; NaN: invalid). `why` gets the reason of
    /// Unreadable.
    Intake add(const mrpt::obs::CObservation& obs, double stamp, std::string& why);
    /// A cloud already in the body frame (no range filter, no body filter, no merge) as the cycle.
    void setCycle(const PointCloud& body, double stamp, const Eigen::Vector3f& viewpoint);
    /// End of stream: makes the pending multi-lidar cycle, if any, the cycle to finish.
    bool flush();
    /// Stamp of the cycle to finish.
    double cycleStamp() const { return merged_.stamp; }
    /// Steps 4-5 of the cycle: de-skew with the motion predicted for the sweep (nullopt: as is),
    /// adaptive voxel grid, normals. Resets `out` to the new scan.
    void finish(const std::optional<SweepMotion>& sweep, Scan& out);

    /// Health events of the lidars (drop-outs and recoveries) so far.
    const std::vector<LidarHealthEvent>& lidarEvents() const { return merger_.events(); }

   private:
    ScanAssemblerParams params_;
    ObservationProcessor processor_;  // points, range filter, body frame; voxel grid, normals
    BodyFilter bodyFilter_;
    CloudMerger merger_;
    MotionCompensation deskew_;
    PointCloud bodyPoints_;
    MergedScan merged_;
    std::size_t pendingRawPoints_ = 0, cycleRawPoints_ = 0;
    bool pendingPlanar_ = true, cyclePlanar_ = false;  // every lidar of the cycle is 2D
};

}  // namespace locus
