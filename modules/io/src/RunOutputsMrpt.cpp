#include <locus/common/Error.h>
#include <locus/io/PointsMapConversion.h>
#include <locus/io/RunOutputsMrpt.h>
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/obs/CObservation3DRangeScan.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/serialization/CArchive.h>
#include <mrpt/system/datetime.h>

#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace locus
{
KeyframeSimplemap::KeyframeSimplemap(KeyframeObservation type, std::string sensorLabel)
    : type_(type), label_(std::move(sensorLabel))
{
}

namespace
{
mrpt::obs::CObservation::Ptr keyframeObservation(KeyframeObservation type, const PointCloud& body,
                                                 double stamp, const std::string& label)
{
    mrpt::obs::CObservation::Ptr obs;
    if (type == KeyframeObservation::PointCloud)
    {
        auto pc = mrpt::obs::CObservationPointCloud::Create();
        pc->pointcloud = toPointsMap(body);
        obs = pc;
    }
    else
    {
        auto r = mrpt::obs::CObservation3DRangeScan::Create();
        r->hasPoints3D = true;
        r->resizePoints3DVectors(body.size());  // also the pixel indices (0: no range image)
        r->points3D_x = body.x;
        r->points3D_y = body.y;
        r->points3D_z = body.z;
        float maxRange = 0;
        for (std::size_t i = 0; i < body.size(); i++)
            maxRange = std::max(maxRange, body.point(i).norm());
        r->maxRange = std::max(maxRange, 1.0f);
        obs = r;
    }
    obs->sensorLabel = label;
    obs->timestamp = mrpt::Clock::fromDouble(stamp);
    return obs;
}
}  // namespace

void KeyframeSimplemap::add(const mrpt::poses::CPose3DPDFGaussian& T_world_body,
                            const PointCloud& body, double stamp)
{
    auto sf = mrpt::obs::CSensoryFrame::Create();
    sf->insert(keyframeObservation(type_, body, stamp, label_));
    map_.insert(mrpt::poses::CPose3DPDFGaussian::Create(T_world_body), sf);
}

void KeyframeSimplemap::save(const std::string& path) const
{
    // What CSimpleMap::saveToFile does, but its error is kept (saveToFile only returns false).
    const std::string tmp = path + ".tmp";
    std::string why;
    try
    {
        mrpt::io::CFileGZOutputStream f;
        if (!f.open(tmp, 1)) throw std::runtime_error("cannot open for writing");
        auto arch = mrpt::serialization::archiveFrom(f);
        arch << map_;
        f.close();
    }
    catch (const std::exception& e)
    {
        why = e.what();
        if (why.empty()) why = "write failed";
    }
    std::error_code ec;
    if (why.empty())
    {
        std::filesystem::rename(tmp, path, ec);
        if (ec) why = "cannot rename " + tmp + ": " + ec.message();
    }
    if (!why.empty())
    {
        std::filesystem::remove(tmp, ec);
        throw Error(path + ": cannot write the simplemap: " + oneLine(why));
    }
}

mrpt::obs::CObservationRobotPose::Ptr makePoseObservation(
    const mrpt::poses::CPose3DPDFGaussian& T_world_body, double stamp, const std::string& label)
{
    auto o = mrpt::obs::CObservationRobotPose::Create();
    o->pose = T_world_body;
    o->sensorLabel = label;
    o->timestamp = mrpt::Clock::fromDouble(stamp);
    return o;
}

}  // namespace locus
