#pragma once
#include <Eigen/Geometry>
#include <cstdio>
#include <string>
#include <vector>

namespace mrpt::poses
{
class CPose3D;
}

namespace locus
{
/// One pose of a trajectory: time in seconds (UNIX or dataset time) and T_world_body.
struct StampedPose
{
    double t = 0;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
};
using Trajectory = std::vector<StampedPose>;

/// Reads a TUM file (`t tx ty tz qx qy qz qw` per line, '#' comments). Throws locus::Error naming
/// file:line on a malformed line, a non-unit quaternion (|q| off by more than 1e-3) or a missing
/// file.
Trajectory readTum(const std::string& path);
/// Writes a whole TUM file atomically (temporary file + rename).
void writeTum(const std::string& path, const Trajectory& traj);

/// Appends TUM lines one at a time and flushes each, so an interrupted run keeps every pose
/// written.
class TumWriter
{
   public:
    explicit TumWriter(const std::string& path);
    ~TumWriter();
    TumWriter(const TumWriter&) = delete;
    TumWriter& operator=(const TumWriter&) = delete;
    void write(const StampedPose& p);
    const std::string& path() const { return path_; }

   private:
    std::string path_;
    std::FILE* f_ = nullptr;
};

/// One TUM line (no newline), with 9 decimals for time and translation.
std::string tumLine(const StampedPose& p);

Eigen::Isometry3d toIsometry(const mrpt::poses::CPose3D& p);
mrpt::poses::CPose3D toCPose3D(const Eigen::Isometry3d& T);

}  // namespace locus
