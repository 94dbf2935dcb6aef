#pragma once
// The odometry's results as MRPT objects: a simplemap of keyframes (mrpt::maps::CSimpleMap, what
// observations2map, RawLogViewer and MOLA read) and pose observations for a pose-annotated
// rawlog (mrpt::obs::CObservationRobotPose, what rawlog-edit --export-txt lists).
#include <locus/common/PointCloud.h>
#include <mrpt/io/CFileOutputStream.h>
#include <mrpt/obs/CObservationRobotPose.h>
#include <mrpt/poses/CPose3DPDFGaussian.h>

#include <memory>
#include <string>

namespace locus
{
/// How a keyframe's cloud is stored in the simplemap.
enum class KeyframeObservation
{
    /// mrpt::obs::CObservation3DRangeScan with points3D_* only (no range image). MRPT 2.5.8's
    /// points maps insert it at the keyframe's pose, so observations2map builds the right map.
    RangeScan3D,
    /// mrpt::obs::CObservationPointCloud (MOLA's choice). MRPT 2.5.8's
    /// CPointsMap::insertObservation ignores the robot pose for this type (MRPT_2.5_NOTES), so
    /// observations2map stacks every keyframe at the origin: for newer MRPT / MOLA consumers.
    PointCloud,
};

/// The simplemap of a run: one (pose PDF, sensory frame) pair per keyframe; the frame holds the
/// keyframe's body-frame cloud (sensorPose identity: the points are already in the body frame)
/// and the pose is T_world_body with its covariance. Memory stays bounded: each keyframe is
/// serialized to a spool file on disk when it is added, and save() writes the CSimpleMap archive
/// around the spooled pairs (the bytes MRPT's own `archive << CSimpleMap` writes). Not
/// thread-safe.
class KeyframeSimplemap
{
   public:
    /// Opens the spool file (deleted by save() and by the destructor); throws locus::Error
    /// naming it when it cannot be created.
    KeyframeSimplemap(KeyframeObservation type, std::string sensorLabel, std::string spoolPath);
    ~KeyframeSimplemap();
    KeyframeSimplemap(const KeyframeSimplemap&) = delete;
    KeyframeSimplemap& operator=(const KeyframeSimplemap&) = delete;

    void add(const mrpt::poses::CPose3DPDFGaussian& T_world_body, const PointCloud& body,
             double stamp);
    std::size_t size() const { return count_; }
    /// Writes the gzip-compressed .simplemap to PATH.tmp, then renames it to PATH (an interrupted
    /// write leaves no half file). Throws locus::Error naming the file. Once only.
    void save(const std::string& path);

   private:
    KeyframeObservation type_;
    std::string label_;
    std::string spoolPath_;
    std::unique_ptr<mrpt::io::CFileOutputStream> spool_;
    std::size_t count_ = 0;
};

/// A CObservationRobotPose holding T_world_body with its covariance (MRPT order x y z yaw pitch
/// roll), stamped `stamp` (UNIX s), sensorPose identity.
mrpt::obs::CObservationRobotPose::Ptr makePoseObservation(
    const mrpt::poses::CPose3DPDFGaussian& T_world_body, double stamp, const std::string& label);

}  // namespace locus
