// locus-soak: a long run through locus::LidarOdometry, sampling the process RSS. Two sources:
//   locus-soak --synthetic [--world W] [--robot R] [--sim-seconds S] --params P.yaml
//              [--sample-every N] [--csv OUT.csv]
//     The simulation library in process (locus::simulation::Simulator, as locus-simulate): a
//     robot drives a procedural world for S seconds of sensor time (default 3600 s = 36 000
//     lidar cycles at 10 Hz, a 3.6 km tunnel at the Husky's 1 m/s) and every observation
//     (lidar sweeps, IMU, odometry) goes straight into the odometry, with no rawlog.
//   locus-soak --scans DIR --params P.yaml --minutes M [--sample-every N] [--csv OUT.csv]
//     The scans (KITTI .bin, e.g. the 80 balm_os0_indoor scans) are loaded once and replayed
//     forwards then backwards (0..79, 78..0, 1..79, ...) with strictly increasing timestamps at
//     the sequence's scan period, so every step is a real motion between consecutive scans and
//     the robot keeps driving up and down the hall (the map window moves with it).
// Both report the RSS growth after the map window has filled (MB per 1000 scans, least squares
// over the samples) and whether every scan was processed (exit 2 if not). Run by scripts/soak.sh.
#include <locus/common/CommandLine.h>
#include <locus/common/Error.h>
#include <locus/common/Timing.h>
#include <locus/io/PointsMapConversion.h>
#include <locus/io/ScanReaders.h>
#include <locus/io/SequenceFiles.h>
#include <locus/odometry/LidarOdometry.h>
#include <locus/simulation/Simulator.h>
#include <malloc.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/obs/CObservationVelodyneScan.h>
#include <mrpt/system/datetime.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <numeric>
#include <vector>

namespace
{
namespace sim = locus::simulation;

double rssMB()
{
    std::ifstream f("/proc/self/statm");
    long pages = 0, resident = 0;
    f >> pages >> resident;
    return resident * double(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

}  // namespace

// Provided by the sanitizer runtimes (ASan, LSan, TSan): bytes currently allocated by the program.
extern "C" std::size_t __sanitizer_get_current_allocated_bytes() __attribute__((weak));

namespace
{
/// Live heap (MB): what the program holds, whatever the allocator keeps mapped (RSS also counts
/// freed memory the allocator has not returned to the system, and code and stacks).
double heapMB()
{
    if (__sanitizer_get_current_allocated_bytes)
        return double(__sanitizer_get_current_allocated_bytes()) / (1024.0 * 1024.0);
    const struct mallinfo2 mi = mallinfo2();
    return double(mi.uordblks + mi.hblkhd) / (1024.0 * 1024.0);
}

/// Least-squares slope of y over x.
double slope(const std::vector<double>& x, const std::vector<double>& y)
{
    const std::size_t n = x.size();
    if (n < 2) return 0;
    const double mx = std::accumulate(x.begin(), x.end(), 0.0) / n;
    const double my = std::accumulate(y.begin(), y.end(), 0.0) / n;
    double sxy = 0, sxx = 0;
    for (std::size_t i = 0; i < n; i++)
    {
        sxy += (x[i] - mx) * (y[i] - my);
        sxx += (x[i] - mx) * (x[i] - mx);
    }
    return sxx > 0 ? sxy / sxx : 0;
}

/// Scan index of replay step i in the forward-backward order over n scans.
std::size_t pingPong(std::size_t i, std::size_t n)
{
    const std::size_t period = 2 * (n - 1);
    const std::size_t p = i % period;
    return p < n ? p : period - p;
}

/// RSS samples every `every` scans into a CSV, and the growth after the window has filled.
class RssSampler
{
   public:
    RssSampler(std::size_t every, const std::string& csvPath) : every_(every)
    {
        if (every_ < 1) throw locus::Error("--sample-every: must be >= 1");
        if (!csvPath.empty())
        {
            csv_ = std::fopen(csvPath.c_str(), "w");
            if (!csv_) throw locus::Error(csvPath + ": cannot open for writing");
            std::fputs(
                "scans,sensor_s,elapsed_s,rss_mb,heap_mb,map_points,ms_mean,ms_max,skipped,"
                "distance_m\n",
                csv_);
        }
    }
    ~RssSampler()
    {
        if (csv_) std::fclose(csv_);
    }
    RssSampler(const RssSampler&) = delete;
    RssSampler& operator=(const RssSampler&) = delete;

    double elapsed() const { return locus::msSince(wall0_) / 1e3; }
    std::size_t every() const { return every_; }

    /// After each completed scan (posed or skipped): `scans` completed so far; `filled` says
    /// whether the map window counts as full from now on.
    void afterScan(std::size_t scans, const locus::LidarOdometry& odom, double sensorSeconds,
                   double distance, bool filled)
    {
        const locus::ScanStats st = odom.lastStats();
        msWindow_ += st.msTotal;
        msWindowMax_ = std::max(msWindowMax_, st.msTotal);
        msMax_ = std::max(msMax_, st.msTotal);
        if (scans % every_ != 0) return;
        const double r = rssMB(), h = heapMB(), t = elapsed();
        rssMax_ = std::max(rssMax_, r);
        if (filled && filledAt_ == 0)
        {
            filledAt_ = scans;
            rssFilled_ = r;
            heapFilled_ = h;
        }
        if (filledAt_ > 0)
        {
            sx_.push_back(double(scans) / 1000.0);
            sy_.push_back(r);
            sheap_.push_back(h);
            sh_.push_back(t / 3600.0);
        }
        if (csv_)
        {
            std::fprintf(csv_, "%zu,%.1f,%.1f,%.2f,%.2f,%zu,%.2f,%.2f,%zu,%.1f\n", scans,
                         sensorSeconds, t, r, h, st.mapPoints, msWindow_ / double(every_),
                         msWindowMax_, odom.scansSkipped(), distance);
            std::fflush(csv_);
        }
        msWindow_ = msWindowMax_ = 0;
    }

    /// Prints the RSS lines; the caller prints the rest.
    void report(double rssStart) const
    {
        const double rssEnd = rssMB();
        std::printf("soak: ms per scan max %.1f\n", msMax_);
        std::printf("soak: RSS %.1f MB at the start, %.1f MB end, %.1f MB max\n", rssStart, rssEnd,
                    std::max(rssMax_, rssEnd));
        if (filledAt_ > 0)  // then every sample list has at least the one taken at filledAt_
        {
            std::printf(
                "soak: RSS after the window filled (scan %zu): %.1f MB -> end %.1f MB: growth "
                "%+.1f MB; slope %+.3f MB per 1000 scans (%+.2f MB per wall hour) over %zu "
                "samples\n",
                filledAt_, rssFilled_, rssEnd, rssEnd - rssFilled_, slope(sx_, sy_),
                slope(sh_, sy_), sx_.size());
            std::printf(
                "soak: live heap after the window filled: %.1f MB -> end %.1f MB: slope "
                "%+.3f MB per 1000 scans\n",
                heapFilled_, sheap_.back(), slope(sx_, sheap_));
        }
        else
            std::printf("soak: too short for the window to fill\n");
    }

   private:
    std::size_t every_;
    std::FILE* csv_ = nullptr;
    locus::MonotonicClock::time_point wall0_ = locus::MonotonicClock::now();
    std::vector<double> sx_, sy_, sh_, sheap_;  // scans/1000, RSS, wall hours, live heap
    double msWindow_ = 0, msWindowMax_ = 0, msMax_ = 0, rssFilled_ = 0, rssMax_ = 0,
           heapFilled_ = 0;
    std::size_t filledAt_ = 0;
};

struct Options
{
    std::string params, csv;
    std::size_t every = 50, maxScans = 0;
};

int replay(const Options& o, const std::string& scanDir, double minutes, double period)
{
    const locus::OdometryParams params = locus::loadOdometryParams(o.params);
    const auto files = locus::listScanFiles(scanDir, "bin");
    if (files.size() < 2) throw locus::Error(scanDir + ": need at least 2 scans");
    std::vector<mrpt::obs::CObservationPointCloud::Ptr> scans;
    for (const auto& f : files)
    {
        auto obs = mrpt::obs::CObservationPointCloud::Create();
        obs->pointcloud = locus::toPointsMap(locus::readKittiBin(f));
        obs->sensorLabel = "lidar";
        scans.push_back(obs);
    }
    const double rssLoaded = rssMB();
    RssSampler sampler(o.every, o.csv);
    locus::LidarOdometry odom(params);
    const double seconds = 60.0 * minutes;
    const std::size_t cycle = 2 * (scans.size() - 1);
    std::size_t fed = 0, posed = 0;
    double returnDrift = 0;
    while ((o.maxScans == 0 || fed < o.maxScans) &&
           (fed % o.every != 0 || sampler.elapsed() < seconds))
    {
        auto& obs = scans[pingPong(fed, scans.size())];
        const double stamp = period * double(fed);
        obs->timestamp = mrpt::Clock::fromDouble(1.0e9 + stamp);
        posed += odom.process(obs);
        fed++;
        // Back at scan 0 after each forward-backward cycle: the pose should be the first one.
        if (fed % cycle == 1 && fed > 1) returnDrift = odom.currentPose().T.translation().norm();
        // The window is full after two cycles (every place visited twice) or 10% of the run.
        sampler.afterScan(fed, odom, stamp, 0.0,
                          fed >= 2 * cycle && sampler.elapsed() >= 0.1 * seconds);
    }
    const double wall = sampler.elapsed();
    std::printf("soak: %zu scans fed in %.1f s (%.1f scans/s), %zu posed, %zu skipped\n", fed, wall,
                fed / std::max(wall, 1e-9), posed, odom.scansSkipped());
    std::printf("soak: map %zu points\n", odom.localMap().size());
    sampler.report(rssLoaded);
    std::printf("soak: distance from the start at the last return to scan 0: %.3f m\n",
                returnDrift);
    const bool allProcessed = posed == fed && odom.scansSkipped() == 0;
    std::printf("soak: every scan processed: %s\n", allProcessed ? "yes" : "NO");
    return allProcessed ? 0 : 2;
}

/// Thrown by the observation sink to end the simulation at the requested sensor time.
struct EndOfSoak
{
};

int synthetic(const Options& o, sim::SimulationConfig cfg, double simSeconds)
{
    const locus::OdometryParams params = locus::loadOdometryParams(o.params);
    if (!(simSeconds > 0)) throw locus::Error("--sim-seconds: must be > 0");
    const sim::RobotModel robot = sim::RobotModel::make(cfg.robot);
    const double speed = cfg.motion.speed > 0 ? cfg.motion.speed : robot.nominalSpeed;
    // Drive a bit farther than simSeconds at cruise speed (ramps, standstills, slower bends) and
    // stop the stream at simSeconds.
    cfg.length = speed * simSeconds;
    const auto t0 = locus::MonotonicClock::now();
    sim::Simulator simulator(cfg);
    const double simDuration = simulator.motion().duration();
    const double buildSeconds = locus::msSince(t0) / 1e3;
    std::printf(
        "soak: synthetic %s world, %s, %.0f m planned (%.1f s of motion; world built in "
        "%.1f s), soak over the first %.1f s of sensor time\n",
        sim::toString(cfg.world).c_str(), sim::toString(cfg.robot).c_str(), cfg.length, simDuration,
        buildSeconds, simSeconds);
    const double rssStart = rssMB();
    RssSampler sampler(o.every, o.csv);
    locus::LidarOdometry odom(params);
    const std::string& cycleLabel = robot.lidars.front().label;
    const double runStart = mrpt::Clock::toDouble(simulator.runStart());
    // The window counts as full once the robot has driven past two window sizes and a recentre
    // (everything of the first window has been cropped at least once) and after 10 % of the run.
    const double fillDistance = 2 * params.map.windowHalfSize + params.map.recenterDistance;
    const auto fillScans = static_cast<std::size_t>(std::ceil(0.1 * simSeconds * 10));
    std::size_t produced = 0, posed = 0, completed = 0, lidarObs = 0, otherObs = 0;
    double lastSensorT = 0;
    int lastDecile = 0;
    auto account = [&](bool gotPose)
    {
        posed += gotPose;
        const std::size_t done = posed + odom.scansSkipped();
        if (done == completed) return;
        completed = done;
        const double dist = simulator.motion().distance(lastSensorT);
        sampler.afterScan(completed, odom, lastSensorT, dist,
                          completed >= fillScans && dist >= fillDistance);
        const int decile = static_cast<int>(10 * lastSensorT / simSeconds);
        if (decile > lastDecile)
        {
            lastDecile = decile;
            std::printf("soak: %3d %%  %zu scans, %.1f s elapsed, RSS %.1f MB\n", 10 * decile,
                        completed, sampler.elapsed(), rssMB());
            std::fflush(stdout);
        }
    };
    try
    {
        simulator.run(
            [&](const mrpt::obs::CObservation::Ptr& obs)
            {
                const double t = mrpt::Clock::toDouble(obs->timestamp) - runStart;
                if (t >= simSeconds || (o.maxScans > 0 && completed >= o.maxScans))
                    throw EndOfSoak{};
                lastSensorT = t;
                if (dynamic_cast<const mrpt::obs::CObservationVelodyneScan*>(obs.get()) ||
                    dynamic_cast<const mrpt::obs::CObservationPointCloud*>(obs.get()))
                {
                    lidarObs++;
                    if (obs->sensorLabel == cycleLabel) produced++;
                }
                else
                    otherObs++;
                account(odom.process(obs));
            },
            [](const locus::StampedPose&) {});
    }
    catch (const EndOfSoak&)
    {
    }
    account(odom.flush());
    const double wall = sampler.elapsed();
    const Eigen::Isometry3d truth = simulator.motion().pose(lastSensorT);
    const Eigen::Isometry3d est = odom.currentPose().T;
    const double dist = simulator.motion().distance(lastSensorT);
    const double endError = (est.translation() - truth.translation()).norm();
    std::printf(
        "soak: %.1f s of sensor time, %.1f m driven: %zu lidar cycles produced (%zu lidar "
        "sweeps, %zu IMU/odometry observations), %zu scans posed, %zu skipped, in %.1f s "
        "(%.1f scans/s)\n",
        lastSensorT, dist, produced, lidarObs, otherObs, posed, odom.scansSkipped(), wall,
        completed / std::max(wall, 1e-9));
    std::printf("soak: map %zu points; lidar health events %zu\n", odom.localMap().size(),
                odom.lidarEvents().size());
    sampler.report(rssStart);
    std::printf("soak: end position error %.2f m (%.3f %% of the distance)\n", endError,
                dist > 0 ? 100 * endError / dist : 0.0);
    const bool allProcessed = posed == produced && odom.scansSkipped() == 0 && produced > 0;
    std::printf("soak: every scan processed: %s (%zu of %zu)\n", allProcessed ? "yes" : "NO", posed,
                produced);
    return allProcessed ? 0 : 2;
}

int run(int argc, char** argv)
{
    TCLAP::CmdLine cmd(
        "locus-soak: long odometry run (synthetic or replayed scans) with RSS "
        "sampling",
        ' ', "0.2");
    TCLAP::SwitchArg synthArg("", "synthetic", "simulate the data in process (locus::simulation)",
                              cmd);
    TCLAP::ValueArg<std::string> scansArg("", "scans", "replay: folder of KITTI .bin scans", false,
                                          "", "DIR", cmd);
    TCLAP::ValueArg<std::string> paramsArg("", "params", "parameter file", true, "", "P.yaml", cmd);
    TCLAP::ValueArg<double> minutesArg("", "minutes", "replay: duration (wall clock)", false, 60,
                                       "M", cmd);
    TCLAP::ValueArg<double> periodArg("", "period", "replay: scan period (s)", false, 0.5, "S",
                                      cmd);
    TCLAP::ValueArg<double> simSecondsArg(
        "", "sim-seconds", "synthetic: sensor time (s, default 3600)", false, 3600, "S", cmd);
    TCLAP::ValueArg<std::string> worldArg("", "world", "synthetic: tunnel (default), cave, urban",
                                          false, "tunnel", "W", cmd);
    TCLAP::ValueArg<std::string> robotArg("", "robot", "synthetic: husky (default) or spot", false,
                                          "husky", "R", cmd);
    TCLAP::ValueArg<unsigned long long> seedArg("", "seed", "synthetic: seed (default 1)", false, 1,
                                                "N", cmd);
    TCLAP::ValueArg<double> speedArg("", "speed", "synthetic: cruise speed (m/s, default robot's)",
                                     false, 0, "M/S", cmd);
    TCLAP::ValueArg<std::size_t> maxScansArg("", "max-scans", "stop after N scans (0: none)", false,
                                             0, "N", cmd);
    TCLAP::ValueArg<std::size_t> everyArg("", "sample-every", "RSS sample period (scans)", false,
                                          50, "N", cmd);
    TCLAP::ValueArg<std::string> csvArg("", "csv", "samples CSV", false, "", "OUT.csv", cmd);
    locus::OneLineErrorOutput out;
    cmd.setOutput(&out);
    if (!cmd.parse(argc, argv)) return out.failed ? 1 : 0;
    Options o;
    o.params = paramsArg.getValue();
    o.csv = csvArg.getValue();
    o.every = everyArg.getValue();
    o.maxScans = maxScansArg.getValue();
    if (o.every < 1) throw locus::Error("--sample-every: must be >= 1");
    if (synthArg.getValue() == scansArg.isSet())
        throw locus::Error("command line: give exactly one of --synthetic and --scans DIR");
    if (scansArg.isSet())
        return replay(o, scansArg.getValue(), minutesArg.getValue(), periodArg.getValue());
    sim::SimulationConfig cfg;
    cfg.world = sim::parseWorldKind(worldArg.getValue());
    cfg.robot = sim::parseRobotKind(robotArg.getValue());
    cfg.seed = seedArg.getValue();
    cfg.motion.speed = speedArg.getValue();
    return synthetic(o, cfg, simSecondsArg.getValue());
}
}  // namespace

int main(int argc, char** argv)
{
    std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress lines before the leak report in a log
    return locus::runApp(argc, argv, run);
}
