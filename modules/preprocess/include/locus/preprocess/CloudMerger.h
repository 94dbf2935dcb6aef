#pragma once
#include <locus/common/PointCloud.h>

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

namespace locus
{
/// Multi-lidar merger with a timeout health monitor (LOCUS 2.0 step 2).
struct CloudMergerParams
{
    /// Clouds of different lidars whose stamps are within this of the first cloud of a cycle are
    /// merged into one scan (s).
    double syncTolerance = 0.05;
    /// A lidar silent for longer than this (sensor time, s) is dropped from the expected set, and
    /// taken back when it speaks again (the original: 1 s).
    double healthTimeout = 1.0;
    /// Labels of the lidars on the robot. They are expected from the first cloud on (a lidar that
    /// never speaks is dropped after healthTimeout). Empty: lidars are discovered as they speak, so
    /// the very first cycle may be emitted before every lidar was heard.
    std::vector<std::string> expectedLidars;
};

/// One merged scan: body-frame points of every lidar of the cycle. With several lidars `time` holds
/// per-point time relative to `stamp` (each lidar's own per-point time plus its offset from the
/// cycle stamp); with one lidar the cloud is passed through as is.
struct MergedScan
{
    double stamp = 0;
    PointCloud body;
    std::vector<std::string> lidars;                      ///< labels merged into this scan
    Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();  ///< mean sensor origin (for normals)
};

/// A health event (a lidar dropped or back) for logs and stats.
struct LidarHealthEvent
{
    double stamp = 0;
    std::string label;
    bool alive = false;
};

/// Collects per-lidar clouds (already in the body frame) into one scan per cycle. A cycle is
/// emitted as soon as every live lidar contributed, or when a cloud arrives that cannot belong to
/// it (too late, or a second cloud of the same lidar). So with one live lidar every cloud is a scan
/// at once, and a scan is always produced while at least one lidar lives.
class CloudMerger
{
   public:
    explicit CloudMerger(const CloudMergerParams& p = {});

    /// Adds one lidar's cloud. Returns true when a merged scan is ready in `out` (this cloud may
    /// then be pending for the next cycle, or already in `out`). Stamps of one lidar must increase.
    bool add(const std::string& label, double stamp, const PointCloud& bodyCloud,
             const Eigen::Vector3f& sensorOrigin, MergedScan& out);
    /// Emits the pending cycle, if any (end of stream).
    bool flush(MergedScan& out);

    /// Lidars currently considered alive (as of the newest stamp seen).
    std::vector<std::string> aliveLidars() const;
    /// Every drop / recovery so far.
    const std::vector<LidarHealthEvent>& events() const { return events_; }
    std::size_t knownLidars() const { return lastSeen_.size(); }
    /// Clouds dropped because their cycle had already been emitted.
    std::size_t lateDropped() const { return lateDropped_; }

   private:
    struct Part
    {
        std::string label;
        double stamp;
        PointCloud cloud;
        Eigen::Vector3f origin;
    };
    void updateHealth(double now);
    bool cycleComplete() const;
    void emit(MergedScan& out);

    CloudMergerParams p_;
    std::vector<Part> pending_;
    std::vector<PointCloud> spare_;  // buffers of emitted parts, reused
    std::map<std::string, double> lastSeen_;
    std::map<std::string, bool> alive_;
    std::vector<LidarHealthEvent> events_;
    double newest_ = -1e300;
    bool haveEmitted_ = false;
    double lastEmitStamp_ = 0;
    std::vector<std::string> lastEmitLabels_;
    std::size_t lateDropped_ = 0;
};

}  // namespace locus
