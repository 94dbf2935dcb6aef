#pragma once
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace locus
{
/// A small persistent pool for data-parallel loops. parallelFor() splits [0, n) into `threads`
/// contiguous chunks; work items must be independent (each writes only its own outputs), so results
/// never depend on the thread count. Reductions are done by the caller, serially, afterwards.
class ThreadPool
{
   public:
    explicit ThreadPool(int threads = 1);
    ~ThreadPool();
    ThreadPool(const ThreadPool&) = delete;
    ThreadPool& operator=(const ThreadPool&) = delete;

    int threads() const { return static_cast<int>(workers_.size()) + 1; }

    /// Calls fn(begin, end) on contiguous chunks covering [0, n); returns when all are done. The
    /// calling thread runs the first chunk. Not re-entrant.
    void parallelFor(std::size_t n, const std::function<void(std::size_t, std::size_t)>& fn);

   private:
    void workerLoop(int id);

    std::vector<std::thread> workers_;
    std::mutex mtx_;
    std::condition_variable cvWork_, cvDone_;
    const std::function<void(std::size_t, std::size_t)>* job_ = nullptr;
    std::size_t n_ = 0;
    unsigned long generation_ = 0;
    int pending_ = 0;
    bool stop_ = false;
};

}  // namespace locus
