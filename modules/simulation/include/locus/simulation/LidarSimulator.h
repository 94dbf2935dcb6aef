#pragma once
// A VLP-16-like lidar that moves during its sweep, ray-cast against a World.
#include <locus/common/PointCloud.h>
#include <locus/simulation/RobotMotion.h>
#include <locus/simulation/World.h>
#include <mrpt/core/Clock.h>
#include <mrpt/obs/CObservation.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/poses/CPose3D.h>

#include <cstdint>
#include <string>
#include <vector>

namespace locus::simulation
{
/// How a sweep is stored in the rawlog.
enum class LidarFormat
{
    /// mrpt::obs::CObservationVelodyneScan with 150 raw VLP-16 data packets and MRPT's default
    /// VLP16 calibration: generatePointCloud(generatePerPointTimestamp = true) gives points in
    /// the sensor frame with per-point time. Round-trips exactly (up to 2 mm range quantisation).
    Velodyne,
    /// mrpt::obs::CObservationPointCloud holding a CColouredPointsMap (sensor frame) whose colour
    /// channels carry what a 2.5.8 points map cannot: R = intensity / 255, G = time of the point
    /// in seconds after the observation timestamp (0 .. 0.1), B = ring / 15 (0 = lowest beam).
    /// Read it back with readSimulatedCloud().
    PointCloud,
    /// mrpt::obs::CObservationRotatingScan made from the Velodyne observation by MRPT's own
    /// fromVelodyne() (range image, row = laser; no per-point time: the column gives it).
    RotatingScan,
};

/// "velodyne" | "pointcloud" | "rotating"; anything else throws locus::Error.
LidarFormat parseLidarFormat(const std::string& name);
std::string toString(LidarFormat f);

struct LidarParams
{
    double rangeNoise = 0.01;  ///< sigma of the Gaussian range noise (m)
    double minRange = 1.0;     ///< returns closer than this are dropped (m); also obs.minRange
    double maxRange = 100.0;   ///< returns farther than this are dropped (m); also obs.maxRange
    LidarFormat format = LidarFormat::Velodyne;
};

/// One sweep = 1800 firings x 16 lasers in 0.1 s (see Vlp16). The sensor moves during the sweep:
/// the firings of each data packet are cast from the sensor pose at the packet's time (1/150 s
/// steps), which is the time the decoded points carry, so a sweep has real, exactly known motion
/// distortion. The observation timestamp is the sweep start (the first packet). Noise: range
/// + N(0, rangeNoise^2), drawn from a generator seeded by (seed, label, sweep index), so a sweep
/// is the same whatever else the run contains.
class LidarSimulator
{
   public:
    LidarSimulator(const World& world, const RobotMotion& motion, std::string label,
                   const mrpt::poses::CPose3D& sensorPose, const LidarParams& params,
                   std::uint64_t seed);

    /// The sweep starting at startUs microseconds after the run start (absolute time
    /// runStart + startUs).
    mrpt::obs::CObservation::Ptr sweep(std::int64_t startUs, std::uint64_t sweepIndex,
                                       mrpt::Clock::time_point runStart) const;

    const std::string& label() const { return label_; }
    const mrpt::poses::CPose3D& sensorPose() const { return sensorPose_; }
    const LidarParams& params() const { return params_; }
    /// Returns in the last sweep (for statistics).
    std::size_t lastReturnCount() const { return lastReturns_; }

   private:
    const World& world_;
    const RobotMotion& motion_;
    std::string label_;
    mrpt::poses::CPose3D sensorPose_;
    LidarParams params_;
    std::uint64_t seed_;
    // Per-sweep scratch buffers, reused (sweep() is not thread-safe).
    mutable std::vector<std::uint16_t> dist_;
    mutable std::vector<std::uint8_t> intensity_;
    mutable std::vector<float> range_;
    mutable std::size_t lastReturns_ = 0;
};

/// Reads a LidarFormat::PointCloud observation back: points (sensor frame), intensity (0..255)
/// and time (s after obs.timestamp). Throws locus::Error if the cloud is not a
/// CColouredPointsMap written by the simulator.
void readSimulatedCloud(const mrpt::obs::CObservationPointCloud& obs, PointCloud& out,
                        std::vector<int>* rings = nullptr);

}  // namespace locus::simulation
