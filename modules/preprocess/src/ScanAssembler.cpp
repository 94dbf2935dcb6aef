#include <locus/preprocess/ScanAssembler.h>
#include <mrpt/obs/CObservation.h>

#include <algorithm>
#include <cmath>
#include <exception>

namespace locus
{
namespace
{
ObservationProcessorParams withThreads(ObservationProcessorParams p, int threads)
{
    p.normals.threads = threads;
    p.voxel.threads = threads;
    return p;
}
}  // namespace

ScanAssembler::ScanAssembler(const ScanAssemblerParams& params, int threads)
    : params_(params),
      processor_(withThreads(params.preprocess, threads)),
      bodyFilter_(params.bodyFilter),
      merger_(params.lidars),
      deskew_(params.deskew.bins)
{
}

ScanAssembler::Intake ScanAssembler::add(const mrpt::obs::CObservation& obs, double stamp,
                                         std::string& why)
{
    bool isCloud = false;
    Eigen::Vector3f sensorOrigin;
    try
    {
        isCloud = processor_.toBody(obs, bodyPoints_, sensorOrigin);
    }
    catch (const std::exception& e)
    {
        why = std::string("cannot read the points: ") + e.what();
        return Intake::Unreadable;
    }
    if (!isCloud) return Intake::NotLidar;
    if (!std::isfinite(stamp))
    {
        why = "bad timestamp";
        return Intake::Unreadable;
    }
    const std::size_t raw = processor_.lastStats().points_in;
    bodyFilter_.filter(bodyPoints_);
    pendingRawPoints_ += raw;
    pendingPlanar_ = pendingPlanar_ && ObservationProcessor::isPlanarScanner(obs);
    if (!merger_.add(obs.sensorLabel, stamp, bodyPoints_, sensorOrigin, merged_))
        return Intake::Waiting;
    cycleRawPoints_ = pendingRawPoints_;
    pendingRawPoints_ = 0;
    cyclePlanar_ = pendingPlanar_;
    pendingPlanar_ = true;
    return Intake::CycleReady;
}

void ScanAssembler::setCycle(const PointCloud& body, double stamp, const Eigen::Vector3f& viewpoint)
{
    merged_.body = body;
    merged_.stamp = stamp;
    merged_.viewpoint = viewpoint;
    merged_.lidars = {"body"};
    cycleRawPoints_ = body.size();
    cyclePlanar_ = false;
}

bool ScanAssembler::flush()
{
    if (!merger_.flush(merged_)) return false;
    cycleRawPoints_ = pendingRawPoints_;
    pendingRawPoints_ = 0;
    cyclePlanar_ = pendingPlanar_;
    pendingPlanar_ = true;
    return true;
}

void ScanAssembler::finish(const std::optional<SweepMotion>& sweep, Scan& out)
{
    // Motion-distortion correction: each point to the body frame at the middle of the sweep.
    bool deskewed = false;
    double ref = 0;
    if (params_.deskew.enabled && merged_.body.hasTime() && sweep && !merged_.body.empty())
    {
        const auto [lo, hi] =
            std::minmax_element(merged_.body.time.begin(), merged_.body.time.end());
        ref = 0.5 * (double(*lo) + double(*hi));
        deskewed = deskew_.apply(
            merged_.body, [&](double t)
            { return MotionCompensation::constantTwist(sweep->v, sweep->w, t - ref); });
    }
    out.referenceOffset = deskewed ? ref : 0.0;
    out.sweep = deskewed ? *sweep : SweepMotion{};
    processor_.processBodyCloud(merged_.body, merged_.viewpoint, out.cloud, cyclePlanar_);
    out.tree = processor_.releaseOutputTree();
    out.planarSensor = cyclePlanar_;
    out.stamp = merged_.stamp;
    out.rawPoints = cycleRawPoints_;
    out.lidars = merged_.lidars.size();
    out.deskewed = deskewed;
    out.leafSize = processor_.lastStats().leaf_size;
}

}  // namespace locus
