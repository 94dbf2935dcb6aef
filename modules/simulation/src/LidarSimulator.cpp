#include <locus/common/EnumNames.h>
#include <locus/common/Error.h>
#include <locus/common/Trajectory.h>
#include <locus/simulation/LidarSimulator.h>
#include <locus/simulation/Random.h>
#include <locus/simulation/Vlp16.h>
#include <mrpt/maps/CColouredPointsMap.h>
#include <mrpt/obs/CObservationRotatingScan.h>
#include <mrpt/obs/CObservationVelodyneScan.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace locus::simulation
{
namespace
{
constexpr auto kLidarFormatNames =
    makeEnumNames<LidarFormat>("lidar format", {{LidarFormat::Velodyne, "velodyne"},
                                                {LidarFormat::PointCloud, "pointcloud"},
                                                {LidarFormat::RotatingScan, "rotating"}});
}  // namespace

LidarFormat parseLidarFormat(const std::string& name)
{
    return kLidarFormatNames.parse(name);
}

std::string toString(LidarFormat f)
{
    return kLidarFormatNames.name(f);
}

LidarSimulator::LidarSimulator(const World& world, const RobotMotion& motion, std::string label,
                               const mrpt::poses::CPose3D& sensorPose, const LidarParams& params,
                               std::uint64_t seed)
    : world_(world),
      motion_(motion),
      label_(std::move(label)),
      sensorPose_(sensorPose),
      params_(params),
      seed_(seed)
{
    if (!(params.rangeNoise >= 0 && params.rangeNoise <= 1))
        throw Error("lidar " + label_ + ": range noise " + std::to_string(params.rangeNoise) +
                    " must be in [0, 1] m");
    if (!(params.minRange >= 0.1 && params.minRange < params.maxRange && params.maxRange <= 130))
        throw Error("lidar " + label_ + ": ranges [" + std::to_string(params.minRange) + ", " +
                    std::to_string(params.maxRange) + "] must satisfy 0.1 <= min < max <= 130 m");
    Vlp16::instance();  // build the ray table now, not inside the first sweep
}

mrpt::obs::CObservation::Ptr LidarSimulator::sweep(std::int64_t startUs, std::uint64_t sweepIndex,
                                                   mrpt::Clock::time_point runStart) const
{
    const Vlp16& g = Vlp16::instance();
    constexpr int kPerPacket = Vlp16::kFiringsPerPacket * Vlp16::kLasers;
    Rng rng = Rng::stream(seed_, label_, sweepIndex);
    const Eigen::Isometry3d bodySensor = toIsometry(sensorPose_);
    const bool velodyne = params_.format != LidarFormat::PointCloud;
    const auto stamp = runStart + std::chrono::microseconds(startUs);

    auto velo = mrpt::obs::CObservationVelodyneScan::Create();
    mrpt::maps::CColouredPointsMap::Ptr cloud;
    if (velodyne)
    {
        velo->scan_packets.resize(Vlp16::kPacketsPerSweep);
    }
    else
    {
        cloud = mrpt::maps::CColouredPointsMap::Create();
        cloud->reserve(Vlp16::kFiringsPerSweep * Vlp16::kLasers);
    }
    dist_.resize(kPerPacket);
    intensity_.resize(kPerPacket);
    range_.resize(kPerPacket);
    const std::int64_t runStartUs =
        std::chrono::duration_cast<std::chrono::microseconds>(runStart.time_since_epoch()).count();
    std::size_t returns = 0;
    RayHit hit;
    for (int p = 0; p < Vlp16::kPacketsPerSweep; p++)
    {
        const std::int64_t tUs = startUs + Vlp16::packetOffsetUs(p);
        const BodyState st = motion_.state(static_cast<double>(tUs) * 1e-6);
        const Eigen::Isometry3d worldSensor = st.pose * bodySensor;
        const Eigen::Matrix3d R = worldSensor.linear();
        RayStart shared;
        if (g.raysShareOrigin()) shared = world_.locate(worldSensor.translation(), st.s);
        for (int b = 0; b < Vlp16::kFiringsPerPacket; b++)
        {
            const int f = p * Vlp16::kFiringsPerPacket + b;
            for (int l = 0; l < Vlp16::kLasers; l++)
            {
                const int i = b * Vlp16::kLasers + l;
                const double noise = rng.gaussian(params_.rangeNoise);  // drawn for every ray
                dist_[i] = 0;
                intensity_[i] = 0;
                range_[i] = 0;
                const RayStart from = g.raysShareOrigin()
                                          ? shared
                                          : world_.locate(worldSensor * g.origin(f, l), st.s);
                const Eigen::Vector3d d = R * g.direction(f, l);
                if (!world_.castRay(from, d, params_.maxRange + 1.0, hit)) continue;
                const double r = hit.range + noise;
                if (r < params_.minRange || r > params_.maxRange) continue;
                const double cosInc = std::abs(d.dot(hit.normal));
                const double inten = 255.0 * hit.reflectivity * (0.3 + 0.7 * cosInc);
                intensity_[i] = static_cast<std::uint8_t>(std::clamp(std::lround(inten), 1L, 255L));
                dist_[i] = static_cast<std::uint16_t>(
                    std::min(65535L, std::lround(r / Vlp16::kDistanceResolution)));
                range_[i] = static_cast<float>(r);
                returns++;
            }
        }
        if (velodyne)
        {
            // GPS microseconds past the hour: the sweep start plus the nominal packet offset
            // (MRPT decodes it to packetOffsetUs(p), the time the packet was cast at).
            const std::uint32_t gps = static_cast<std::uint32_t>(
                (runStartUs + startUs + Vlp16::nominalPacketOffsetUs(p)) % 3600000000LL);
            Vlp16::encodePacket(p, dist_.data(), intensity_.data(), gps, velo->scan_packets[p]);
        }
        else
        {
            const float t = static_cast<float>(Vlp16::packetOffsetUs(p) * 1e-6);
            for (int b = 0; b < Vlp16::kFiringsPerPacket; b++)
                for (int l = 0; l < Vlp16::kLasers; l++)
                {
                    const int i = b * Vlp16::kLasers + l;
                    if (dist_[i] == 0) continue;
                    const int f = p * Vlp16::kFiringsPerPacket + b;
                    const Eigen::Vector3d q =
                        g.origin(f, l) + double(range_[i]) * g.direction(f, l);
                    cloud->insertPointRGB(static_cast<float>(q.x()), static_cast<float>(q.y()),
                                          static_cast<float>(q.z()), intensity_[i] / 255.0f, t,
                                          g.ring(l) / 15.0f);
                }
        }
    }
    lastReturns_ = returns;
    if (velodyne)
    {
        velo->timestamp = stamp;
        velo->originalReceivedTimestamp = stamp;
        velo->has_satellite_timestamp = true;
        velo->sensorLabel = label_;
        velo->sensorPose = sensorPose_;
        velo->minRange = params_.minRange;
        velo->maxRange = params_.maxRange;
        velo->calibration = g.calibration();
        if (params_.format == LidarFormat::RotatingScan)
        {
            auto rot = mrpt::obs::CObservationRotatingScan::Create();
            rot->fromVelodyne(*velo);  // MRPT's own converter (label, poses, stamps copied)
            return rot;
        }
        return velo;
    }
    auto pc = mrpt::obs::CObservationPointCloud::Create();
    pc->timestamp = stamp;
    pc->sensorLabel = label_;
    pc->sensorPose = sensorPose_;
    pc->pointcloud = cloud;
    return pc;
}

void readSimulatedCloud(const mrpt::obs::CObservationPointCloud& obs, PointCloud& out,
                        std::vector<int>* rings)
{
    const auto* m = dynamic_cast<const mrpt::maps::CColouredPointsMap*>(obs.pointcloud.get());
    if (!m)
        throw Error("observation '" + obs.sensorLabel +
                    "': not a simulated cloud (expected a CColouredPointsMap with "
                    "intensity/time/ring in its colour channels)");
    const std::size_t n = m->size();
    out.clear();
    out.reserve(n);
    out.intensity.resize(n);
    out.time.resize(n);
    if (rings) rings->resize(n);
    for (std::size_t i = 0; i < n; i++)
    {
        float x, y, z, r, gch, b;
        m->getPointRGB(i, x, y, z, r, gch, b);
        out.push_back(x, y, z);
        out.intensity[i] = std::round(r * 255.0f);
        out.time[i] = gch;
        if (rings) (*rings)[i] = static_cast<int>(std::lround(b * 15.0f));
    }
}

}  // namespace locus::simulation
