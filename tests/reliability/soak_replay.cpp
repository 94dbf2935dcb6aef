// locus-soak: a long replay of real scans through locus::LidarOdometry, sampling the process RSS.
//   locus-soak --scans DIR --params P.yaml --minutes M [--sample-every N] [--csv OUT.csv]
// The scans (KITTI .bin, e.g. the 80 balm_os0_indoor scans) are loaded once and replayed
// forwards then backwards (0..79, 78..0, 1..79, ...) with strictly increasing timestamps at the
// sequence's scan period, so every step is a real motion between consecutive scans and the robot
// keeps driving up and down the hall (the map window moves with it). Run by scripts/soak.sh.
#include <locus/common/CommandLine.h>
#include <locus/common/Error.h>
#include <locus/io/PointsMapConversion.h>
#include <locus/io/ScanReaders.h>
#include <locus/io/SequenceFiles.h>
#include <locus/odometry/LidarOdometry.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/system/datetime.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <numeric>
#include <vector>

namespace
{
double rssMB()
{
    std::ifstream f("/proc/self/statm");
    long pages = 0, resident = 0;
    f >> pages >> resident;
    return resident * double(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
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

int run(int argc, char** argv)
{
    TCLAP::CmdLine cmd("locus-soak: long replay of real scans with RSS sampling", ' ', "0.1");
    TCLAP::ValueArg<std::string> scansArg("", "scans", "folder of KITTI .bin scans", true, "",
                                          "DIR", cmd);
    TCLAP::ValueArg<std::string> paramsArg("", "params", "parameter file", true, "", "P.yaml", cmd);
    TCLAP::ValueArg<double> minutesArg("", "minutes", "duration (wall clock)", false, 60, "M", cmd);
    TCLAP::ValueArg<std::size_t> maxScansArg("", "max-scans", "stop after N scans (0: none)", false,
                                             0, "N", cmd);
    TCLAP::ValueArg<std::size_t> everyArg("", "sample-every", "RSS sample period (scans)", false,
                                          50, "N", cmd);
    TCLAP::ValueArg<double> periodArg("", "period", "scan period (s)", false, 0.5, "S", cmd);
    TCLAP::ValueArg<std::string> csvArg("", "csv", "samples CSV", false, "", "OUT.csv", cmd);
    locus::OneLineErrorOutput out;
    cmd.setOutput(&out);
    if (!cmd.parse(argc, argv)) return out.failed ? 1 : 0;
    if (everyArg.getValue() < 1) throw locus::Error("--sample-every: must be >= 1");

    const locus::OdometryParams params = locus::loadOdometryParams(paramsArg.getValue());
    const auto files = locus::listScanFiles(scansArg.getValue(), "bin");
    if (files.size() < 2) throw locus::Error(scansArg.getValue() + ": need at least 2 scans");
    std::vector<mrpt::obs::CObservationPointCloud::Ptr> scans;
    for (const auto& f : files)
    {
        auto obs = mrpt::obs::CObservationPointCloud::Create();
        obs->pointcloud = locus::toPointsMap(locus::readKittiBin(f));
        obs->sensorLabel = "lidar";
        scans.push_back(obs);
    }
    const double rssLoaded = rssMB();

    std::FILE* csv = nullptr;
    if (csvArg.isSet())
    {
        csv = std::fopen(csvArg.getValue().c_str(), "w");
        if (!csv) throw locus::Error(csvArg.getValue() + ": cannot open for writing");
        std::fputs("scans,elapsed_s,rss_mb,map_points,ms_mean,skipped\n", csv);
    }
    locus::LidarOdometry odom(params);
    const auto wall0 = std::chrono::steady_clock::now();
    const double seconds = 60.0 * minutesArg.getValue();
    const std::size_t every = everyArg.getValue(), maxScans = maxScansArg.getValue();
    const std::size_t cycle = 2 * (scans.size() - 1);
    std::vector<double> sx, sy, rss;
    double msWindow = 0, msMax = 0, rssFilled = -1;
    std::size_t fed = 0, posed = 0, filledAt = 0;
    double returnDrift = 0;
    auto elapsed = [&]
    { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count(); };
    while ((maxScans == 0 || fed < maxScans) && (fed % every != 0 || elapsed() < seconds))
    {
        auto& obs = scans[pingPong(fed, scans.size())];
        obs->timestamp = mrpt::Clock::fromDouble(1.0e9 + periodArg.getValue() * double(fed));
        posed += odom.process(obs);
        fed++;
        const auto st = odom.lastStats();
        msWindow += st.msTotal;
        msMax = std::max(msMax, st.msTotal);
        // Back at scan 0 after each forward-backward cycle: the pose should be the first one.
        if (fed % cycle == 1 && fed > 1) returnDrift = odom.currentPose().T.translation().norm();
        if (fed % every == 0)
        {
            const double r = rssMB(), t = elapsed();
            rss.push_back(r);
            // The window is full after two cycles (every place visited twice) or 10% of the run.
            if (rssFilled < 0 && fed >= 2 * cycle && t >= 0.1 * seconds)
            {
                rssFilled = r;
                filledAt = fed;
            }
            if (rssFilled >= 0)
            {
                sx.push_back(t / 3600.0);
                sy.push_back(r);
            }
            if (csv)
            {
                std::fprintf(csv, "%zu,%.1f,%.2f,%zu,%.2f,%zu\n", fed, t, r, st.mapPoints,
                             msWindow / double(every), odom.scansSkipped());
                std::fflush(csv);
            }
            msWindow = 0;
        }
    }
    if (csv) std::fclose(csv);
    const double wall = elapsed();
    const double rssEnd = rssMB();
    const double rssMax = rss.empty() ? rssEnd : *std::max_element(rss.begin(), rss.end());
    std::printf("soak: %zu scans fed in %.1f s (%.1f scans/s), %zu posed, %zu skipped\n", fed, wall,
                fed / std::max(wall, 1e-9), posed, odom.scansSkipped());
    std::printf("soak: ms per scan max %.1f; map %zu points\n", msMax, odom.localMap().size());
    std::printf("soak: RSS %.1f MB after loading the scans, %.1f MB end, %.1f MB max\n", rssLoaded,
                rssEnd, rssMax);
    if (rssFilled >= 0)
        std::printf(
            "soak: RSS after the window filled (scan %zu): %.1f MB -> end %.1f MB: growth %+.1f "
            "MB, slope %+.2f MB/h over %zu samples\n",
            filledAt, rssFilled, rssEnd, rssEnd - rssFilled, slope(sx, sy), sx.size());
    else
        std::printf("soak: too short for the window to fill (need %zu scans)\n", 2 * cycle);
    std::printf("soak: distance from the start at the last return to scan 0: %.3f m\n",
                returnDrift);
    const bool allProcessed = posed == fed && odom.scansSkipped() == 0;
    std::printf("soak: every scan processed: %s\n", allProcessed ? "yes" : "NO");
    return allProcessed ? 0 : 2;
}
}  // namespace

int main(int argc, char** argv)
{
    try
    {
        return run(argc, argv);
    }
    catch (const std::exception& e)
    {
        std::cerr << "error: " << e.what() << "\n";
        return 1;
    }
}
