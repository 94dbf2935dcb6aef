#pragma once
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace locus
{
/// A small persistent pool for data-parallel loops. parallelFor() splits [0, n) into contiguous
/// blocks (a few per thread) that the calling thread and the workers take in turn as each
/// finishes its last one, so a thread the OS delays (another process, the map's own thread on a
/// 2-core machine) costs its blocks to the others instead of holding everyone at the end. Work
/// items must be independent (each writes only its own outputs), so results never depend on the
/// thread count or on which thread ran a block. Reductions are done by the caller, serially,
/// afterwards.
class ThreadPool
{
   public:
    explicit ThreadPool(int threads = 1);
    ~ThreadPool();
    ThreadPool(const ThreadPool&) = delete;
    ThreadPool& operator=(const ThreadPool&) = delete;

    int threads() const { return static_cast<int>(workers_.size()) + 1; }

    /// Calls fn(begin, end) on contiguous blocks of at least `grain` items (the last one may be
    /// shorter) covering [0, n), in no particular order and on any thread; returns when all are
    /// done. With one thread, or fewer than two blocks' worth of items, a single call fn(0, n).
    /// The default grain suits cheap per-point items; heavy items (a chunk of points each) pass 1.
    /// Not re-entrant.
    void parallelFor(std::size_t n, const std::function<void(std::size_t, std::size_t)>& fn,
                     std::size_t grain = 32);

    /// Blocks per thread: enough for a delayed thread's share to be taken over, few enough that a
    /// block's set-up (a scratch buffer, a k-NN chain's first unbounded search) stays negligible.
    static constexpr std::size_t kBlocksPerThread = 6;

   private:
    void workerLoop();
    /// Takes and runs blocks of the current job until none is left; returns with lk held.
    void runBlocks(std::unique_lock<std::mutex>& lk);

    std::vector<std::thread> workers_;
    std::mutex mtx_;
    std::condition_variable cvWork_, cvDone_;
    const std::function<void(std::size_t, std::size_t)>* job_ = nullptr;
    std::size_t n_ = 0, per_ = 0, blocks_ = 0, nextBlock_ = 0, doneBlocks_ = 0;
    unsigned long generation_ = 0;
    bool stop_ = false;
};

}  // namespace locus
