#include <locus/common/Error.h>
#include <locus/io/PointsMapConversion.h>
#include <mrpt/io/CFileGZInputStream.h>
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/maps/CPointsMapXYZI.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/serialization/CArchive.h>

#include <filesystem>

namespace locus
{
mrpt::maps::CPointsMap::Ptr toPointsMap(const PointCloud& cloud)
{
    cloud.checkConsistent();
    const std::size_t n = cloud.size();
    if (cloud.hasIntensity())
    {
        auto m = mrpt::maps::CPointsMapXYZI::Create();
        m->resize(n);
        for (std::size_t i = 0; i < n; i++)
        {
            m->setPointFast(i, cloud.x[i], cloud.y[i], cloud.z[i]);
            m->setPointColor_fast(i, cloud.intensity[i], 0, 0);  // sets the intensity only
        }
        m->mark_as_modified();
        return m;
    }
    auto m = mrpt::maps::CSimplePointsMap::Create();
    m->resize(n);
    for (std::size_t i = 0; i < n; i++) m->setPointFast(i, cloud.x[i], cloud.y[i], cloud.z[i]);
    m->mark_as_modified();
    return m;
}

void fromPointsMap(const mrpt::maps::CPointsMap& map, PointCloud& out)
{
    out.clear();
    const auto& xs = map.getPointsBufferRef_x();
    const auto& ys = map.getPointsBufferRef_y();
    const auto& zs = map.getPointsBufferRef_z();
    out.x.assign(xs.begin(), xs.end());
    out.y.assign(ys.begin(), ys.end());
    out.z.assign(zs.begin(), zs.end());
    if (const auto* xyzi = dynamic_cast<const mrpt::maps::CPointsMapXYZI*>(&map))
    {
        const auto& is = xyzi->getPointsBufferRef_intensity();
        if (is.size() == xs.size()) out.intensity.assign(is.begin(), is.end());
    }
}

void savePointsMapFile(const std::string& path, const PointCloud& cloud)
{
    const auto map = toPointsMap(cloud);
    const std::string tmp = path + ".tmp";
    bool ok = false;
    try
    {
        mrpt::io::CFileGZOutputStream f;
        if (f.open(tmp, 1))
        {
            auto arch = mrpt::serialization::archiveFrom(f);
            arch << *map;
            f.close();
            ok = true;
        }
    }
    catch (const std::exception&)
    {
        ok = false;
    }
    std::error_code ec;
    if (ok) std::filesystem::rename(tmp, path, ec);
    if (!ok || ec)
    {
        std::filesystem::remove(tmp, ec);
        throw Error(path + ": cannot write the points map");
    }
}

PointCloud loadPointsMapFile(const std::string& path)
{
    mrpt::io::CFileGZInputStream f;
    if (!f.open(path)) throw Error(path + ": cannot open points map");
    mrpt::serialization::CSerializable::Ptr obj;
    try
    {
        auto arch = mrpt::serialization::archiveFrom(f);
        obj = arch.ReadObject();
    }
    catch (const std::exception&)
    {
        throw Error(path + ": not a serialized MRPT points map (truncated or corrupt)");
    }
    const auto map = std::dynamic_pointer_cast<mrpt::maps::CPointsMap>(obj);
    if (!map) throw Error(path + ": holds an MRPT object that is not a points map");
    PointCloud out;
    fromPointsMap(*map, out);
    return out;
}

}  // namespace locus
