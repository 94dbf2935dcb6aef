#pragma once
#include <locus/maps/LocalMap.h>
#include <locus/maps/MapSnapshot.h>

#include <condition_variable>
#include <mutex>
#include <thread>

namespace locus
{
/// The paper's multi-threaded double-buffered map ("mto", LOCUS 2.0 Sec. III-D): queries go to the
/// active snapshot while a background thread builds the next one (crop to the window around the
/// robot, add the points inserted since, voxel de-duplication, k-d tree) and swaps it in. Points
/// inserted during a rebuild are kept pending and replayed into the following one.
class DoubleBufferedMap final : public LocalMap
{
   public:
    explicit DoubleBufferedMap(const LocalMapParams& params);
    ~DoubleBufferedMap() override;

    void insert(const PointCloud& worldPoints) override;
    void updateRobotPosition(const Eigen::Vector3d& p) override;
    std::shared_ptr<const RegistrationTarget> target() override;
    std::size_t size() const override;
    std::size_t memoryBytes() const override;
    void exportPoints(PointCloud& out) override;
    void sync() override;
    std::size_t rebuilds() const override;
    const char* typeName() const override { return "double_buffered"; }

    const Eigen::Vector3d& windowCenter() const { return center_; }
    std::shared_ptr<const MapSnapshot> snapshot();

   private:
    void startRebuildLocked();
    void workerLoop();
    void swapIfReadyLocked();

    LocalMapParams params_;
    mutable std::mutex mtx_;
    std::condition_variable cv_;
    std::thread worker_;
    bool stop_ = false, jobPending_ = false, jobRunning_ = false, recropNeeded_ = false;
    std::shared_ptr<const MapSnapshot> active_, ready_;
    PointCloud pending_;   // inserted, not yet handed to a rebuild
    PointCloud inFlight_;  // handed to the running rebuild
    Eigen::Vector3d center_ = Eigen::Vector3d::Zero(), jobCenter_ = Eigen::Vector3d::Zero();
    bool centered_ = false;
    std::size_t rebuilds_ = 0;
};

}  // namespace locus
