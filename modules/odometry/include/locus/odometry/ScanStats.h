#pragma once
#include <cstddef>
#include <string>

namespace locus
{
/// Per-scan record: the paper's timings (callback, scan-to-scan, scan-to-submap) and the filter,
/// registration and degeneracy figures. One row of the stats CSV.
struct ScanStats
{
    std::size_t index = 0;           ///< scan counter (0-based, every point-cloud observation)
    double stamp = 0;                ///< s
    std::size_t pointsIn = 0;        ///< raw points in the observation
    std::size_t pointsFiltered = 0;  ///< after range + adaptive voxel filter
    double leafSize = 0;             ///< m
    double msPreprocess = 0, msScanToScan = 0, msScanToMap = 0, msMapUpdate = 0, msTotal = 0;
    /// Part of msScanToMap spent getting the map's registration target (wall ms): with the
    /// double-buffered map in deterministic mode, the wait for the background rebuild of the
    /// keyframe it serves (map.deterministic_lag scans old; 0 when it had finished). The calling
    /// thread sleeps meanwhile, so this is wall time that cpuMs does not show.
    double msMapWait = 0;
    /// CPU time of the calling thread for this scan (ms): robust to a loaded machine, excludes
    /// worker threads (equal to the work with threads = 1, but for the background map rebuild).
    double cpuMs = 0;
    /// Minor page faults of the calling thread for this scan (fresh pages the allocator mapped and
    /// the pipeline touched; ~0 in steady state when the buffers are reused).
    std::size_t minorFaults = 0;
    /// The odometry scale estimate after this scan (priors.odometry_scale_window; 1 when off).
    double odometryScale = 1.0;
    int s2sIterations = 0, s2mIterations = 0;
    double s2sCost = 0, s2mCost = 0;
    double s2mInlierRatio = 0;
    /// Degeneracy: lambda_max / lambda_min of the target-normal scatter at the scan-to-map solution
    double conditionNumber = 0;
    int degenerateDirections = 0;  ///< translation directions taken from the prior (tunnels)
    std::string prior = "none";    ///< prior source: odometry | imu | constant_velocity | none
    /// The sensor prior (odometry/IMU) failed the innovation test against a lidar result that
    /// constrains it, and the constant-velocity prediction replaced it for this scan.
    bool priorRejected = false;
    /// Innovation test of the scan-to-submap result against its motion prior: Mahalanobis
    /// distance^2 and the directions tested (0: no prior or no direction the lidar constrains).
    double innovationD2 = 0;
    int innovationDof = 0;
    /// Largest posterior standard deviation of the scan-to-submap pose (m, rad): where the lidar
    /// is weak it is the prior's.
    double sdTranslation = 0, sdRotation = 0;
    std::size_t lidars = 0;  ///< lidars merged into this scan
    bool deskewed = false;   ///< motion distortion corrected
    bool keyframe = false;
    bool recovered = false;  ///< the multi-hypothesis recovery replaced the first result
    int hypotheses = 0;      ///< registrations tried by the recovery
    /// The recovered pose failed the innovation test that the result in hand had passed with its
    /// full power, and was not used (ScanMatcher::recover).
    bool recoveryVetoed = false;
    bool s2sRejected = false, s2mRejected = false;  ///< a stage result was over its thresholds
    bool skipped = false;
    std::string skipReason;
    std::size_t mapPoints = 0;
};

}  // namespace locus
