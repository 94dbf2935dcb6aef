#include <locus/common/Error.h>
#include <locus/io/PointsMapConversion.h>
#include <locus/io/RunOutputsMrpt.h>
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/io/CMemoryStream.h>
#include <mrpt/maps/CSimpleMap.h>
#include <mrpt/obs/CObservation3DRangeScan.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/serialization/CArchive.h>
#include <mrpt/system/datetime.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <vector>

namespace locus
{
KeyframeSimplemap::KeyframeSimplemap(KeyframeObservation type, std::string sensorLabel,
                                     std::string spoolPath)
    : type_(type), label_(std::move(sensorLabel)), spoolPath_(std::move(spoolPath))
{
    spool_ = std::make_unique<mrpt::io::CFileOutputStream>();
    if (!spool_->open(spoolPath_))
        throw Error(spoolPath_ + ": cannot create the simplemap's keyframe spool file");
}

KeyframeSimplemap::~KeyframeSimplemap()
{
    if (spool_) spool_->close();
    std::error_code ec;
    std::filesystem::remove(spoolPath_, ec);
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
    if (!spool_) throw Error(spoolPath_ + ": the simplemap was already saved");
    mrpt::obs::CSensoryFrame sf;
    sf.insert(keyframeObservation(type_, body, stamp, label_));
    // One pair as CSimpleMap::serializeTo writes it: the pose PDF object, then the frame object.
    try
    {
        auto arch = mrpt::serialization::archiveFrom(*spool_);
        arch << T_world_body << sf;
    }
    catch (const std::exception& e)
    {
        throw Error(spoolPath_ +
                    ": cannot write the simplemap's keyframe spool: " + oneLine(e.what()));
    }
    count_++;
}

namespace
{
/// The bytes MRPT writes for an empty CSimpleMap object: its object header, the uint32 pair
/// count (0) and the end-of-object flag. Split into header and flag around the count.
void emptySimplemapBytes(std::vector<std::uint8_t>& header, std::vector<std::uint8_t>& tail)
{
    mrpt::io::CMemoryStream mem;
    auto arch = mrpt::serialization::archiveFrom(mem);
    arch << mrpt::maps::CSimpleMap();
    const auto* b = static_cast<const std::uint8_t*>(mem.getRawBufferData());
    const std::size_t n = std::size_t(mem.getTotalBytesCount());
    // MRPT 2.5.8: ... [uint32 count = 0][end flag 0x88]
    if (n < 6 || b[n - 1] != 0x88 || b[n - 2] || b[n - 3] || b[n - 4] || b[n - 5])
        throw std::runtime_error("unexpected CSimpleMap serialization layout");
    header.assign(b, b + n - 5);
    tail.assign(b + n - 1, b + n);
}
}  // namespace

void KeyframeSimplemap::save(const std::string& path)
{
    // What CSimpleMap::saveToFile writes (a gzip stream of `archive << map`), assembled from the
    // spooled pairs; unlike saveToFile its error is kept (saveToFile only returns false).
    const std::string tmp = path + ".tmp";
    std::string why;
    try
    {
        if (!spool_) throw std::runtime_error("already saved");
        spool_->close();
        spool_.reset();
        std::vector<std::uint8_t> header, tail;
        emptySimplemapBytes(header, tail);
        mrpt::io::CFileGZOutputStream f;
        if (!f.open(tmp, 1)) throw std::runtime_error("cannot open for writing");
        f.Write(header.data(), header.size());
        const std::uint32_t n = static_cast<std::uint32_t>(count_);
        const std::uint8_t le[4] = {std::uint8_t(n), std::uint8_t(n >> 8), std::uint8_t(n >> 16),
                                    std::uint8_t(n >> 24)};
        f.Write(le, 4);
        std::ifstream in(spoolPath_, std::ios::binary);
        if (!in) throw std::runtime_error("cannot read the spool file " + spoolPath_);
        std::vector<char> buf(1 << 20);
        while (in)
        {
            in.read(buf.data(), std::streamsize(buf.size()));
            if (in.gcount() > 0) f.Write(buf.data(), std::size_t(in.gcount()));
        }
        if (in.bad()) throw std::runtime_error("cannot read the spool file " + spoolPath_);
        f.Write(tail.data(), tail.size());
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
    std::filesystem::remove(spoolPath_, ec);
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
