#pragma once
// The per-scan stats CSV (one ScanStats per row): written by locus-odometry --out-stats, read by
// the run report and the tests. Writer and reader share one column table (StatsCsv.cpp), so they
// cannot disagree on a column's name, order or type.
#include <locus/odometry/ScanStats.h>

#include <cstdio>
#include <string>
#include <vector>

namespace locus
{
/// The header line (no newline): the column names in file order. Scripts parse this file, so
/// columns are only ever appended.
std::string statsCsvHeader();
/// One row (with its newline), each value in its column's fixed format. Commas, newlines and double
/// quotes in text values become spaces.
std::string statsCsvRow(const ScanStats& s);

/// Writes the header at construction and one row per write(), each flushed, so an interrupted run
/// keeps every complete row. When a write fails (disk full) the partial row is cut off again.
/// Throws locus::Error naming the file when it cannot be opened or written.
class StatsCsvWriter
{
   public:
    explicit StatsCsvWriter(const std::string& path);
    ~StatsCsvWriter();
    StatsCsvWriter(const StatsCsvWriter&) = delete;
    StatsCsvWriter& operator=(const StatsCsvWriter&) = delete;
    void write(const ScanStats& s);

   private:
    std::string path_;
    std::FILE* f_ = nullptr;
};

/// Reads the CSV by its header names, so column order does not matter and unknown columns are
/// ignored. Required columns: index, stamp, points_in, points_filtered, leaf_size, ms_total,
/// ms_scan_to_scan, ms_scan_to_map; every other column is read when present. Throws locus::Error
/// naming the file (and line / column) for a missing file, a missing required column, a row with
/// the wrong number of fields or a value that is not a number.
std::vector<ScanStats> readStatsCsv(const std::string& path);

}  // namespace locus
