#include <locus/common/ThreadPool.h>

#include <algorithm>

namespace locus
{
ThreadPool::ThreadPool(int threads)
{
    const int extra = std::max(0, threads - 1);
    for (int i = 0; i < extra; i++) workers_.emplace_back([this] { workerLoop(); });
}

ThreadPool::~ThreadPool()
{
    {
        std::lock_guard<std::mutex> lk(mtx_);
        stop_ = true;
    }
    cvWork_.notify_all();
    for (auto& w : workers_) w.join();
}

void ThreadPool::runBlocks(std::unique_lock<std::mutex>& lk)
{
    // A block is claimed under the lock and run without it; job_ stays valid until every claimed
    // block is done (parallelFor waits for that), so a worker that wakes after the last claim
    // finds nothing to take and never touches a finished job.
    while (job_ && nextBlock_ < blocks_)
    {
        const std::size_t k = nextBlock_++;
        const auto* job = job_;
        const std::size_t b = k * per_, e = std::min(n_, b + per_);
        lk.unlock();
        (*job)(b, e);
        lk.lock();
        if (++doneBlocks_ == blocks_) cvDone_.notify_all();
    }
}

void ThreadPool::parallelFor(std::size_t n, const std::function<void(std::size_t, std::size_t)>& fn,
                             std::size_t grain)
{
    if (n == 0) return;
    grain = std::max<std::size_t>(grain, 1);
    if (workers_.empty() || n < 2 * grain)
    {
        fn(0, n);
        return;
    }
    std::unique_lock<std::mutex> lk(mtx_);
    const std::size_t blocks = std::min(n / grain, kBlocksPerThread * std::size_t(threads()));
    per_ = (n + blocks - 1) / blocks;
    blocks_ = (n + per_ - 1) / per_;
    n_ = n;
    nextBlock_ = 0;
    doneBlocks_ = 0;
    job_ = &fn;
    generation_++;
    lk.unlock();
    cvWork_.notify_all();
    lk.lock();
    runBlocks(lk);
    cvDone_.wait(lk, [this] { return doneBlocks_ == blocks_; });
    job_ = nullptr;
}

void ThreadPool::workerLoop()
{
    unsigned long seen = 0;
    std::unique_lock<std::mutex> lk(mtx_);
    for (;;)
    {
        cvWork_.wait(lk, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
        runBlocks(lk);
    }
}

}  // namespace locus
