// Prints ms per step of ObservationProcessor on real scans (1 thread, n_desired 3000).
// Usage: bench_preprocess [repeats] [normal threads]   (data from LOCUS_DATA_DIR or ../shared/data)
#include <locus/common/Statistics.h>
#include <locus/common/Timing.h>
#include <locus/preprocess/ObservationProcessor.h>
#include <mrpt/maps/CPointsMapXYZI.h>
#include <mrpt/obs/CObservationPointCloud.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "locus_test_data.h"
#include "scan_readers.h"

namespace
{
void bench(const std::string& name, const locus::PointCloud& scan, int repeats, int threads)
{
    auto m = mrpt::maps::CPointsMapXYZI::Create();
    m->resize(scan.size());
    for (std::size_t i = 0; i < scan.size(); i++)
    {
        m->setPointFast(i, scan.x[i], scan.y[i], scan.z[i]);
        m->setPointIntensity(i, scan.intensity[i]);
    }
    mrpt::obs::CObservationPointCloud obs;
    obs.pointcloud = m;
    locus::ObservationProcessorParams params;  // defaults: n_desired 3000
    params.normals.threads = threads;
    locus::ObservationProcessor proc(params);
    locus::PointCloud body;
    std::vector<double> ex, rf, tr, vx, nm, tot;
    for (int r = 0; r < repeats; r++)
    {
        proc.process(obs, body);
        const auto& s = proc.lastStats();
        ex.push_back(s.t_extract_ms);
        rf.push_back(s.t_range_ms);
        tr.push_back(s.t_transform_ms);
        vx.push_back(s.t_voxel_ms);
        nm.push_back(s.t_normals_ms);
        tot.push_back(s.t_total_ms);
    }
    const auto& s = proc.lastStats();
    std::printf(
        "%s: %zu in, %zu after range, %zu out, leaf %.4f m (%d passes), %zu degenerate normals\n",
        name.c_str(), s.points_in, s.after_range, s.after_voxel, s.leaf_size, s.voxel_passes,
        s.degenerate_normals);
    std::printf(
        "  median ms over %d scans (%d normal threads): extract %.3f  range %.3f  transform %.3f  "
        "voxel %.3f "
        "(%.3f/pass)  normals %.3f  total %.3f\n",
        repeats, threads, locus::percentile(ex, 0.5), locus::percentile(rf, 0.5),
        locus::percentile(tr, 0.5), locus::percentile(vx, 0.5),
        locus::percentile(vx, 0.5) / s.voxel_passes, locus::percentile(nm, 0.5),
        locus::percentile(tot, 0.5));

    // Single voxel pass cost at the converged leaf (first-scan style, both passes).
    locus::AdaptiveVoxelFilter vf;
    locus::PointCloud out;
    std::vector<double> one;
    for (int r = 0; r < repeats; r++)
    {
        const auto t0 = locus::MonotonicClock::now();
        vf.voxelize(scan, s.leaf_size, out);
        one.push_back(locus::msSince(t0));
    }
    std::printf("  one voxel pass on the raw %zu points: %.3f ms\n", scan.size(),
                locus::percentile(one, 0.5));
}
}  // namespace

int main(int argc, char** argv)
{
    const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 30;
    const int threads = argc > 2 ? std::max(1, std::atoi(argv[2])) : 1;
    bench("HDL-64E udacity data_1/0000000000.pcd",
          locus::test::readPcdXYZIBinary(
              locus::test::dataPath("udacity_kitti_raw_hdl64/data_1/0000000000.pcd")),
          repeats, threads);
    bench("OS0-64 balm scans/000000.bin",
          locus::test::readKittiBin(locus::test::dataPath("balm_os0_indoor/scans/000000.bin")),
          repeats, threads);
    return 0;
}
