#include <locus/common/ThreadPool.h>

#include <algorithm>

namespace locus
{
ThreadPool::ThreadPool(int threads)
{
    const int extra = std::max(0, threads - 1);
    for (int i = 0; i < extra; i++) workers_.emplace_back([this, i] { workerLoop(i + 1); });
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

namespace
{
void chunkOf(std::size_t n, int parts, int id, std::size_t& b, std::size_t& e)
{
    const std::size_t per = (n + parts - 1) / parts;
    b = std::min(n, per * id);
    e = std::min(n, b + per);
}
}  // namespace

void ThreadPool::parallelFor(std::size_t n, const std::function<void(std::size_t, std::size_t)>& fn)
{
    if (n == 0) return;
    if (workers_.empty() || n < 64)
    {
        fn(0, n);
        return;
    }
    {
        std::lock_guard<std::mutex> lk(mtx_);
        job_ = &fn;
        n_ = n;
        pending_ = static_cast<int>(workers_.size());
        generation_++;
    }
    cvWork_.notify_all();
    std::size_t b, e;
    chunkOf(n, threads(), 0, b, e);
    if (b < e) fn(b, e);
    std::unique_lock<std::mutex> lk(mtx_);
    cvDone_.wait(lk, [this] { return pending_ == 0; });
    job_ = nullptr;
}

void ThreadPool::workerLoop(int id)
{
    unsigned long seen = 0;
    for (;;)
    {
        const std::function<void(std::size_t, std::size_t)>* job;
        std::size_t n;
        {
            std::unique_lock<std::mutex> lk(mtx_);
            cvWork_.wait(lk, [&] { return stop_ || generation_ != seen; });
            if (stop_) return;
            seen = generation_;
            job = job_;
            n = n_;
        }
        std::size_t b, e;
        chunkOf(n, threads(), id, b, e);
        if (b < e) (*job)(b, e);
        {
            std::lock_guard<std::mutex> lk(mtx_);
            if (--pending_ == 0) cvDone_.notify_one();
        }
    }
}

}  // namespace locus
