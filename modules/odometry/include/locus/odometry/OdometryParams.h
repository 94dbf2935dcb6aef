#pragma once
#include <locus/maps/LocalMap.h>
#include <locus/odometry/SensorPriors.h>
#include <locus/preprocess/BodyFilter.h>
#include <locus/preprocess/CloudMerger.h>
#include <locus/preprocess/ObservationProcessor.h>
#include <locus/preprocess/ScanAssembler.h>
#include <locus/registration/Registration.h>

#include <string>

namespace locus
{
/// One registration stage (scan-to-scan or scan-to-submap) with its per-step rejection thresholds.
struct StageParams
{
    bool enabled = true;
    RegistrationParams registration;
    /// A step faster than this over its time step is rejected. The original's per-scan limits
    /// (1 m, 1 rad) as rates at its 10 Hz: per scan they rejected real 1 Hz steps (BALM every 2nd
    /// scan: 1.08 m), and the recovery's every hypothesis with them.
    double maxSpeed = 10.0;         ///< m/s
    double maxAngularSpeed = 10.0;  ///< rad/s (a step's angle is also capped at pi)
    /// The correspondence gate used is max(max_correspondence_distance, leafFactor * leaf): map
    /// points are voxel centroids, so nearest neighbours of a perfectly aligned scan sit up to
    /// about one leaf apart at coarse leaves (0 disables).
    double gateLeafFactor = 0.0;
    /// Adaptive correspondence gate (issue 14, item 3; the idea of KISS-ICP's adaptive threshold,
    /// Vizzo et al. 2023, with the deviation taken from the motion prior): with a predicted motion
    /// that has sigmas, the gate is the distance a point can be from its match given the
    /// prediction's uncertainty, gate(a)^2 = (k sigma_t)^2 + (k sigma_r |a|)^2, at least
    /// gateFloorLeaves voxel leaves (the scan's discretisation). The prediction's sigmas follow the
    /// model's recent deviations (priors.deviation_window), so the gate is the data's own. Without
    /// sigmas (first scans, no motion prior) the fixed gate above is used.
    bool adaptiveGate = false;
    double gateSigmas = 3.0;       ///< k
    double gateFloorLeaves = 2.0;  ///< the gate's lower bound in voxel leaves of the scan
    /// The fixed gate above bounds the adaptive one: without a robust kernel an uncapped gate
    /// lets every far point match something when the prediction is weak (1 Hz steps).
    bool gateCapped = true;
};

struct KeyframeParams
{
    double translation = 1.0;  ///< m since the last keyframe (LOCUS 2.0 default)
    double rotation = 0.3;     ///< rad since the last keyframe
};

/// Recovery of a scan-to-submap result that failed, was over the step thresholds or failed the
/// innovation test against its prior: hypotheses scored cheaply, the best one registered.
struct RecoveryParams
{
    bool enabled = true;
    /// Extra triggers (0 = off) beside the innovation test, which a wrong minimum within a loose
    /// prior passes (BALM at 2 Hz): an inlier ratio below this ...
    double minInlierRatio = 0.6;
    /// ... or below this fraction of the running median of the accepted ones.
    double relativeInlierDrop = 0.75;
    /// ... or a registration that ended at its iteration limit without converging or cycling:
    /// its pose is no minimum of the cost, so no estimate to keep unquestioned. Off by default
    /// (issue-14 note, session 21: with convergedHypotheses 2 it passes BALM every 3rd scan
    /// phase 2, but the held-out every-4th rows get worse and the BALM latency reaches 3.02x).
    bool onUnconverged = false;
    /// Scan points (a stride subset) each hypothesis is refined and scored with.
    int scorePoints = 256;
    /// GICP iterations of each hypothesis on the subset before it is scored.
    int hypothesisIterations = 3;
    /// The best this many hypotheses by that score converge on the subset, and the one with the
    /// lowest cost at its minimum is registered with the whole scan (1: the best by that score).
    int convergedHypotheses = 1;
    /// Yaw hypotheses around the prediction: +-step, +-2 step, ... up to maxYaw (deg).
    double yawStepDeg = 15.0;
    double maxYawDeg = 60.0;
    /// Also try the pure-identity motion as a hypothesis.
    bool tryIdentity = true;
};

/// Degeneracy-aware update (tunnels): translation directions whose scan-to-submap Hessian
/// eigenvalue is below lambda_max / conditionThreshold keep the prior's motion instead of the
/// registration's (solution remapping, Zhang, Kaess & Singh, ICRA 2016); their covariance is
/// inflated. Off by default since the MAP motion prior (issue 14): the switch fired on
/// feature-rich scans (normal-scatter condition 25-28 > 10 in the simulated urban world) and the
/// generalization protocol is worse with it (pure-lidar cave / urban APE max 41 % / 62 % of the
/// distance with it, 0.11 % / 0.10 % without).
struct DegeneracyParams
{
    bool enabled = false;
    double conditionThreshold = 10.0;
};

struct OdometryParams
{
    int threads = 1;
    ObservationProcessorParams preprocess;
    BodyFilterParams bodyFilter;
    CloudMergerParams lidars;
    SensorPriorParams priors;
    DeskewParams deskew;
    DegeneracyParams degeneracy;
    StageParams scanToScan;
    StageParams scanToMap;
    KeyframeParams keyframes;
    LocalMapParams map;
    RecoveryParams recovery;
    /// "constant_velocity" or "none" (identity prior when no sensor prior is available).
    std::string motionModel = "constant_velocity";
    /// Scans with fewer points than this after filtering are skipped (pose kept).
    int minPoints = 100;
    /// Registration in SE(2) (x, y, yaw; RegistrationParams::planar): "auto" for scans whose
    /// lidars are all 2D scanners, "true" for every scan (a 3D robot on a flat floor), "false"
    /// never.
    std::string planar = "auto";

    /// Defaults of the LOCUS 2.0 paper/original code (see docs): scan-to-scan 1.0 m / 1e-3 /
    /// 20 iterations, scan-to-submap epsilon 1e-5 / 20 iterations.
    static OdometryParams defaults();
    /// Throws locus::Error naming the field when a value is out of range.
    void validate() const;
};

/// Reads and validates a YAML parameter file (every key optional; unknown keys, wrong types and
/// out-of-range values are errors naming "<file>: key 'a.b'" and the allowed range).
/// A top-level `base: OTHER.yaml` (relative to this file's directory) reads OTHER first: every
/// key this file does not set keeps OTHER's value (e.g. params/radish_2d.yaml is
/// params/default.yaml with the Radish logs' own settings). Bases may nest; a cycle is an error.
OdometryParams loadOdometryParams(const std::string& yamlPath);
/// The same from YAML text (origin names the source in errors); `base` is an error here (a text
/// has no directory to resolve it in, and parsing never opens files).
OdometryParams parseOdometryParams(const std::string& yamlText, const std::string& origin);

}  // namespace locus
