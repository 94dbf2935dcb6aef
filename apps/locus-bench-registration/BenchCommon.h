#pragma once
// Small helpers shared by the benchmark programs (locus-bench-registration, locus-bench-pipeline):
// robust statistics of timings, the machine load next to every number, CPU time, pose errors and
// the location of the shared real data.
#include <locus/common/Error.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

namespace locus::bench
{
using Clock = std::chrono::steady_clock;

inline double msBetween(Clock::time_point a, Clock::time_point b)
{
    return std::chrono::duration<double, std::milli>(b - a).count();
}

/// CPU time of the whole process (all threads) in milliseconds.
inline double processCpuMs()
{
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return 1e3 * double(ts.tv_sec) + 1e-6 * double(ts.tv_nsec);
}

/// Nearest-rank percentile (q in [0, 1]) of a copy of v; 0 for an empty vector.
inline double percentile(std::vector<double> v, double q)
{
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const double pos = q * double(v.size() - 1);
    return v[std::min(v.size() - 1, static_cast<std::size_t>(pos + 0.5))];
}
inline double median(const std::vector<double>& v)
{
    if (v.empty()) return 0;
    std::vector<double> s(v);
    std::sort(s.begin(), s.end());
    const std::size_t n = s.size();
    return n % 2 ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
}
inline double mean(const std::vector<double>& v)
{
    if (v.empty()) return 0;
    double s = 0;
    for (double x : v) s += x;
    return s / double(v.size());
}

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
