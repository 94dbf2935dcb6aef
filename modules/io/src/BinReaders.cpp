// Flat float32 scan files: KITTI Velodyne .bin (x y z intensity) and 3-float .bin (x y z).
#include <locus/io/ScanReaders.h>

#include "ReaderDetail.h"

namespace locus
{
namespace
{
void readFloatRecords(const std::string& path, int floatsPerPoint, const char* what,
                      PointCloud& out, ReadStats* stats)
{
    thread_local std::vector<char> buf;
    const std::size_t size = detail::readWholeFile(path, buf);
    const std::size_t rec = 4 * static_cast<std::size_t>(floatsPerPoint);
    if (size % rec != 0)
        throw Error(path + ": file size " + std::to_string(size) + " bytes is not a multiple of " +
                    std::to_string(rec) + " (" + what + " records): truncated or not this format");
    const std::size_t n = size / rec;
    detail::RecordLayout L;
    L.x = {true, 0, 0, detail::Scalar::F32, 1.0};
    L.y = {true, 4, 1, detail::Scalar::F32, 1.0};
    L.z = {true, 8, 2, detail::Scalar::F32, 1.0};
    if (floatsPerPoint == 4) L.intensity = {true, 12, 3, detail::Scalar::F32, 1.0};
    out.clear();
    out.reserve(n);
    if (L.intensity.present) out.intensity.reserve(n);
    ReadStats st;
    st.pointsInFile = n;
    detail::decodeBinaryRecords(buf.data(), n, rec, L, out, st);
    if (stats) *stats = st;
}
}  // namespace

void readKittiBin(const std::string& path, PointCloud& out, ReadStats* stats)
{
    readFloatRecords(path, 4, "float32 x y z intensity", out, stats);
}
PointCloud readKittiBin(const std::string& path, ReadStats* stats)
{
    PointCloud c;
    readKittiBin(path, c, stats);
    return c;
}

void readBin3(const std::string& path, PointCloud& out, ReadStats* stats)
{
    readFloatRecords(path, 3, "float32 x y z", out, stats);
}
PointCloud readBin3(const std::string& path, ReadStats* stats)
{
    PointCloud c;
    readBin3(path, c, stats);
    return c;
}

}  // namespace locus
