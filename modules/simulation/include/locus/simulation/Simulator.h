#pragma once
// A whole synthetic run: world, robot, trajectory and every sensor, in timestamp order.
#include <locus/common/Trajectory.h>
#include <locus/simulation/ImuSimulator.h>
#include <locus/simulation/LidarSimulator.h>
#include <locus/simulation/OdometrySimulator.h>
#include <locus/simulation/RobotModel.h>
#include <locus/simulation/RobotMotion.h>
#include <locus/simulation/World.h>
#include <locus/simulation/WorldParams.h>
#include <mrpt/core/Clock.h>
#include <mrpt/obs/CObservation.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace locus::simulation
{
/// No observation from sensor `label` whose data falls in [start, start + duration) seconds
/// after the run start (a lidar sweep is dropped when its 0.1 s overlap the window).
struct Dropout
{
    std::string label;
    double start = 0, duration = 0;
};
/// "LABEL:START:DURATION" (seconds); throws locus::Error naming the spec on a bad one.
Dropout parseDropout(const std::string& spec);

struct SimulationConfig
{
    WorldKind world = WorldKind::Tunnel;
    RobotKind robot = RobotKind::Husky;
    double length = 100;           ///< metres driven
    std::uint64_t seed = 1;        ///< world, trajectory and all noise derive from it
    double featuresPer100m = 4;    ///< see WorldParams
    bool straight = false;         ///< tunnel without bends
    double featurelessLength = 0;  ///< see WorldParams (tunnel only)
    double featureLength = 100;    ///< see WorldParams (tunnel only)
    MotionParams motion;           ///< motion.speed <= 0: the robot's nominal speed
    LidarParams lidar;
    std::vector<Dropout> dropouts;
    double startTime = 1700000000.0;  ///< UNIX time of the run start (s)
};

/// Builds the world, the robot and its trajectory, then streams every observation in timestamp
/// order (ties: lidars, IMU, odometry) to a sink, with constant memory: lidar sweeps every 0.1 s
/// per lidar (timestamp = sweep start, each lidar with its phase), IMU at its rate, odometry at
/// its rate, over the whole trajectory (standstills included). The ground truth is the body
/// (base_link) pose at every lidar sweep timestamp, dropped sweeps included.
/// Everything is a function of the configuration: the same config gives identical output.
class Simulator
{
   public:
    explicit Simulator(const SimulationConfig& config);
    ~Simulator();

    using ObservationSink = std::function<void(const mrpt::obs::CObservation::Ptr&)>;
    using PoseSink = std::function<void(const StampedPose&)>;

    struct Stats
    {
        std::size_t observations = 0, sweeps = 0, droppedSweeps = 0, imu = 0, odometry = 0;
        std::size_t groundTruth = 0, lidarReturns = 0;
        double duration = 0, distance = 0;  ///< s, m
    };
    /// Generates the run; call once.
    Stats run(const ObservationSink& observations, const PoseSink& groundTruth);

    const World& world() const { return *world_; }
    const RobotMotion& motion() const { return *motion_; }
    const RobotModel& robot() const { return robot_; }
    const SimulationConfig& config() const { return config_; }
    mrpt::Clock::time_point runStart() const { return runStart_; }
    /// Absolute timestamp of a time in microseconds after the run start.
    mrpt::Clock::time_point stampAt(std::int64_t us) const;

   private:
    bool dropped(const std::string& label, double t0, double t1) const;

    SimulationConfig config_;
    RobotModel robot_;
    std::unique_ptr<World> world_;
    std::unique_ptr<RobotMotion> motion_;
    std::vector<LidarSimulator> lidars_;
    std::optional<ImuSimulator> imu_;
    std::optional<OdometrySimulator> odometry_;
    mrpt::Clock::time_point runStart_;
    bool ran_ = false;
};

}  // namespace locus::simulation
