#include "RunOutputs.h"

#include <locus/common/Error.h>
#include <locus/io/PointsMapConversion.h>
#include <mrpt/obs/CObservationRobotPose.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace locus
{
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

MrptRunOutputs::MrptRunOutputs(const MrptOutputOptions& options) : options_(options)
{
    if (!options_.rawlog.empty()) rawlog_ = std::make_unique<RawlogWriter>(options_.rawlog);
    if (!options_.simplemap.empty())
        simplemap_.emplace(options_.keyframeObservation, "LOCUS_KEYFRAME",
                           options_.simplemap + ".keyframes.tmp");
    if (!options_.globalMap.empty())
    {
        const std::string ext = std::filesystem::path(options_.globalMap).extension().string();
        if (ext != ".ply" && ext != ".mm")
            throw Error("--out-global-map: " + options_.globalMap +
                        ": unknown format (use .ply or .mm)");
        globalMap_.emplace(options_.globalMapParams);
    }
}

bool MrptRunOutputs::isOwnPose(const mrpt::obs::CObservation& obs)
{
    const bool own = obs.sensorLabel == options_.poseLabel &&
                     dynamic_cast<const mrpt::obs::CObservationRobotPose*>(&obs);
    ownPoses_ += own;
    return own;
}

void MrptRunOutputs::onInput(const mrpt::obs::CObservation::Ptr& obs)
{
    if (rawlog_) rawlog_->write(obs);
}

void MrptRunOutputs::onPosed(const LidarOdometry& odom, const ScanStats& st)
{
    const auto pdf = odom.currentPosePdf();
    if (rawlog_) rawlog_->write(makePoseObservation(pdf, odom.currentPose().t, options_.poseLabel));
    if (!st.keyframe || (!simplemap_ && !globalMap_)) return;
    const PointCloud body = odom.lastScanAtStamp();
    if (simplemap_) simplemap_->add(pdf, body, odom.currentPose().t);
    if (globalMap_) globalMap_->insert(body, odom.currentPose().T);
}

std::vector<std::string> MrptRunOutputs::finish()
{
    // Every output is attempted even when one fails (no computed output is lost); the first
    // failure is reported after the others were written.
    std::vector<std::string> lines;
    std::string firstError;
    const auto attempt = [&](const auto& write)
    {
        try
        {
            write();
        }
        catch (const std::exception& e)
        {
            if (firstError.empty()) firstError = e.what();
        }
    };
    if (ownPoses_ > 0)
        lines.push_back("input: " + std::to_string(ownPoses_) + " '" + options_.poseLabel +
                        "' poses of an earlier run ignored");
    if (rawlog_)
        attempt(
            [&]
            {
                rawlog_->close();
                lines.push_back("rawlog: " + options_.rawlog + " (" +
                                std::to_string(rawlog_->count()) +
                                " observations, poses labelled " + options_.poseLabel + ")");
            });
    if (simplemap_)
        attempt(
            [&]
            {
                simplemap_->save(options_.simplemap);
                lines.push_back("simplemap: " + options_.simplemap + " (" +
                                std::to_string(simplemap_->size()) + " keyframes)");
            });
    if (globalMap_)
        attempt(
            [&]
            {
                if (std::filesystem::path(options_.globalMap).extension() == ".mm")
                    savePointsMapFile(options_.globalMap, globalMap_->points());
                else
                    writePlyWithNormals(options_.globalMap, globalMap_->points());
                char buf[160];
                std::snprintf(buf, sizeof(buf), " (%zu points, voxel %.3g m)", globalMap_->size(),
                              globalMap_->resolution());
                lines.push_back("global map: " + options_.globalMap + buf);
            });
    if (!firstError.empty()) throw Error(firstError);
    return lines;
}

}  // namespace locus
