#pragma once
// ROS1 messages -> MRPT observations. Only rosbag_storage and the Debian message headers are
// needed (no ROS runtime); velodyne_msgs has no Debian package, so VelodyneScan is decoded from
// its serialized bytes.
#include <mrpt/core/Clock.h>
#include <mrpt/math/CMatrixFixed.h>
#include <mrpt/obs/CObservation.h>
#include <mrpt/poses/CPose3D.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/PointCloud2.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "BagConfig.h"

namespace locus::bag
{
/// ROS time (UNIX seconds + nanoseconds) -> mrpt::Clock (100 ns ticks since 1601): exact up to
/// the 100 ns tick (sub-tick nanoseconds are truncated).
mrpt::Clock::time_point toMrptTime(uint32_t sec, uint32_t nsec);
/// UNIX seconds (double) -> mrpt::Clock, rounded to the nearest tick.
mrpt::Clock::time_point toMrptTime(double unixSeconds);

/// ROS pose covariance (row-major 6x6 in the order x y z rotX rotY rotZ, i.e. x y z roll pitch
/// yaw) -> MRPT CPose3DPDFGaussian covariance (order x y z yaw pitch roll): the symmetric
/// permutation C_mrpt(i, j) = C_ros(p[i], p[j]) with p = {0, 1, 2, 5, 4, 3}.
mrpt::math::CMatrixDouble66 rosPoseCovarianceToMrpt(const double* rowMajor36);
/// The index permutation used above: MRPT index i takes ROS index kRosIndexOfMrpt[i].
constexpr int kRosIndexOfMrpt[6] = {0, 1, 2, 5, 4, 3};

/// Converts sensor_msgs/PointCloud2 messages of one topic (see CloudRepresentation for the output
/// classes). Points with a non-finite x, y or z are dropped. Buffers are reused between messages.
class PointCloud2Converter
{
   public:
    explicit PointCloud2Converter(const SensorConfig& cfg);

    /// nullptr (and `problem` set) if the message is malformed (no x/y/z field, data shorter
    /// than its layout, ...).
    mrpt::obs::CObservation::Ptr convert(const sensor_msgs::PointCloud2& msg,
                                         const mrpt::poses::CPose3D& sensorPose,
                                         std::string& problem);

    /// Auto until the first message was converted.
    CloudRepresentation representation() const { return rep_; }
    std::size_t droppedNonFinite() const { return droppedNonFinite_; }
    /// Points whose intensity was rounded or clamped into uint8 (VelodynePoints only).
    std::size_t intensityChanged() const { return intensityChanged_; }
    /// Channels present in the bag but not representable in the chosen class (e.g. "ring, time").
    const std::string& droppedFields() const { return droppedFields_; }

   private:
    SensorConfig cfg_;
    CloudRepresentation rep_;
    std::vector<float> x_, y_, z_, i_;
    std::vector<int16_t> ring_;
    std::vector<double> t_;
    std::size_t droppedNonFinite_ = 0, intensityChanged_ = 0;
    std::string droppedFields_;
};

/// sensor_msgs/Imu -> CObservationIMU: orientation (quaternion and yaw/pitch/roll), angular
/// velocity (IMU_WX..WZ) and linear acceleration (IMU_X_ACC..Z_ACC), each only if present (a
/// covariance[0] of -1 marks a missing block, ROS convention). Covariances are not kept
/// (CObservationIMU has no field for them).
mrpt::obs::CObservation::Ptr imuToObservation(const sensor_msgs::Imu& msg, const std::string& label,
                                              const mrpt::poses::CPose3D& sensorPose);

/// nav_msgs/Odometry -> CObservationRobotPose: pose of child_frame_id in the odometry frame with
/// its covariance reordered for MRPT; sensorPose = pose of child_frame_id on the robot. Twist is
/// not kept. nullptr (and `problem`) for a non-finite pose or a zero quaternion.
mrpt::obs::CObservation::Ptr odometryToObservation(const nav_msgs::Odometry& msg,
                                                   const std::string& label,
                                                   const mrpt::poses::CPose3D& sensorPose,
                                                   std::string& problem);

/// A decoded velodyne_msgs/VelodyneScan (Header header, VelodynePacket[] packets; each packet:
/// time stamp, uint8[1206] data).
struct VelodyneScanMsg
{
    static constexpr const char* kDataType = "velodyne_msgs/VelodyneScan";
    static constexpr const char* kMd5 = "50804fc9533a0e579e6322c04ae70566";
    static constexpr std::size_t kPacketBytes = 1206;
    uint32_t sec = 0, nsec = 0;
    std::string frameId;
    std::vector<uint32_t> packetSec, packetNsec;
    std::vector<uint8_t> data;  // packets * 1206 bytes
    std::size_t packets() const { return packetSec.size(); }
};
/// Parses the ROS1 serialization of a VelodyneScan; false (and `problem`) if truncated.
bool parseVelodyneScan(const uint8_t* bytes, std::size_t n, VelodyneScanMsg& out,
                       std::string& problem);
/// -> CObservationVelodyneScan with the raw packets, the MRPT default calibration of
/// cfg.velodyneModel and cfg.minRange/maxRange. Per-packet ROS stamps are not kept (MRPT decodes
/// point times from the packets' own GPS timestamps; originalReceivedTimestamp, set to the first
/// packet stamp, is not serialized by MRPT 2.5.8).
mrpt::obs::CObservation::Ptr velodyneScanToObservation(const VelodyneScanMsg& msg,
                                                       const SensorConfig& cfg,
                                                       const mrpt::poses::CPose3D& sensorPose);

}  // namespace locus::bag
