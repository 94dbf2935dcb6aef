#pragma once
// Reader of the per-scan stats CSV written by locus-odometry --out-stats (one ScanStats per row).
#include <locus/odometry/ScanStats.h>

#include <string>
#include <vector>

namespace locus
{
/// Reads the CSV by its header names, so column order does not matter and unknown columns are
/// ignored. Required columns: index, stamp, points_in, points_filtered, leaf_size, ms_total,
/// ms_scan_to_scan, ms_scan_to_map; every other ScanStats column is read when present. Throws
/// locus::Error naming the file (and line / column) for a missing file, a missing required
/// column, a row with the wrong number of fields or a value that is not a number.
std::vector<ScanStats> readStatsCsv(const std::string& path);

}  // namespace locus
