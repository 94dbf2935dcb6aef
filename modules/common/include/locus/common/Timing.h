#pragma once
// Clocks for per-scan timings and benchmarks: monotonic wall time and CPU time.
#include <time.h>

#include <chrono>

namespace locus
{
using MonotonicClock = std::chrono::steady_clock;

/// Milliseconds from a to b on the monotonic clock.
inline double msBetween(MonotonicClock::time_point a, MonotonicClock::time_point b)
{
    return std::chrono::duration<double, std::milli>(b - a).count();
}

/// Milliseconds elapsed since t0 on the monotonic clock.
inline double msSince(MonotonicClock::time_point t0)
{
    return msBetween(t0, MonotonicClock::now());
}

/// CPU time consumed by the calling thread, in milliseconds (CLOCK_THREAD_CPUTIME_ID): unlike wall
/// time it does not grow while the thread waits for a core on a loaded machine.
inline double threadCpuMs()
{
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return 1e3 * double(ts.tv_sec) + 1e-6 * double(ts.tv_nsec);
}

/// CPU time consumed by the whole process (all threads), in milliseconds
/// (CLOCK_PROCESS_CPUTIME_ID).
inline double processCpuMs()
{
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return 1e3 * double(ts.tv_sec) + 1e-6 * double(ts.tv_nsec);
}

}  // namespace locus
