#pragma once
// Small helpers shared by the benchmark programs (locus-bench-registration, locus-bench-pipeline):
// the machine load next to every number, pose errors and the location of the shared real data;
// statistics and clocks come from locus/common (Statistics.h, Timing.h).
#include <locus/common/Error.h>
#include <locus/common/Statistics.h>
#include <locus/common/Timing.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace locus::bench
{
using Clock = MonotonicClock;
using locus::mean;
using locus::median;
using locus::msBetween;
using locus::percentile;
using locus::processCpuMs;

/// 1-minute load average from /proc/loadavg (-1 if unreadable).
inline double loadAverage1()
{
    std::FILE* f = std::fopen("/proc/loadavg", "r");
    if (!f) return -1;
    double l = -1;
    if (std::fscanf(f, "%lf", &l) != 1) l = -1;
    std::fclose(f);
    return l;
}

/// Translation (m) and rotation (deg) difference of an estimate against a reference.
struct PoseError
{
    double translation = 0, rotationDeg = 0;
};
inline PoseError poseError(const Eigen::Isometry3d& est, const Eigen::Isometry3d& ref)
{
    PoseError e;
    e.translation = (est.translation() - ref.translation()).norm();
    e.rotationDeg =
        Eigen::AngleAxisd(est.linear().transpose() * ref.linear()).angle() * 180.0 / M_PI;
    return e;
}

/// The shared real data folder: --data if given, else $LOCUS_DATA_DIR, else the build-time
/// default (../shared/data beside the source tree). Throws locus::Error if it does not exist.
inline std::string resolveDataDir(const std::string& fromCommandLine, const char* buildDefault)
{
    std::string d = fromCommandLine;
    if (d.empty())
    {
        const char* env = std::getenv("LOCUS_DATA_DIR");
        d = env && *env ? std::string(env) : std::string(buildDefault ? buildDefault : "");
    }
    if (d.empty() || !std::filesystem::is_directory(d))
        throw Error("--data: shared data folder '" + d +
                    "' not found (pass --data DIR or set LOCUS_DATA_DIR)");
    return d;
}

/// Parses "1,2,4" into integers >= 1 (throws locus::Error naming `what`).
inline std::vector<int> parseIntList(const std::string& s, const std::string& what)
{
    std::vector<int> out;
    std::size_t b = 0;
    while (b <= s.size())
    {
        const std::size_t e = std::min(s.find(',', b), s.size());
        const std::string tok = s.substr(b, e - b);
        char* end = nullptr;
        const long v = std::strtol(tok.c_str(), &end, 10);
        if (tok.empty() || *end != '\0' || v < 1 || v > 1000000)
            throw Error(what + ": '" + tok + "' is not an integer >= 1 (list like 1,2)");
        out.push_back(int(v));
        b = e + 1;
    }
    return out;
}

}  // namespace locus::bench
