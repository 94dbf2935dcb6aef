#pragma once
// The outputs of a batch run. The map outputs are written atomically (an interrupted run leaves no
// half-written file); trajectory and stats are appended and flushed per scan (TumWriter,
// StatsCsvWriter), the pose-annotated rawlog too.
#include <locus/common/PointCloud.h>
#include <locus/io/RawlogWriter.h>
#include <locus/io/RunOutputsMrpt.h>
#include <locus/maps/WholeRunMap.h>
#include <locus/odometry/LidarOdometry.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace locus
{
/// Binary little-endian PLY with x y z [nx ny nz] (float32), written to PATH.tmp then renamed.
void writePlyWithNormals(const std::string& path, const PointCloud& cloud);

/// What to write besides the trajectory (empty path: not written).
struct MrptOutputOptions
{
    std::string simplemap;  ///< .simplemap of the keyframes
    KeyframeObservation keyframeObservation = KeyframeObservation::RangeScan3D;
    std::string rawlog;  ///< the input stream with a pose after each posed scan
    std::string poseLabel = "LOCUS_POSE";
    std::string globalMap;  ///< whole-run map: .ply or .mm
    WholeRunMapParams globalMapParams;
};

/// The MRPT-side outputs of a run, fed observation by observation.
class MrptRunOutputs
{
   public:
    /// Opens the rawlog at once (a bad path fails before the run).
    explicit MrptRunOutputs(const MrptOutputOptions& options);

    /// A pose this program wrote into an earlier pose-annotated rawlog: not an input (it would be
    /// read as wheel odometry). Such observations are counted and neither processed nor copied.
    bool isOwnPose(const mrpt::obs::CObservation& obs);
    /// Copies an input observation to the pose-annotated rawlog.
    void onInput(const mrpt::obs::CObservation::Ptr& obs);
    /// After a scan that produced a pose: the pose observation, and the keyframe into the
    /// simplemap and the whole-run map.
    void onPosed(const LidarOdometry& odom, const ScanStats& st);
    /// Writes the map files and closes the rawlog; returns one line per file written.
    std::vector<std::string> finish();

   private:
    MrptOutputOptions options_;
    std::unique_ptr<RawlogWriter> rawlog_;
    std::optional<KeyframeSimplemap> simplemap_;
    std::optional<WholeRunMap> globalMap_;
    std::size_t ownPoses_ = 0;
};

}  // namespace locus
