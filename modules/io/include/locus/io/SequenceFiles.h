#pragma once
// Side files of a scan sequence: the list of scan files, per-scan times, KITTI poses.
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace locus
{
/// True when `a` sorts before `b` in natural order: digit runs compare by value, so "full2.pcd"
/// comes before "full10.pcd" (names of equal width sort as plain text).
bool naturalLess(const std::string& a, const std::string& b);

/// The regular files in `dir` with the extension of `format` ("bin", "bin3" -> .bin, "pcd", "ply";
/// case-insensitive), full paths in natural order of their file names. Throws locus::Error naming
/// `dir` when it is missing, not a folder, empty, or holds no file of that format.
std::vector<std::string> listScanFiles(const std::string& dir, const std::string& format);

/// One UNIX time in seconds per line (blank lines and '#' comments skipped). Throws locus::Error
/// naming file:line for a malformed or non-finite value, or a time earlier than the one before.
std::vector<double> readTimesFile(const std::string& path);

/// KITTI poses.txt: 12 numbers per line, the row-major 3x4 matrix [R | t] (here T_world_sensor).
/// Throws locus::Error naming file:line for a wrong count, a non-finite value, or a rotation that
/// is not orthonormal (|R^T R - I| > 1e-3, det R < 0); rotations are re-orthonormalised.
std::vector<Eigen::Isometry3d> readKittiPoses(const std::string& path);

}  // namespace locus
