// pointclouds2rawlog: converts a folder of lidar scans into an MRPT rawlog of
// mrpt::obs::CObservationPointCloud (one per scan), optionally writing the ground truth (KITTI
// poses) as a TUM file with the same timestamps.
#include <locus/common/CommandLine.h>
#include <locus/common/Error.h>
#include <locus/common/Trajectory.h>
#include <locus/io/PointsMapConversion.h>
#include <locus/io/RawlogWriter.h>
#include <locus/io/ScanReaders.h>
#include <locus/io/SequenceFiles.h>
#include <mrpt/3rdparty/tclap/CmdLine.h>
#include <mrpt/core/Clock.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/poses/CPose3D.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace
{
/// TCLAP output that reports a command-line error as one `error: ...` line.
class OneLineOutput : public TCLAP::StdOutput
{
   public:
    bool failed = false;
    void failure(TCLAP::CmdLineInterface&, TCLAP::ArgException& e) override
    {
        failed = true;
        std::string id = e.argId();
        const auto b = id.find_first_not_of(' ');
        id = b == std::string::npos ? "" : id.substr(b);
        std::cerr << "error: " << (id.empty() ? "" : id + ": ") << e.error() << " (see --help)\n";
    }
};

/// Keeps every n-th point (0, n, 2n, ...) of all channels in use.
void decimate(locus::PointCloud& c, std::size_t n)
{
    if (n <= 1) return;
    const bool withI = c.hasIntensity(), withT = c.hasTime(), withN = c.hasNormals();
    std::size_t k = 0;
    for (std::size_t i = 0; i < c.size(); i += n, k++)
    {
        c.x[k] = c.x[i];
        c.y[k] = c.y[i];
        c.z[k] = c.z[i];
        if (withI) c.intensity[k] = c.intensity[i];
        if (withT) c.time[k] = c.time[i];
        if (withN)
        {
            c.nx[k] = c.nx[i];
            c.ny[k] = c.ny[i];
            c.nz[k] = c.nz[i];
        }
    }
    c.resize(k);
}

/// "x y z yaw pitch roll" (metres, degrees) -> CPose3D.
mrpt::poses::CPose3D parseSensorPose(const std::string& s)
{
    std::istringstream ss(s);
    double v[6];
    for (double& x : v)
        if (!(ss >> x) || !std::isfinite(x))
            throw locus::Error("--sensor-pose '" + s +
                               "': expected 6 numbers \"x y z yaw pitch roll\"");
    std::string extra;
    if (ss >> extra) throw locus::Error("--sensor-pose '" + s + "': more than 6 values");
    const double d2r = M_PI / 180.0;
    return mrpt::poses::CPose3D(v[0], v[1], v[2], v[3] * d2r, v[4] * d2r, v[5] * d2r);
}

/// Scan time from a file name that is an integer count of nanoseconds (> 1e15, as in the
/// nebula/Argoverse data), or nothing.
std::optional<double> nanosecondName(const std::string& path)
{
    const std::string stem = std::filesystem::path(path).stem().string();
    if (stem.empty() || stem.size() > 19) return std::nullopt;
    for (char c : stem)
        if (c < '0' || c > '9') return std::nullopt;
    const unsigned long long ns = std::stoull(stem);
    if (static_cast<double>(ns) <= 1e15) return std::nullopt;
    return static_cast<double>(ns / 1000000000ull) + static_cast<double>(ns % 1000000000ull) * 1e-9;
}

int run(int argc, char** argv)
{
    TCLAP::CmdLine cmd(
        "pointclouds2rawlog: converts a folder of lidar scans (files sorted by name, natural "
        "order) "
        "into an MRPT rawlog (gzip) of CObservationPointCloud, one observation per scan.",
        ' ', "0.1");
    TCLAP::ValueArg<std::string> aInput("", "input", "Folder with the scan files (required)", false,
                                        "", "DIR", cmd);
    TCLAP::ValueArg<std::string> aFormat(
        "", "format",
        "Scan file format: bin (KITTI float32 x y z intensity), bin3 (float32 x y z), pcd, ply",
        true, "", "bin|bin3|pcd|ply", cmd);
    TCLAP::ValueArg<std::string> aOut("", "out", "Output rawlog, gzip-compressed (required)", false,
                                      "", "FILE.rawlog", cmd);
    TCLAP::ValueArg<std::string> aTimes(
        "", "times",
        "Scan times: one UNIX time in seconds per line, one line per scan file of the folder. "
        "Default: the file names when they are integer nanoseconds (> 1e15), else i * period",
        false, "", "FILE", cmd);
    TCLAP::ValueArg<double> aPeriod(
        "", "period", "Scan period in seconds for synthesized times t = i * period (default 0.1)",
        false, 0.1, "S", cmd);
    TCLAP::ValueArg<double> aStart(
        "", "start-time",
        "UNIX time (s) of the first scan for synthesized times t = start + i * period. Default: "
        "the first scan file's modification time (whole seconds), so the log has a real time "
        "base rather than 1970",
        false, 0, "S", cmd);
    TCLAP::ValueArg<std::string> aLabel("", "label", "Observation sensorLabel (default lidar)",
                                        false, "lidar", "NAME", cmd);
    TCLAP::ValueArg<std::string> aSensorPose(
        "", "sensor-pose",
        "Sensor pose on the vehicle: x y z in metres, yaw pitch roll in DEGREES (default identity)",
        false, "0 0 0 0 0 0", "\"x y z yaw pitch roll\"", cmd);
    TCLAP::ValueArg<std::string> aPoses(
        "", "poses-kitti",
        "Ground truth, KITTI poses.txt layout: one row-major 3x4 T_world_sensor per line, one per "
        "scan file (needs --out-gt)",
        false, "", "FILE", cmd);
    TCLAP::ValueArg<std::string> aOutGt(
        "", "out-gt",
        "Write the ground truth as TUM (t tx ty tz qx qy qz qw) of the vehicle frame, "
        "T_world_sensor * inv(sensor-pose), with the observation timestamps",
        false, "", "FILE.tum", cmd);
    TCLAP::ValueArg<int> aDecimate("", "decimate", "Keep every N-th point of each scan (default 1)",
                                   false, 1, "N", cmd);
    TCLAP::ValueArg<int> aMaxScans("", "max-scans", "Convert at most N scans (default: all)", false,
                                   0, "N", cmd);
    TCLAP::ValueArg<int> aFirst("", "first", "Skip the first N scan files (default 0)", false, 0,
                                "N", cmd);

    OneLineOutput output;
    cmd.setOutput(&output);
    if (!cmd.parse(argc, argv)) return output.failed ? 1 : 0;

    const std::pair<const TCLAP::ValueArg<std::string>*, const char*> required[] = {
        {&aInput, "DIR"}, {&aFormat, "bin|bin3|pcd|ply"}, {&aOut, "FILE.rawlog"}};
    for (const auto& [arg, what] : required)
        if (!arg->isSet())
            throw locus::Error("--" + arg->getName() + " " + what + " is required (see --help)");
    const std::string format = aFormat.getValue();
    if (format != "bin" && format != "bin3" && format != "pcd" && format != "ply")
        throw locus::Error("--format '" + format + "': expected bin, bin3, pcd or ply");
    const double period = aPeriod.getValue();
    if (!(period > 0) || !std::isfinite(period)) throw locus::Error("--period: must be > 0");
    if (aDecimate.getValue() < 1) throw locus::Error("--decimate: must be >= 1");
    if (aMaxScans.getValue() < 0) throw locus::Error("--max-scans: must be >= 0");
    if (aFirst.getValue() < 0) throw locus::Error("--first: must be >= 0");
    if (aPoses.isSet() != aOutGt.isSet())
        throw locus::Error("--poses-kitti and --out-gt must be given together");
    if (aLabel.getValue().empty()) throw locus::Error("--label: must not be empty");
    const mrpt::poses::CPose3D sensorPose = parseSensorPose(aSensorPose.getValue());

    const std::vector<std::string> files = locus::listScanFiles(aInput.getValue(), format);
    const std::size_t first = static_cast<std::size_t>(aFirst.getValue());
    if (first >= files.size())
        throw locus::Error(aInput.getValue() + ": --first " + std::to_string(first) +
                           " but the folder has only " + std::to_string(files.size()) +
                           " scan files");
    std::size_t last = files.size();
    if (aMaxScans.getValue() > 0)
        last = std::min(last, first + static_cast<std::size_t>(aMaxScans.getValue()));

    // Scan times, indexed like `files`.
    std::vector<double> times;
    std::string timeSource;
    if (aTimes.isSet())
    {
        times = locus::readTimesFile(aTimes.getValue());
        if (times.size() < files.size())
            throw locus::Error(aTimes.getValue() + ": has " + std::to_string(times.size()) +
                               " times but the folder has " + std::to_string(files.size()) +
                               " scan files");
        timeSource = "times file";
    }
    else
    {
        bool allNs = true;
        for (const auto& f : files)
        {
            const auto t = nanosecondName(f);
            if (!t)
                allNs = false;
            else
                times.push_back(*t);
        }
        if (!allNs)
        {
            double start = aStart.getValue();
            std::string base = "--start-time";
            if (!aStart.isSet())
            {
                std::error_code ec;
                const auto mtime = std::filesystem::last_write_time(files.front(), ec);
                if (ec)
                    throw locus::Error(files.front() + ": cannot read its modification time (" +
                                       ec.message() + "): give --start-time");
                const auto sys = std::chrono::time_point_cast<std::chrono::seconds>(
                    mtime - std::filesystem::file_time_type::clock::now() +
                    std::chrono::system_clock::now());
                start = static_cast<double>(sys.time_since_epoch().count());
                base = "the first file's modification time";
            }
            if (!(start >= 0) || !std::isfinite(start))
                throw locus::Error("--start-time: must be a UNIX time >= 0");
            times.clear();
            for (std::size_t i = 0; i < files.size(); i++)
                times.push_back(start + period * static_cast<double>(i));
            char buf[96];
            std::snprintf(buf, sizeof(buf), "%.0f", start);
            timeSource = "start + i * period, start " + std::string(buf) + " (" + base + ")";
        }
        else
            timeSource = "file names (ns)";
    }

    std::vector<Eigen::Isometry3d> poses;
    if (aPoses.isSet())
    {
        poses = locus::readKittiPoses(aPoses.getValue());
        if (poses.size() < files.size())
            throw locus::Error(aPoses.getValue() + ": has " + std::to_string(poses.size()) +
                               " poses but the folder has " + std::to_string(files.size()) +
                               " scan files");
    }

    const std::string outPath = aOut.getValue();
    std::size_t nScans = 0, nPoints = 0, nDropped = 0, nInFile = 0;
    try
    {
        locus::RawlogWriter writer(outPath);
        locus::Trajectory gt;
        const Eigen::Isometry3d T_vehicle_sensor = locus::toIsometry(sensorPose);
        locus::PointCloud cloud;
        for (std::size_t i = first; i < last; i++)
        {
            locus::ReadStats st;
            locus::readCloud(files[i], format, cloud, &st);
            decimate(cloud, static_cast<std::size_t>(aDecimate.getValue()));
            auto obs = mrpt::obs::CObservationPointCloud::Create();
            obs->sensorLabel = aLabel.getValue();
            obs->timestamp = mrpt::Clock::fromDouble(times[i]);
            obs->sensorPose = sensorPose;
            obs->pointcloud = locus::toPointsMap(cloud);
            writer.write(obs);
            if (!poses.empty())
            {
                locus::StampedPose p;
                p.t = mrpt::Clock::toDouble(obs->timestamp);
                p.T = poses[i] * T_vehicle_sensor.inverse();
                gt.push_back(p);
            }
            nScans++;
            nPoints += cloud.size();
            nDropped += st.nonFiniteDropped;
            nInFile += st.pointsInFile;
        }
        writer.close();
        if (aOutGt.isSet()) locus::writeTum(aOutGt.getValue(), gt);
    }
    catch (...)
    {
        // Do not leave a partial rawlog behind that looks like a finished one.
        std::error_code ec;
        std::filesystem::remove(outPath, ec);
        throw;
    }
    std::printf(
        "pointclouds2rawlog: %zu scans, %zu points written (%zu in files, %zu NaN/Inf dropped, "
        "decimate %d), times from %s -> %s%s%s\n",
        nScans, nPoints, nInFile, nDropped, aDecimate.getValue(), timeSource.c_str(),
        outPath.c_str(), aOutGt.isSet() ? ", gt " : "",
        aOutGt.isSet() ? aOutGt.getValue().c_str() : "");
    return 0;
}
}  // namespace

int main(int argc, char** argv)
{
    return locus::runApp(argc, argv, run);
}
