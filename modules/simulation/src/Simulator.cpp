#include <locus/common/Error.h>
#include <locus/simulation/Simulator.h>
#include <locus/simulation/Vlp16.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>

namespace locus::simulation
{
Dropout parseDropout(const std::string& spec)
{
    const auto bad = [&](const std::string& why)
    { return Error("--dropout '" + spec + "': " + why + " (expected LABEL:START:DURATION)"); };
    const auto c2 = spec.rfind(':');
    if (c2 == std::string::npos || c2 == 0) throw bad("missing ':'");
    const auto c1 = spec.rfind(':', c2 - 1);
    if (c1 == std::string::npos || c1 == 0) throw bad("missing ':'");
    Dropout d;
    d.label = spec.substr(0, c1);
    auto number = [&](const std::string& text, const char* what)
    {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || !std::isfinite(v) || v < 0)
            throw bad(std::string(what) + " '" + text +
                      "' is not a non-negative number of seconds");
        return v;
    };
    d.start = number(spec.substr(c1 + 1, c2 - c1 - 1), "start");
    d.duration = number(spec.substr(c2 + 1), "duration");
    return d;
}

Simulator::Simulator(const SimulationConfig& config)
    : config_(config), robot_(RobotModel::make(config.robot))
{
    if (!(config.startTime >= 0 && config.startTime < 4e9))
        throw Error("start time " + std::to_string(config.startTime) +
                    ": must be a UNIX time in [0, 4e9) s");
    const std::vector<std::string> labels = robot_.labels();
    for (const Dropout& d : config.dropouts)
        if (std::find(labels.begin(), labels.end(), d.label) == labels.end())
        {
            std::string known;
            for (const auto& l : labels) known += (known.empty() ? "" : ", ") + l;
            throw Error("--dropout: robot " + toString(config.robot) + " has no sensor '" +
                        d.label + "' (sensors: " + known + ")");
        }

    WorldParams wp;
    wp.length = config.length;
    wp.seed = config.seed;
    wp.pathHeight = robot_.baseHeight;
    wp.featuresPer100m = config.featuresPer100m;
    wp.straight = config.straight;
    wp.featurelessLength = config.featurelessLength;
    wp.featureLength = config.featureLength;
    world_ = makeWorld(config.world, wp);
    MotionParams mp = config.motion;
    if (mp.speed <= 0) mp.speed = robot_.nominalSpeed;
    motion_ = std::make_unique<RobotMotion>(*world_, mp);
    for (const LidarMount& m : robot_.lidars)
        lidars_.emplace_back(*world_, *motion_, m.label, m.pose, config.lidar, config.seed);
    if (!robot_.imuLabel.empty()) imu_.emplace(robot_.imuLabel, robot_.imu, config.seed);
    if (!robot_.odometryLabel.empty())
        odometry_.emplace(robot_.odometryLabel, robot_.odometry2dLabel, robot_.odometry,
                          config.seed);

    const double whole = std::floor(config.startTime);
    runStart_ = mrpt::Clock::fromDouble(whole) +
                std::chrono::microseconds(std::llround((config.startTime - whole) * 1e6));
}

Simulator::~Simulator() = default;

mrpt::Clock::time_point Simulator::stampAt(std::int64_t us) const
{
    return runStart_ + std::chrono::microseconds(us);
}

bool Simulator::dropped(const std::string& label, double t0, double t1) const
{
    for (const Dropout& d : config_.dropouts)
        if (d.label == label && t0 < d.start + d.duration &&
            (t1 > d.start || (t1 == t0 && t0 >= d.start)))
            return true;
    return false;
}

Simulator::Stats Simulator::run(const ObservationSink& observations, const PoseSink& groundTruth)
{
    if (ran_) throw Error("Simulator::run() can only be called once");
    ran_ = true;
    Stats stats;
    const std::int64_t endUs = static_cast<std::int64_t>(std::floor(motion_->duration() * 1e6));
    stats.duration = motion_->duration();
    stats.distance = motion_->distance(motion_->duration());

    // Streams: each lidar, then the IMU, then the odometry; the next event time of each.
    struct Stream
    {
        int kind;  // 0 lidar, 1 imu, 2 odometry
        std::size_t index;
        std::int64_t periodUs, phaseUs;
        std::uint64_t count = 0;
        std::int64_t nextUs() const
        {
            return phaseUs + static_cast<std::int64_t>(count) * periodUs;
        }
    };
    std::vector<Stream> streams;
    for (std::size_t i = 0; i < lidars_.size(); i++)
        streams.push_back({0, i, Vlp16::kSweepUs, robot_.lidars[i].phaseUs});
    if (imu_) streams.push_back({1, 0, std::llround(1e6 / imu_->params().rateHz), 0});
    if (odometry_) streams.push_back({2, 0, std::llround(1e6 / odometry_->params().rateHz), 0});

    std::vector<mrpt::obs::CObservation::Ptr> odomOut;
    std::int64_t lastGtUs = -1;
    while (true)
    {
        Stream* next = nullptr;
        for (Stream& s : streams)
        {
            const std::int64_t lastUs = s.nextUs() + (s.kind == 0 ? Vlp16::kSweepUs : 0);
            if (lastUs > endUs) continue;
            if (!next || s.nextUs() < next->nextUs()) next = &s;
        }
        if (!next) break;
        const std::int64_t us = next->nextUs();
        const double t = static_cast<double>(us) * 1e-6;
        const auto stamp = stampAt(us);
        if (next->kind == 0)
        {
            const LidarSimulator& lidar = lidars_[next->index];
            if (us != lastGtUs)
            {
                StampedPose gt;
                gt.t = mrpt::Clock::toDouble(stamp);
                gt.T = motion_->pose(t);
                groundTruth(gt);
                stats.groundTruth++;
                lastGtUs = us;
            }
            if (dropped(lidar.label(), t, t + Vlp16::kSweepUs * 1e-6))
            {
                stats.droppedSweeps++;
            }
            else
            {
                observations(lidar.sweep(us, next->count, runStart_));
                stats.sweeps++;
                stats.observations++;
                stats.lidarReturns += lidar.lastReturnCount();
            }
        }
        else if (next->kind == 1)
        {
            auto obs = imu_->sample(motion_->state(t), stamp);  // always: the biases walk on
            if (!dropped(imu_->label(), t, t))
            {
                observations(obs);
                stats.imu++;
                stats.observations++;
            }
        }
        else
        {
            odomOut.clear();
            odometry_->sample(motion_->state(t), stamp, odomOut);
            for (const auto& o : odomOut)
                if (!dropped(o->sensorLabel, t, t))
                {
                    observations(o);
                    stats.odometry++;
                    stats.observations++;
                }
        }
        next->count++;
    }
    return stats;
}

}  // namespace locus::simulation
