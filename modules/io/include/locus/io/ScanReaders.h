#pragma once
// Readers of single lidar scan files into locus::PointCloud.
#include <locus/common/PointCloud.h>

#include <cstddef>
#include <string>

namespace locus
{
/// What a scan reader found in one file.
struct ReadStats
{
    std::size_t pointsInFile = 0;      ///< point records stored in the file
    std::size_t nonFiniteDropped = 0;  ///< records dropped because a kept value was NaN or Inf
};

// Every reader fills x, y, z, plus `intensity` when the file has that channel and `time` (seconds,
// relative to the scan) when a PCD has a field `t`, `time` or `offset_ns` (nanoseconds, converted).
// Records whose x, y, z (or intensity/time, when read) are not finite are dropped and counted.
// Bad input (missing file, truncated data, malformed header) throws locus::Error naming the file
// and the problem. The overloads taking `out` reuse its buffers (no reallocation across scans).

/// KITTI Velodyne .bin: little-endian float32 records `x y z intensity` (16 bytes per point).
void readKittiBin(const std::string& path, PointCloud& out, ReadStats* stats = nullptr);
PointCloud readKittiBin(const std::string& path, ReadStats* stats = nullptr);

/// 3-float .bin: little-endian float32 records `x y z` (12 bytes per point), no intensity.
void readBin3(const std::string& path, PointCloud& out, ReadStats* stats = nullptr);
PointCloud readBin3(const std::string& path, ReadStats* stats = nullptr);

/// PCD v0.7, DATA ascii or binary; fields of any SIZE/TYPE (F 4/8, U and I 1/2/4/8) and COUNT.
/// POINTS is used when WIDTH/HEIGHT are 0. DATA binary_compressed is rejected with an error.
void readPcd(const std::string& path, PointCloud& out, ReadStats* stats = nullptr);
PointCloud readPcd(const std::string& path, ReadStats* stats = nullptr);

/// PLY, format ascii or binary_little_endian: element `vertex` with x y z (any scalar type) and an
/// optional `intensity` or `scalar_intensity`; other elements are skipped.
void readPly(const std::string& path, PointCloud& out, ReadStats* stats = nullptr);
PointCloud readPly(const std::string& path, ReadStats* stats = nullptr);

/// Dispatches on `format`: "bin" (KITTI), "bin3", "pcd", "ply", "mm" (MRPT serialized points map,
/// loadPointsMapFile) or "auto" (by the file extension: .bin = KITTI, .pcd, .ply, .mm). An unknown
/// format throws locus::Error.
void readCloud(const std::string& path, const std::string& format, PointCloud& out,
               ReadStats* stats = nullptr);
PointCloud readCloud(const std::string& path, const std::string& format = "auto",
                     ReadStats* stats = nullptr);

/// True for "bin", "bin3", "pcd", "ply", "mm" and "auto".
bool isCloudFormat(const std::string& format);
/// The file extension (lower case, with the dot) of a format: ".bin", ".pcd", ".ply" or ".mm".
/// Throws locus::Error for "auto" or an unknown format.
std::string cloudFormatExtension(const std::string& format);

}  // namespace locus
