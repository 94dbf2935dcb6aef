#pragma once
// Clocks for per-scan timings and benchmarks: monotonic wall time and CPU time.
#include <sys/resource.h>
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

/// Minor page faults of the calling thread so far (getrusage RUSAGE_THREAD, Linux): a page the
/// allocator maps fresh costs one each time it is first touched (~14 us on this project's VMs), so
/// a pipeline that reuses its buffers has ~0 per scan in steady state. 0 where unsupported.
inline long threadMinorFaults()
{
#ifdef RUSAGE_THREAD
    rusage ru{};
    if (getrusage(RUSAGE_THREAD, &ru) == 0) return ru.ru_minflt;
#endif
    return 0;
}

/// Minor page faults of the whole process (all threads) so far (getrusage RUSAGE_SELF).
inline long processMinorFaults()
{
    rusage ru{};
    return getrusage(RUSAGE_SELF, &ru) == 0 ? ru.ru_minflt : 0;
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
