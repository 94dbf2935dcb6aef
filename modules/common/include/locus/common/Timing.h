#pragma once
// Wall and CPU clocks of the per-scan statistics.
#include <chrono>
#include <ctime>

namespace locus
{
/// Milliseconds of the monotonic clock since t0.
inline double msSince(std::chrono::steady_clock::time_point t0)
{
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// CPU time of the calling thread (ms): robust to a loaded machine.
inline double threadCpuMs()
{
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return 1e3 * double(ts.tv_sec) + 1e-6 * double(ts.tv_nsec);
}
}  // namespace locus
