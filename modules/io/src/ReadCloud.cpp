// Format dispatch for the scan readers.
#include <locus/common/Error.h>
#include <locus/io/PointsMapConversion.h>
#include <locus/io/ScanReaders.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace locus
{
namespace
{
std::string lowerExtension(const std::string& path)
{
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext;
}
}  // namespace

bool isCloudFormat(const std::string& f)
{
    return f == "bin" || f == "bin3" || f == "pcd" || f == "ply" || f == "mm" || f == "auto";
}

std::string cloudFormatExtension(const std::string& f)
{
    if (f == "bin" || f == "bin3") return ".bin";
    if (f == "pcd") return ".pcd";
    if (f == "ply") return ".ply";
    if (f == "mm") return ".mm";
    throw Error("format '" + f + "': no single extension (expected bin, bin3, pcd, ply or mm)");
}

void readCloud(const std::string& path, const std::string& format, PointCloud& out,
               ReadStats* stats)
{
    std::string f = format;
    if (f == "auto")
    {
        const std::string ext = lowerExtension(path);
        if (ext == ".bin")
            f = "bin";
        else if (ext == ".pcd")
            f = "pcd";
        else if (ext == ".ply")
            f = "ply";
        else if (ext == ".mm")
            f = "mm";
        else
            throw Error(path + ": cannot tell the scan format from the extension '" + ext +
                        "' (expected .bin, .pcd, .ply or .mm)");
    }
    if (f == "bin")
        readKittiBin(path, out, stats);
    else if (f == "bin3")
        readBin3(path, out, stats);
    else if (f == "pcd")
        readPcd(path, out, stats);
    else if (f == "ply")
        readPly(path, out, stats);
    else if (f == "mm")
        out = loadPointsMapFile(path);
    else
        throw Error(path + ": unknown scan format '" + format +
                    "' (expected bin, bin3, pcd, ply or auto)");
}

PointCloud readCloud(const std::string& path, const std::string& format, ReadStats* stats)
{
    PointCloud c;
    readCloud(path, format, c, stats);
    return c;
}

}  // namespace locus
