// The only place where odometry parameters meet YAML: every key is optional, typed, range-checked,
// and unknown keys are rejected (MRPT's yaml would silently truncate or ignore them).
#include <locus/common/Error.h>
#include <locus/common/YamlParams.h>
#include <locus/odometry/OdometryParams.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

namespace locus
{
OdometryParams OdometryParams::defaults()
{
    OdometryParams p;
    // Scan-to-scan (original: 1.0 m correspondences, epsilon 1e-3, 20 iterations, 1 m / 1 rad).
    p.scanToScan.registration.maxCorrespondenceDistance = 1.0;
    p.scanToScan.registration.transformationEpsilon = 1e-3;
    p.scanToScan.registration.maxIterations = 20;
    // Scan-to-submap (original: 0.2 m, epsilon 1e-5, 20 iterations). Our map holds voxel
    // centroids of keyframes, so a wider gate than 0.2 m is needed at coarse leaf sizes.
    p.scanToMap.registration.maxCorrespondenceDistance = 0.5;
    // The original's epsilons are PCL's, a bound on the SQUARED change of the transform; ours bound
    // the step itself (m and rad), so 1e-4 here is still tighter than the original's 1e-5.
    p.scanToMap.registration.transformationEpsilon = 1e-4;
    p.scanToMap.registration.maxIterations = 20;
    p.scanToMap.gateLeafFactor = 1.0;
    return p;
}

void OdometryParams::validate() const
{
    auto req = [](bool ok, const std::string& what)
    {
        if (!ok) throw Error("OdometryParams: " + what);
    };
    req(threads >= 1 && threads <= 64, "threads must be in [1, 64]");
    req(preprocess.voxel.n_desired >= 1, "preprocess.voxel.n_desired must be >= 1");
    for (const StageParams* s : {&scanToScan, &scanToMap})
    {
        req(s->registration.maxCorrespondenceDistance > 0,
            "max_correspondence_distance must be > 0");
        req(s->registration.maxIterations >= 1, "max_iterations must be >= 1");
        req(s->maxSpeed > 0 && s->maxAngularSpeed > 0, "max_speed/max_angular_speed must be > 0");
    }
    req(motionModel == "constant_velocity" || motionModel == "none",
        "motion_model must be constant_velocity or none");
    req(minPoints >= 6, "min_points must be >= 6");
}

namespace
{
void readRegistration(YamlSection s, StageParams& st)
{
    auto& r = st.registration;
    st.enabled = s.getBool("enabled", st.enabled);
    r.residual = s.getEnum("residual", r.residual, kResidualTypeNames);
    r.maxCorrespondenceDistance =
        s.getDouble("max_correspondence_distance", r.maxCorrespondenceDistance, 1e-3, 100.0);
    r.maxIterations = s.getInt("max_iterations", r.maxIterations, 1, 1000);
    r.solverIterations = s.getInt("solver_iterations", r.solverIterations, 1, 100);
    r.transformationEpsilon =
        s.getDouble("transformation_epsilon", r.transformationEpsilon, 1e-12, 1.0);
    r.covarianceEpsilon = s.getDouble("covariance_epsilon", r.covarianceEpsilon, 1e-9, 1.0);
    r.robustLoss = s.getEnum("robust_loss", r.robustLoss, kRobustLossNames);
    r.robustScale = s.getDouble("robust_scale", r.robustScale, 1e-6, 1e6);
    r.robustScaleFromResiduals =
        s.getBool("robust_scale_from_residuals", r.robustScaleFromResiduals);
    r.normalTilt = s.getBool("normal_tilt", r.normalTilt);
    r.stopOnCycle = s.getBool("stop_on_cycle", r.stopOnCycle);
    r.normalDistanceOnly = s.getBool("normal_distance_only", r.normalDistanceOnly);
    r.minCorrespondences = s.getInt("min_correspondences", r.minCorrespondences, 6, 1000000);
    st.maxSpeed = s.getDouble("max_speed", st.maxSpeed, 1e-3, 1000.0);
    st.maxAngularSpeed = s.getDouble("max_angular_speed", st.maxAngularSpeed, 1e-3, 1000.0);
    st.gateLeafFactor = s.getDouble("gate_leaf_factor", st.gateLeafFactor, 0.0, 10.0);
    st.adaptiveGate = s.getBool("adaptive_gate", st.adaptiveGate);
    st.gateSigmas = s.getDouble("adaptive_gate_sigmas", st.gateSigmas, 0.1, 100.0);
    st.gateFloorLeaves = s.getDouble("adaptive_gate_floor_leaves", st.gateFloorLeaves, 0.0, 100.0);
    st.gateCapped = s.getBool("adaptive_gate_capped", st.gateCapped);
    s.finish();
}

void readVoxelFilter(YamlSection v, AdaptiveVoxelFilterParams& vf)
{
    vf.n_desired = v.getInt("n_desired", vf.n_desired, 10, 10000000);
    vf.initial_leaf = v.getDouble("initial_leaf", vf.initial_leaf, 1e-4, 100.0);
    vf.min_leaf = v.getDouble("min_leaf", vf.min_leaf, 1e-4, 100.0);
    vf.max_leaf = v.getDouble("max_leaf", vf.max_leaf, 1e-4, 100.0);
    if (vf.max_leaf < vf.min_leaf) throw Error(v.where("max_leaf") + ": must be >= min_leaf");
    vf.adaptive = v.getBool("adaptive", vf.adaptive);
    vf.gain = v.getDouble("gain", vf.gain, 0.01, 2.0);
    vf.max_passes = v.getInt("max_passes", vf.max_passes, 1, 10);
    vf.tolerance = v.getDouble("tolerance", vf.tolerance, 0.0, 1.0);
    v.finish();
}

void readNormals(YamlSection n, NormalEstimatorParams& ne, int& k2d)
{
    ne.k = n.getInt("k", ne.k, 3, 200);
    k2d = n.getInt("k_2d", k2d, 3, 200);
    ne.radius = n.getDouble("radius", ne.radius, 0.0, 100.0);
    ne.tilt_variance = n.getBool("tilt_variance", ne.tilt_variance);
    n.finish();
}

void readPreprocess(YamlSection s, ObservationProcessorParams& pp)
{
    pp.range.min_range = s.getDouble("min_range", pp.range.min_range, 0.0, 1000.0);
    pp.range.max_range = s.getDouble("max_range", pp.range.max_range, 0.01, 10000.0);
    if (pp.range.max_range <= pp.range.min_range)
        throw Error(s.where("max_range") + ": must be greater than min_range");
    pp.laser_2d_aperture_deg =
        s.getDouble("laser_2d_aperture_deg", pp.laser_2d_aperture_deg, 0.0, 360.0);
    readVoxelFilter(s.section("voxel"), pp.voxel);
    readNormals(s.section("normals"), pp.normals, pp.normals_k_2d);
    s.finish();
}

void readBodyFilter(YamlSection s, BodyFilterParams& b)
{
    b.enabled = s.getBool("enabled", b.enabled);
    b.minX = s.getDouble("min_x", b.minX, -100, 100);
    b.minY = s.getDouble("min_y", b.minY, -100, 100);
    b.minZ = s.getDouble("min_z", b.minZ, -100, 100);
    b.maxX = s.getDouble("max_x", b.maxX, -100, 100);
    b.maxY = s.getDouble("max_y", b.maxY, -100, 100);
    b.maxZ = s.getDouble("max_z", b.maxZ, -100, 100);
    b.yaw = s.getDouble("yaw", b.yaw, -M_PI, M_PI);
    if (b.minX > b.maxX || b.minY > b.maxY || b.minZ > b.maxZ)
        throw Error(s.where("min_x") + ": the box min must be <= max on every axis");
    s.finish();
}

void readLidars(YamlSection s, CloudMergerParams& l)
{
    l.syncTolerance = s.getDouble("sync_tolerance", l.syncTolerance, 0.0, 10.0);
    l.healthTimeout = s.getDouble("health_timeout", l.healthTimeout, 1e-3, 3600.0);
    // A comma-separated list of sensor labels, blanks around each trimmed.
    const std::string expected = s.getString("expected", "");
    l.expectedLidars.clear();
    std::stringstream ss(expected);
    std::string item;
    while (std::getline(ss, item, ','))
    {
        const auto b = item.find_first_not_of(' '), e = item.find_last_not_of(' ');
        if (b != std::string::npos) l.expectedLidars.push_back(item.substr(b, e - b + 1));
    }
    s.finish();
}

void readPriors(YamlSection s, SensorPriorParams& r)
{
    r.useOdometry = s.getBool("use_odometry", r.useOdometry);
    r.useImu = s.getBool("use_imu", r.useImu);
    r.imuYawOnly = s.getBool("imu_yaw_only", r.imuYawOnly);
    r.freshness = s.getDouble("freshness", r.freshness, 1e-3, 60.0);
    r.maxExtrapolation = s.getDouble("max_extrapolation", r.maxExtrapolation, 0.0, 1.0);
    r.gravitySigma = s.getDouble("gravity_sigma", r.gravitySigma, 0.0, 1.0);
    r.motionPrior = s.getBool("motion_prior", r.motionPrior);
    r.holdUnobserved = s.getBool("hold_unobserved", r.holdUnobserved);
    r.odometrySigmaTranslation =
        s.getDouble("odometry_sigma_translation", r.odometrySigmaTranslation, 1e-6, 100.0);
    r.odometrySigmaRotation =
        s.getDouble("odometry_sigma_rotation", r.odometrySigmaRotation, 1e-6, 100.0);
    r.imuSigmaRotation = s.getDouble("imu_sigma_rotation", r.imuSigmaRotation, 1e-6, 100.0);
    r.accelerationSigma = s.getDouble("acceleration_sigma", r.accelerationSigma, 1e-6, 1000.0);
    r.angularAccelerationSigma =
        s.getDouble("angular_acceleration_sigma", r.angularAccelerationSigma, 1e-6, 1000.0);
    r.deviationWindow = s.getInt("deviation_window", r.deviationWindow, 1, 100000);
    r.odometryScaleWindow = s.getDouble("odometry_scale_window", r.odometryScaleWindow, 0.0, 1e6);
    r.trackingVelocity = s.getBool("tracking_velocity", r.trackingVelocity);
    s.finish();
}

void readDeskew(YamlSection s, DeskewParams& d)
{
    d.enabled = s.getBool("enabled", d.enabled);
    d.bins = s.getInt("bins", d.bins, 1, 100000);
    s.finish();
}

void readDegeneracy(YamlSection s, DegeneracyParams& d)
{
    d.enabled = s.getBool("enabled", d.enabled);
    d.conditionThreshold = s.getDouble("condition_threshold", d.conditionThreshold, 1.0, 1e12);
    s.finish();
}

void readKeyframes(YamlSection s, KeyframeParams& k)
{
    k.translation = s.getDouble("translation", k.translation, 0.0, 1000.0);
    k.rotation = s.getDouble("rotation", k.rotation, 0.0, M_PI);
    s.finish();
}

/// Returns map.refine_normals: its neighbour count is preprocess.normals.k, set by the caller.
bool readMap(YamlSection s, LocalMapParams& m)
{
    m.type = s.getEnum("type", m.type, {"double_buffered", "ikd_tree", "voxel_hash"});
    m.windowHalfSize = s.getDouble("window_half_size", m.windowHalfSize, 1.0, 1e5);
    m.recenterDistance = s.getDouble("recenter_distance", m.recenterDistance, 0.1, 1e5);
    if (m.recenterDistance > m.windowHalfSize)
        throw Error(s.where("recenter_distance") + ": must be <= window_half_size");
    m.voxelLeaf = s.getDouble("voxel_leaf", m.voxelLeaf, 0.0, 10.0);
    m.deterministic = s.getBool("deterministic", m.deterministic);
    m.deterministicLag = s.getInt("deterministic_lag", m.deterministicLag, 0, 100);
    m.kdLeafMaxSize = s.getInt("kd_leaf_max_size", m.kdLeafMaxSize, 1, 1000);
    m.ikdDeleteRatio = s.getDouble("ikd_delete_ratio", m.ikdDeleteRatio, 0.01, 0.99);
    m.ikdBalanceRatio = s.getDouble("ikd_balance_ratio", m.ikdBalanceRatio, 0.5, 0.99);
    m.ikdBackgroundRebuildSize =
        s.getInt("ikd_background_rebuild_size", m.ikdBackgroundRebuildSize, 0, 100000000);
    m.voxelSize = s.getDouble("voxel_size", m.voxelSize, 0.01, 100.0);
    m.voxelMaxPoints = s.getInt("voxel_max_points", m.voxelMaxPoints, 1, 65535);
    const bool refine = s.getBool("refine_normals", m.refineNormalsK > 0);
    m.refineBudget = s.getDouble("refine_budget", m.refineBudget, 0.0, 1000.0);
    if (refine && m.type != "double_buffered")
        throw Error(s.where("refine_normals") + ": implemented by type double_buffered only");
    s.finish();
    return refine;
}

void readRecovery(YamlSection s, RecoveryParams& r)
{
    r.enabled = s.getBool("enabled", r.enabled);
    r.minInlierRatio = s.getDouble("min_inlier_ratio", r.minInlierRatio, 0.0, 1.0);
    r.relativeInlierDrop = s.getDouble("relative_inlier_drop", r.relativeInlierDrop, 0.0, 1.0);
    r.onUnconverged = s.getBool("on_unconverged", r.onUnconverged);
    r.yawStepDeg = s.getDouble("yaw_step_deg", r.yawStepDeg, 0.0, 180.0);
    r.maxYawDeg = s.getDouble("max_yaw_deg", r.maxYawDeg, 0.0, 180.0);
    r.tryIdentity = s.getBool("try_identity", r.tryIdentity);
    r.scorePoints = s.getInt("score_points", r.scorePoints, 16, 1000000);
    r.hypothesisIterations = s.getInt("hypothesis_iterations", r.hypothesisIterations, 1, 100);
    r.convergedHypotheses = s.getInt("converged_hypotheses", r.convergedHypotheses, 1, 100);
    s.finish();
}

/// The keys of `tree` over `p` (every key not in the file keeps p's value): the parse of one file.
OdometryParams parseOver(OdometryParams p, const mrpt::containers::yaml& tree,
                         const std::string& origin)
{
    YamlSection top(tree, origin);
    top.getString("base", "");  // resolved by the caller (loadOdometryParams)
    p.threads = top.getInt("threads", p.threads, 1, 64);
    p.motionModel = top.getEnum("motion_model", p.motionModel, {"constant_velocity", "none"});
    p.minPoints = top.getInt("min_points", p.minPoints, 6, 10000000);
    p.planar = top.getEnum("planar", p.planar, {"auto", "true", "false"});
    readPreprocess(top.section("preprocess"), p.preprocess);
    readBodyFilter(top.section("body_filter"), p.bodyFilter);
    readLidars(top.section("lidars"), p.lidars);
    readPriors(top.section("priors"), p.priors);
    readDeskew(top.section("deskew"), p.deskew);
    readDegeneracy(top.section("degeneracy"), p.degeneracy);
    readRegistration(top.section("scan_to_scan"), p.scanToScan);
    readRegistration(top.section("scan_to_map"), p.scanToMap);
    readKeyframes(top.section("keyframes"), p.keyframes);
    const bool refineNormals = readMap(top.section("map"), p.map);
    readRecovery(top.section("recovery"), p.recovery);
    top.finish();
    p.map.refineNormalsK = refineNormals ? p.preprocess.normals.k : 0;
    p.map.refineNormalsK2d = refineNormals ? p.preprocess.normals_k_2d : 0;
    for (const auto& [stage, name] :
         {std::pair{&p.scanToScan, "scan_to_scan"}, std::pair{&p.scanToMap, "scan_to_map"}})
    {
        if (stage->registration.normalDistanceOnly &&
            stage->registration.residual != ResidualType::NormalGicp)
            throw Error(origin + ": key '" + name +
                        ".normal_distance_only': applies to residual normal_gicp only");
        if (stage->registration.normalTilt && !p.preprocess.normals.tilt_variance)
            throw Error(origin + ": key '" + name +
                        ".normal_tilt': needs preprocess.normals.tilt_variance: true (the normals' "
                        "tilts are computed there)");
    }
    p.validate();
    return p;
}

/// `namedBy`: where a base file was named ("" for the file given by the caller).
std::string readTextFile(const std::string& path, const std::string& namedBy)
{
    const std::string who = namedBy.empty() ? path : namedBy + ": '" + path + "'";
    // A directory or a device (/dev/zero would never end) is not a parameter file.
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw Error(who + ": cannot open parameter file (" +
                    (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file") +
                    ")");
    std::ifstream f(path);
    if (!f) throw Error(who + ": cannot open parameter file");
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

/// loadOdometryParams through the chain of `base` files (`chain`: the files that include this one;
/// `namedBy`: the key that named this file, for errors).
OdometryParams loadChain(const std::string& path, std::vector<std::string> chain,
                         const std::string& namedBy)
{
    const std::string text = readTextFile(path, namedBy);
    const mrpt::containers::yaml tree = parseYamlText(text, path);
    OdometryParams start = OdometryParams::defaults();
    YamlSection probe(tree, path);
    const std::string base = probe.getString("base", "");
    if (probe.has("base"))
    {
        if (base.empty()) throw Error(probe.where("base") + ": must name a parameter file");
        // Relative to the directory of the file that names it, as an #include.
        std::filesystem::path b(base);
        if (b.is_relative()) b = std::filesystem::path(path).parent_path() / b;
        const std::string resolved = b.lexically_normal().string();
        chain.push_back(std::filesystem::path(path).lexically_normal().string());
        if (std::find(chain.begin(), chain.end(), resolved) != chain.end())
            throw Error(probe.where("base") + ": '" + base +
                        "' includes this file again (a cycle of base files)");
        if (chain.size() > 16)
            throw Error(probe.where("base") + ": more than 16 nested base files");
        start = loadChain(resolved, chain, probe.where("base"));
    }
    return parseOver(start, tree, path);
}
}  // namespace

OdometryParams parseOdometryParams(const std::string& text, const std::string& origin)
{
    const mrpt::containers::yaml tree = parseYamlText(text, origin);
    YamlSection probe(tree, origin);
    if (probe.has("base"))
        throw Error(probe.where("base") +
                    ": a base file is resolved only when the parameters are read from a file "
                    "(loadOdometryParams)");
    return parseOver(OdometryParams::defaults(), tree, origin);
}

OdometryParams loadOdometryParams(const std::string& path)
{
    return loadChain(path, {}, "");
}

}  // namespace locus
