// locus-simulate: a synthetic SubT run with exact ground truth.
//   locus-simulate --world tunnel|cave|urban --robot husky|spot --length M --out FILE.rawlog
//                  --out-gt FILE.tum [--seed N] [--speed M/S] [--yaw-rate-deg S]
//                  [--dropout LABEL:START:DURATION]... [--lidar-format
//                  velodyne|pointcloud|rotating]
//                  [--range-noise S] [--featureless-length M [--feature-length M]] ...
// Observations are streamed in timestamp order to an observation-only gzip rawlog; the TUM file
// holds the base_link pose at every lidar sweep timestamp (= sweep start). Same arguments, same
// bytes. Bad input prints one line "error: ..." on stderr and exits 1.
#include <locus/common/CommandLine.h>
#include <locus/common/Error.h>
#include <locus/common/Timing.h>
#include <locus/common/Trajectory.h>
#include <locus/io/RawlogWriter.h>
#include <locus/simulation/Simulator.h>

#include <cstdio>
#include <string>
#include <vector>

namespace
{
namespace sim = locus::simulation;

int run(int argc, char** argv)
{
    TCLAP::CmdLine cmd(
        "locus-simulate: deterministic synthetic underground run (procedural tunnel / cave / "
        "urban world, Husky with 3 VLP-16 + IMU + wheel odometry or Spot with 1 VLP-16 + "
        "kinematic odometry) with exact ground truth",
        ' ', "0.1");
    TCLAP::ValueArg<std::string> aWorld("", "world", "World: tunnel, cave or urban", true, "",
                                        "tunnel|cave|urban", cmd);
    TCLAP::ValueArg<std::string> aRobot("", "robot", "Robot: husky or spot", true, "", "husky|spot",
                                        cmd);
    TCLAP::ValueArg<double> aLength("", "length", "Distance to drive (m)", true, 0, "M", cmd);
    TCLAP::ValueArg<std::string> aOut("", "out", "Output rawlog (gzip, observation-only)", true, "",
                                      "FILE.rawlog", cmd);
    TCLAP::ValueArg<std::string> aOutGt(
        "", "out-gt",
        "Ground truth TUM: base_link pose in the world frame (= the start pose) at every lidar "
        "sweep timestamp (the sweep start)",
        true, "", "FILE.tum", cmd);
    TCLAP::ValueArg<unsigned long long> aSeed(
        "", "seed", "Seed of world, trajectory and noise (default 1)", false, 1, "N", cmd);
    TCLAP::ValueArg<double> aSpeed("", "speed", "Cruise speed (m/s, default: the robot's, 1.0)",
                                   false, 0, "M/S", cmd);
    TCLAP::ValueArg<double> aYawRate(
        "", "yaw-rate-deg",
        "Fast-yaw segments: every --spin-every metres stop and turn 360 deg on the spot with the "
        "yaw rate peaking at S deg/s (default 0: none)",
        false, 0, "S", cmd);
    TCLAP::ValueArg<double> aSpinEvery("", "spin-every", "Metres between spins (default 25)", false,
                                       25, "M", cmd);
    TCLAP::MultiArg<std::string> aDropout(
        "", "dropout",
        "No observations of sensor LABEL in [START, START + DURATION) seconds after the run "
        "start (repeatable). Labels: husky lidar_top lidar_front lidar_rear imu wheel_odom "
        "wheel_odom_2d; spot lidar kinematic_odom",
        false, "LABEL:START:DURATION", cmd);
    TCLAP::ValueArg<std::string> aFormat(
        "", "lidar-format",
        "velodyne (default): CObservationVelodyneScan with VLP-16 data packets, per-point time "
        "from generatePointCloud(); pointcloud: CObservationPointCloud of a CColouredPointsMap "
        "with R = intensity/255, G = point time (s after the observation), B = ring/15; "
        "rotating: CObservationRotatingScan by MRPT's fromVelodyne()",
        false, "velodyne", "velodyne|pointcloud|rotating", cmd);
    TCLAP::ValueArg<double> aNoise("", "range-noise", "Range noise sigma (m, default 0.01)", false,
                                   0.01, "S", cmd);
    TCLAP::ValueArg<double> aFeatures(
        "", "features-per-100m",
        "Tunnel wall boxes / urban wall cabinets per 100 m (default 4; 0: a perfectly "
        "self-similar tunnel)",
        false, 4, "N", cmd);
    TCLAP::ValueArg<double> aFeatureless(
        "", "featureless-length",
        "Tunnel only: featureless stretches of M metres (no wall boxes) alternating with "
        "--feature-length metres with them, the first one --feature-length past the start "
        "(default 0: none)",
        false, 0, "M", cmd);
    TCLAP::ValueArg<double> aFeatureLength(
        "", "feature-length",
        "Tunnel only: metres with wall boxes before and between featureless stretches "
        "(default 100)",
        false, 100, "M", cmd);
    TCLAP::SwitchArg aStraight("", "straight", "Tunnel without bends", cmd);
    TCLAP::ValueArg<double> aStart("", "start-time",
                                   "UNIX time of the run start (default 1700000000)", false,
                                   1700000000.0, "T", cmd);
    TCLAP::ValueArg<int> aCompression("", "compression", "gzip level 0..9 (default 1)", false, 1,
                                      "L", cmd);
    TCLAP::SwitchArg aQuiet("", "quiet", "No progress output", cmd);

    locus::OneLineErrorOutput output(
        "locus-simulate --world tunnel --robot husky --length 100 --out tunnel.rawlog --out-gt "
        "tunnel_gt.tum");
    cmd.setOutput(&output);
    if (!cmd.parse(argc, argv)) return output.failed ? 1 : 0;

    sim::SimulationConfig cfg;
    cfg.world = sim::parseWorldKind(aWorld.getValue());
    cfg.robot = sim::parseRobotKind(aRobot.getValue());
    cfg.length = aLength.getValue();
    cfg.seed = aSeed.getValue();
    cfg.motion.speed = aSpeed.getValue();
    cfg.motion.spinYawRateDeg = aYawRate.getValue();
    cfg.motion.spinEvery = aSpinEvery.getValue();
    for (const auto& d : aDropout.getValue()) cfg.dropouts.push_back(sim::parseDropout(d));
    cfg.lidar.format = sim::parseLidarFormat(aFormat.getValue());
    cfg.lidar.rangeNoise = aNoise.getValue();
    cfg.featuresPer100m = aFeatures.getValue();
    cfg.straight = aStraight.getValue();
    cfg.featurelessLength = aFeatureless.getValue();
    cfg.featureLength = aFeatureLength.getValue();
    cfg.startTime = aStart.getValue();
    if (cfg.straight && cfg.world != sim::WorldKind::Tunnel)
        throw locus::Error("--straight: only for --world tunnel");
    if ((aFeatureless.isSet() || aFeatureLength.isSet()) && cfg.world != sim::WorldKind::Tunnel)
        throw locus::Error("--featureless-length / --feature-length: only for --world tunnel");

    const auto t0 = locus::MonotonicClock::now();
    sim::Simulator simulator(cfg);
    locus::RawlogWriter rawlog(aOut.getValue(), aCompression.getValue());
    locus::TumWriter gt(aOutGt.getValue());
    const bool quiet = aQuiet.getValue();
    const double duration = simulator.motion().duration();
    if (!quiet)
        std::printf("locus-simulate: %s world, %s, %.1f m in %.1f s (seed %llu, %s lidar format)\n",
                    aWorld.getValue().c_str(), aRobot.getValue().c_str(), cfg.length, duration,
                    static_cast<unsigned long long>(cfg.seed), aFormat.getValue().c_str());
    int lastDecile = 0;
    const double startUnix = mrpt::Clock::toDouble(simulator.runStart());
    const auto stats = simulator.run(
        [&](const mrpt::obs::CObservation::Ptr& obs)
        {
            rawlog.write(obs);
            if (quiet) return;
            const int decile = static_cast<int>(
                10 * (mrpt::Clock::toDouble(obs->timestamp) - startUnix) / duration);
            if (decile > lastDecile)
            {
                lastDecile = decile;
                const double el = locus::msSince(t0) / 1e3;
                std::printf("  %3d %%  %.1f s elapsed\n", 10 * decile, el);
                std::fflush(stdout);
            }
        },
        [&](const locus::StampedPose& p) { gt.write(p); });
    rawlog.close();
    const double secs = locus::msSince(t0) / 1e3;
    std::printf(
        "locus-simulate: %zu observations (%zu lidar sweeps, %zu dropped; %zu IMU; %zu odometry), "
        "%zu ground-truth poses, %.1f m in %.1f s of sensor time; %.3g returns/sweep; "
        "generated in %.1f s\n",
        stats.observations, stats.sweeps, stats.droppedSweeps, stats.imu, stats.odometry,
        stats.groundTruth, stats.distance, stats.duration,
        stats.sweeps ? double(stats.lidarReturns) / stats.sweeps : 0.0, secs);
    return 0;
}
}  // namespace

int main(int argc, char** argv)
{
    return locus::runApp(argc, argv, run);
}
