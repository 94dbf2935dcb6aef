#include "RosConversions.h"

#include <locus/common/Error.h>
#include <locus/common/Trajectory.h>
#include <mrpt/maps/CPointsMapXYZI.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/obs/CObservationIMU.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/obs/CObservationRobotPose.h>
#include <mrpt/obs/CObservationVelodyneScan.h>
#include <mrpt/obs/VelodyneCalibration.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace locus::bag
{
namespace
{
/// mrpt::Clock counts 100 ns ticks since 1601-01-01 (FILETIME); UNIX time starts 11644473600 s
/// later.
constexpr int64_t kUnixEpochTicks = 116444736000000000LL;
constexpr int64_t kTicksPerSecond = 10000000LL;

/// One field of a PointCloud2 point: byte offset and ROS datatype (sensor_msgs/PointField).
struct FieldAccess
{
    int offset = -1;
    uint8_t datatype = 0;
    bool present() const { return offset >= 0; }
};

std::size_t datatypeSize(uint8_t t)
{
    switch (t)
    {
        case sensor_msgs::PointField::INT8:
        case sensor_msgs::PointField::UINT8:
            return 1;
        case sensor_msgs::PointField::INT16:
        case sensor_msgs::PointField::UINT16:
            return 2;
        case sensor_msgs::PointField::INT32:
        case sensor_msgs::PointField::UINT32:
        case sensor_msgs::PointField::FLOAT32:
            return 4;
        case sensor_msgs::PointField::FLOAT64:
            return 8;
        default:
            return 0;
    }
}

bool isIntegerType(uint8_t t)
{
    return t != sensor_msgs::PointField::FLOAT32 && t != sensor_msgs::PointField::FLOAT64;
}

template <class T>
T load(const uint8_t* p, bool swap)
{
    uint8_t b[sizeof(T)];
    std::memcpy(b, p, sizeof(T));
    if (swap) std::reverse(b, b + sizeof(T));
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
}

double readField(const uint8_t* point, const FieldAccess& f, bool swap)
{
    const uint8_t* p = point + f.offset;
    switch (f.datatype)
    {
        case sensor_msgs::PointField::INT8:
            return static_cast<int8_t>(*p);
        case sensor_msgs::PointField::UINT8:
            return *p;
        case sensor_msgs::PointField::INT16:
            return load<int16_t>(p, swap);
        case sensor_msgs::PointField::UINT16:
            return load<uint16_t>(p, swap);
        case sensor_msgs::PointField::INT32:
            return load<int32_t>(p, swap);
        case sensor_msgs::PointField::UINT32:
            return load<uint32_t>(p, swap);
        case sensor_msgs::PointField::FLOAT32:
            return load<float>(p, swap);
        default:
            return load<double>(p, swap);
    }
}

uint32_t readU32(const uint8_t*& p, const uint8_t* end, bool& ok)
{
    if (end - p < 4)
    {
        ok = false;
        return 0;
    }
    uint32_t v;
    std::memcpy(&v, p, 4);  // ROS1 serialization is little-endian (as this host)
    p += 4;
    return v;
}
}  // namespace

mrpt::Clock::time_point toMrptTime(uint32_t sec, uint32_t nsec)
{
    const int64_t ticks = kUnixEpochTicks + int64_t(sec) * kTicksPerSecond + int64_t(nsec) / 100;
    return mrpt::Clock::time_point(mrpt::Clock::duration(ticks));
}

mrpt::Clock::time_point toMrptTime(double unixSeconds)
{
    const double whole = std::floor(unixSeconds);
    const int64_t ticks = kUnixEpochTicks + int64_t(whole) * kTicksPerSecond +
                          std::llround((unixSeconds - whole) * double(kTicksPerSecond));
    return mrpt::Clock::time_point(mrpt::Clock::duration(ticks));
}

mrpt::math::CMatrixDouble66 rosPoseCovarianceToMrpt(const double* c)
{
    mrpt::math::CMatrixDouble66 m;
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++) m(i, j) = c[kRosIndexOfMrpt[i] * 6 + kRosIndexOfMrpt[j]];
    return m;
}

PointCloud2Converter::PointCloud2Converter(const SensorConfig& cfg)
    : cfg_(cfg), rep_(cfg.representation)
{
}

mrpt::obs::CObservation::Ptr PointCloud2Converter::convert(const sensor_msgs::PointCloud2& msg,
                                                           const mrpt::poses::CPose3D& sensorPose,
                                                           std::string& problem)
{
    // Field lookup and layout checks.
    FieldAccess fx, fy, fz, fi, fr, ft;
    std::string timeName;
    auto find = [&](const std::string& name, FieldAccess& out) -> bool
    {
        for (const auto& f : msg.fields)
            if (f.name == name)
            {
                const std::size_t sz = datatypeSize(f.datatype);
                if (sz == 0 || f.offset + sz > msg.point_step)
                {
                    problem = "field '" + name + "' has an invalid datatype or offset";
                    return false;
                }
                out.offset = int(f.offset);
                out.datatype = f.datatype;
                return true;
            }
        return true;  // absent is not an error here
    };
    if (!find("x", fx) || !find("y", fy) || !find("z", fz)) return nullptr;
    if (!fx.present() || !fy.present() || !fz.present())
    {
        problem = "PointCloud2 without x, y and z fields";
        return nullptr;
    }
    if (!cfg_.intensityField.empty() && cfg_.intensityField != "none" &&
        !find(cfg_.intensityField, fi))
        return nullptr;
    if (!cfg_.ringField.empty() && cfg_.ringField != "none" && !find(cfg_.ringField, fr))
        return nullptr;
    if (cfg_.timeField == "auto")
    {
        for (const char* n : {"time", "t", "timestamp", "time_stamp"})
        {
            if (!find(n, ft)) return nullptr;
            if (ft.present())
            {
                timeName = n;
                break;
            }
        }
    }
    else if (cfg_.timeField != "none" && !cfg_.timeField.empty())
    {
        if (!find(cfg_.timeField, ft)) return nullptr;
        timeName = cfg_.timeField;
    }
    const std::size_t n = std::size_t(msg.width) * msg.height;
    if (msg.height > 0 && (msg.row_step < std::size_t(msg.width) * msg.point_step ||
                           msg.data.size() < std::size_t(msg.height) * msg.row_step))
    {
        problem = "PointCloud2 data (" + std::to_string(msg.data.size()) +
                  " bytes) is shorter than its layout (height " + std::to_string(msg.height) +
                  " x row_step " + std::to_string(msg.row_step) + ", width " +
                  std::to_string(msg.width) + " x point_step " + std::to_string(msg.point_step) +
                  ")";
        return nullptr;
    }

    if (rep_ == CloudRepresentation::Auto)
        rep_ = ft.present() ? CloudRepresentation::VelodynePoints : CloudRepresentation::PointCloud;
    if (rep_ == CloudRepresentation::PointCloud && (ft.present() || fr.present()) &&
        droppedFields_.empty())
        droppedFields_ = std::string(fr.present() ? "ring" : "") +
                         (fr.present() && ft.present() ? ", " : "") +
                         (ft.present() ? "time (" + timeName + ")" : "");

    // Decode into reused buffers.
    const bool swap = msg.is_bigendian;
    x_.clear();
    y_.clear();
    z_.clear();
    i_.clear();
    ring_.clear();
    t_.clear();
    x_.reserve(n);
    y_.reserve(n);
    z_.reserve(n);
    if (fi.present()) i_.reserve(n);
    if (fr.present()) ring_.reserve(n);
    if (ft.present()) t_.reserve(n);
    for (uint32_t r = 0; r < msg.height; r++)
    {
        const uint8_t* row = msg.data.data() + std::size_t(r) * msg.row_step;
        for (uint32_t c = 0; c < msg.width; c++)
        {
            const uint8_t* p = row + std::size_t(c) * msg.point_step;
            const double x = readField(p, fx, swap), y = readField(p, fy, swap),
                         z = readField(p, fz, swap);
            if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
            {
                droppedNonFinite_++;
                continue;
            }
            x_.push_back(float(x));
            y_.push_back(float(y));
            z_.push_back(float(z));
            if (fi.present()) i_.push_back(float(readField(p, fi, swap)));
            if (fr.present()) ring_.push_back(int16_t(readField(p, fr, swap)));
            if (ft.present()) t_.push_back(readField(p, ft, swap));
        }
    }
    const std::size_t k = x_.size();
    const auto stamp = toMrptTime(msg.header.stamp.sec, msg.header.stamp.nsec);

    if (rep_ == CloudRepresentation::PointCloud)
    {
        auto obs = mrpt::obs::CObservationPointCloud::Create();
        obs->sensorLabel = cfg_.label;
        obs->timestamp = stamp;
        obs->sensorPose = sensorPose;
        if (fi.present())
        {
            auto m = mrpt::maps::CPointsMapXYZI::Create();
            m->resize(k);
            for (std::size_t j = 0; j < k; j++)
            {
                m->setPointFast(j, x_[j], y_[j], z_[j]);
                m->setPointIntensity(j, i_[j]);
            }
            obs->pointcloud = m;
        }
        else
        {
            auto m = mrpt::maps::CSimplePointsMap::Create();
            m->resize(k);
            for (std::size_t j = 0; j < k; j++) m->setPointFast(j, x_[j], y_[j], z_[j]);
            obs->pointcloud = m;
        }
        return obs;
    }

    auto obs = mrpt::obs::CObservationVelodyneScan::Create();
    obs->sensorLabel = cfg_.label;
    obs->timestamp = stamp;
    obs->originalReceivedTimestamp = stamp;
    obs->sensorPose = sensorPose;
    obs->minRange = cfg_.minRange;
    obs->maxRange = cfg_.maxRange;
    auto& pc = obs->point_cloud;
    pc.x = x_;
    pc.y = y_;
    pc.z = z_;
    pc.intensity.resize(k);
    for (std::size_t j = 0; j < k; j++)
    {
        const float v = fi.present() ? i_[j] : 0.0f;
        const float q = std::round(std::clamp(v, 0.0f, 255.0f));
        if (q != v && fi.present()) intensityChanged_++;
        pc.intensity[j] = static_cast<uint8_t>(q);
    }
    if (fr.present()) pc.laser_id = ring_;
    if (ft.present() && k > 0)
    {
        const double scale =
            cfg_.timeScale > 0 ? cfg_.timeScale : (isIntegerType(ft.datatype) ? 1e-9 : 1.0);
        const bool absolute =
            cfg_.timeOrigin == TimeOrigin::Absolute ||
            (cfg_.timeOrigin == TimeOrigin::Auto && std::abs(t_[0] * scale) > 1e5);
        const int64_t base = stamp.time_since_epoch().count();
        pc.timestamp.resize(k);
        for (std::size_t j = 0; j < k; j++)
        {
            const double s = t_[j] * scale;
            pc.timestamp[j] = absolute ? toMrptTime(s)
                                       : mrpt::Clock::time_point(mrpt::Clock::duration(
                                             base + std::llround(s * double(kTicksPerSecond))));
        }
    }
    return obs;
}

mrpt::obs::CObservation::Ptr imuToObservation(const sensor_msgs::Imu& msg, const std::string& label,
                                              const mrpt::poses::CPose3D& sensorPose)
{
    using namespace mrpt::obs;
    auto obs = CObservationIMU::Create();
    obs->sensorLabel = label;
    obs->timestamp = toMrptTime(msg.header.stamp.sec, msg.header.stamp.nsec);
    obs->sensorPose = sensorPose;
    const auto& q = msg.orientation;
    const double qn = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
    if (msg.orientation_covariance[0] != -1.0 && std::isfinite(qn) && qn > 1e-6)
    {
        const Eigen::Quaterniond e(q.w / qn, q.x / qn, q.y / qn, q.z / qn);
        obs->set(IMU_ORI_QUAT_X, e.x());
        obs->set(IMU_ORI_QUAT_Y, e.y());
        obs->set(IMU_ORI_QUAT_Z, e.z());
        obs->set(IMU_ORI_QUAT_W, e.w());
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.linear() = e.toRotationMatrix();
        const mrpt::poses::CPose3D p = toCPose3D(T);
        obs->set(IMU_YAW, p.yaw());
        obs->set(IMU_PITCH, p.pitch());
        obs->set(IMU_ROLL, p.roll());
    }
    if (msg.angular_velocity_covariance[0] != -1.0)
    {
        obs->set(IMU_WX, msg.angular_velocity.x);
        obs->set(IMU_WY, msg.angular_velocity.y);
        obs->set(IMU_WZ, msg.angular_velocity.z);
    }
    if (msg.linear_acceleration_covariance[0] != -1.0)
    {
        obs->set(IMU_X_ACC, msg.linear_acceleration.x);
        obs->set(IMU_Y_ACC, msg.linear_acceleration.y);
        obs->set(IMU_Z_ACC, msg.linear_acceleration.z);
    }
    return obs;
}

mrpt::obs::CObservation::Ptr odometryToObservation(const nav_msgs::Odometry& msg,
                                                   const std::string& label,
                                                   const mrpt::poses::CPose3D& sensorPose,
                                                   std::string& problem)
{
    const auto& p = msg.pose.pose.position;
    const auto& q = msg.pose.pose.orientation;
    const double qn = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !std::isfinite(qn) ||
        qn < 1e-6)
    {
        problem = "odometry pose is not finite or its quaternion is zero";
        return nullptr;
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond(q.w / qn, q.x / qn, q.y / qn, q.z / qn).toRotationMatrix();
    T.translation() = Eigen::Vector3d(p.x, p.y, p.z);
    auto obs = mrpt::obs::CObservationRobotPose::Create();
    obs->sensorLabel = label;
    obs->timestamp = toMrptTime(msg.header.stamp.sec, msg.header.stamp.nsec);
    obs->sensorPose = sensorPose;
    obs->pose.mean = toCPose3D(T);
    obs->pose.cov = rosPoseCovarianceToMrpt(msg.pose.covariance.data());
    return obs;
}

bool parseVelodyneScan(const uint8_t* bytes, std::size_t n, VelodyneScanMsg& out,
                       std::string& problem)
{
    const uint8_t* p = bytes;
    const uint8_t* end = bytes + n;
    bool ok = true;
    readU32(p, end, ok);  // header.seq
    out.sec = readU32(p, end, ok);
    out.nsec = readU32(p, end, ok);
    const uint32_t len = readU32(p, end, ok);
    if (!ok || std::size_t(end - p) < len)
    {
        problem = "VelodyneScan header is truncated";
        return false;
    }
    out.frameId.assign(reinterpret_cast<const char*>(p), len);
    p += len;
    const uint32_t np = readU32(p, end, ok);
    const std::size_t each = 8 + VelodyneScanMsg::kPacketBytes;
    if (!ok || std::size_t(end - p) / each < np)
    {
        problem = "VelodyneScan packet list is truncated";
        return false;
    }
    out.packetSec.resize(np);
    out.packetNsec.resize(np);
    out.data.resize(std::size_t(np) * VelodyneScanMsg::kPacketBytes);
    for (uint32_t i = 0; i < np; i++)
    {
        out.packetSec[i] = readU32(p, end, ok);
        out.packetNsec[i] = readU32(p, end, ok);
        std::memcpy(out.data.data() + std::size_t(i) * VelodyneScanMsg::kPacketBytes, p,
                    VelodyneScanMsg::kPacketBytes);
        p += VelodyneScanMsg::kPacketBytes;
    }
    return true;
}

mrpt::obs::CObservation::Ptr velodyneScanToObservation(const VelodyneScanMsg& msg,
                                                       const SensorConfig& cfg,
                                                       const mrpt::poses::CPose3D& sensorPose)
{
    using mrpt::obs::CObservationVelodyneScan;
    static_assert(
        sizeof(CObservationVelodyneScan::TVelodyneRawPacket) == VelodyneScanMsg::kPacketBytes,
        "MRPT's raw packet must be the 1206-byte Velodyne UDP payload");
    auto obs = CObservationVelodyneScan::Create();
    obs->sensorLabel = cfg.label;
    obs->timestamp = toMrptTime(msg.sec, msg.nsec);
    obs->originalReceivedTimestamp =
        msg.packets() ? toMrptTime(msg.packetSec[0], msg.packetNsec[0]) : obs->timestamp;
    obs->sensorPose = sensorPose;
    obs->minRange = cfg.minRange;
    obs->maxRange = cfg.maxRange;
    obs->calibration = mrpt::obs::VelodyneCalibration::LoadDefaultCalibration(cfg.velodyneModel);
    obs->scan_packets.resize(msg.packets());
    for (std::size_t i = 0; i < msg.packets(); i++)
        std::memcpy(&obs->scan_packets[i], msg.data.data() + i * VelodyneScanMsg::kPacketBytes,
                    VelodyneScanMsg::kPacketBytes);
    return obs;
}

}  // namespace locus::bag
