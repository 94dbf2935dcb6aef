#include "RunOutputs.h"

#include <locus/common/Error.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace locus
{
StatsCsvWriter::StatsCsvWriter(const std::string& path) : path_(path)
{
    f_ = std::fopen(path.c_str(), "w");
    if (!f_) throw Error(path + ": cannot open for writing: " + std::strerror(errno));
    std::fputs(
        "index,stamp,points_in,points_filtered,leaf_size,ms_total,ms_preprocess,ms_scan_to_scan,"
        "ms_scan_to_map,ms_map_update,s2s_iterations,s2m_iterations,s2s_cost,s2m_cost,"
        "s2m_inlier_ratio,condition_number,prior,keyframe,recovered,hypotheses,s2s_rejected,"
        "s2m_rejected,skipped,skip_reason,map_points,lidars,deskewed,degenerate_directions,cpu_"
        "ms\n",
        f_);
    std::fflush(f_);
}

StatsCsvWriter::~StatsCsvWriter()
{
    if (f_) std::fclose(f_);
}

void StatsCsvWriter::write(const ScanStats& s)
{
    std::string reason = s.skipReason;
    for (char& c : reason)
        if (c == ',' || c == '\n' || c == '"') c = ' ';
    // One row, in the header's column order.
    char buf[1024];
    const int len = std::snprintf(
        buf, sizeof(buf),
        "%zu,%.6f,%zu,%zu,%.4f,%.3f,%.3f,%.3f,%.3f,%.3f,%d,%d,%.6g,%.6g,%.4f,%.4g,%s,%d,%d,%d,%d,"
        "%d,%d,%s,%zu,%zu,%d,%d,%.3f\n",
        s.index, s.stamp, s.pointsIn, s.pointsFiltered, s.leafSize, s.msTotal, s.msPreprocess,
        s.msScanToScan, s.msScanToMap, s.msMapUpdate, s.s2sIterations, s.s2mIterations, s.s2sCost,
        s.s2mCost, s.s2mInlierRatio, s.conditionNumber, s.prior.c_str(), int(s.keyframe),
        int(s.recovered), s.hypotheses, int(s.s2sRejected), int(s.s2mRejected), int(s.skipped),
        reason.c_str(), s.mapPoints, s.lidars, int(s.deskewed), s.degenerateDirections, s.cpuMs);
    const long good = std::ftell(f_);
    if (len < 0 || len >= int(sizeof(buf)) || std::fputs(buf, f_) < 0 || std::fflush(f_) != 0)
    {
        const int err = errno;
        // Disk full: cut the partial row so the CSV stays parseable up to the last scan.
        if (good >= 0 && ftruncate(fileno(f_), good) == 0) std::fseek(f_, good, SEEK_SET);
        throw Error(path_ + ": write failed: " + std::strerror(err));
    }
}

void writePlyWithNormals(const std::string& path, const PointCloud& c)
{
    const std::string tmp = path + ".tmp";
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw Error(path + ": cannot open for writing: " + std::strerror(errno));
    const bool withN = c.hasNormals();
    std::fprintf(f, "ply\nformat binary_little_endian 1.0\ncomment locus-odometry local map\n");
    std::fprintf(f, "element vertex %zu\nproperty float x\nproperty float y\nproperty float z\n",
                 c.size());
    if (withN) std::fprintf(f, "property float nx\nproperty float ny\nproperty float nz\n");
    std::fprintf(f, "end_header\n");
    bool ok = true;
    for (std::size_t i = 0; i < c.size() && ok; i++)
    {
        float v[6] = {c.x[i], c.y[i], c.z[i], 0, 0, 0};
        if (withN)
        {
            v[3] = c.nx[i];
            v[4] = c.ny[i];
            v[5] = c.nz[i];
        }
        ok = std::fwrite(v, sizeof(float), withN ? 6 : 3, f) == (withN ? 6u : 3u);
    }
    ok = (std::fclose(f) == 0) && ok;
    if (!ok)
    {
        std::remove(tmp.c_str());
        throw Error(path + ": write failed (disk full?)");
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
        throw Error(path + ": cannot rename temporary file: " + std::strerror(errno));
}

}  // namespace locus
