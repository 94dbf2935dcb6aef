#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/odometry/OdometryParams.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "locus_test_data.h"

namespace
{
std::string errorOf(const std::string& yaml)
{
    try
    {
        locus::parseOdometryParams(yaml, "p.yaml");
    }
    catch (const locus::Error& e)
    {
        return e.what();
    }
    return "";
}
}  // namespace

TEST(OdometryParams, EveryShippedParamsFileLoads)
{
    int n = 0;
    for (const auto& e : std::filesystem::directory_iterator(locus::test::sourcePath("params")))
    {
        if (e.path().extension() != ".yaml") continue;
        EXPECT_NO_THROW(locus::loadOdometryParams(e.path().string())) << e.path();
        n++;
    }
    EXPECT_GE(n, 1);
}

TEST(OdometryParams, DefaultsAreThePapers)
{
    const auto p = locus::parseOdometryParams("", "empty.yaml");
    EXPECT_EQ(p.preprocess.voxel.n_desired, 3000);
    EXPECT_DOUBLE_EQ(p.preprocess.voxel.initial_leaf, 0.25);
    EXPECT_EQ(p.preprocess.normals.k, 20);
    EXPECT_DOUBLE_EQ(p.scanToScan.registration.maxCorrespondenceDistance, 1.0);
    EXPECT_DOUBLE_EQ(p.scanToScan.registration.transformationEpsilon, 1e-3);
    EXPECT_DOUBLE_EQ(p.scanToMap.registration.transformationEpsilon, 1e-4);  // see defaults()
    EXPECT_DOUBLE_EQ(p.scanToScan.maxSpeed, 10.0);
    EXPECT_DOUBLE_EQ(p.keyframes.translation, 1.0);
    EXPECT_DOUBLE_EQ(p.keyframes.rotation, 0.3);
    EXPECT_DOUBLE_EQ(p.scanToMap.registration.covarianceEpsilon, 1e-3);
}

TEST(OdometryParams, ValuesAreRead)
{
    const auto p = locus::parseOdometryParams(
        "threads: 2\npreprocess: {voxel: {n_desired: 5000}}\nscan_to_map: {residual: gicp}\n"
        "map: {window_half_size: 30, recenter_distance: 10}\n",
        "p.yaml");
    EXPECT_EQ(p.threads, 2);
    EXPECT_EQ(p.preprocess.voxel.n_desired, 5000);
    EXPECT_EQ(p.scanToMap.registration.residual, locus::ResidualType::ClassicGicp);
    EXPECT_DOUBLE_EQ(p.map.windowHalfSize, 30.0);
}

TEST(OdometryParams, OdometryScaleWindowIsReadAndBounded)
{
    EXPECT_FALSE(locus::OdometryParams::defaults().priors.trackingVelocity);
    EXPECT_TRUE(locus::parseOdometryParams("priors: {tracking_velocity: true}\n", "p.yaml")
                    .priors.trackingVelocity);
    EXPECT_EQ(locus::OdometryParams::defaults().priors.odometryScaleWindow, 0.0);
    const auto p = locus::parseOdometryParams("priors: {odometry_scale_window: 20.5}\n", "p.yaml");
    EXPECT_DOUBLE_EQ(p.priors.odometryScaleWindow, 20.5);
    try
    {
        locus::parseOdometryParams("priors: {odometry_scale_window: -1}\n", "p.yaml");
        FAIL() << "a negative window was accepted";
    }
    catch (const locus::Error& e)
    {
        EXPECT_NE(std::string(e.what()).find("odometry_scale_window"), std::string::npos)
            << e.what();
    }
}

TEST(OdometryParams, StopOnCycleIsReadPerStage)
{
    EXPECT_FALSE(locus::OdometryParams::defaults().scanToMap.registration.stopOnCycle);
    const auto p = locus::parseOdometryParams("scan_to_map: {stop_on_cycle: true}\n", "p.yaml");
    EXPECT_TRUE(p.scanToMap.registration.stopOnCycle);
    EXPECT_FALSE(p.scanToScan.registration.stopOnCycle);
    const std::string e = errorOf("scan_to_scan: {stop_on_cycle: 3}\n");
    EXPECT_NE(e.find("p.yaml"), std::string::npos) << e;
    EXPECT_NE(e.find("scan_to_scan.stop_on_cycle"), std::string::npos) << e;
}

TEST(OdometryParams, NormalDistanceOnlyIsReadPerStageForNormalGicp)
{
    EXPECT_FALSE(locus::OdometryParams::defaults().scanToMap.registration.normalDistanceOnly);
    const auto p =
        locus::parseOdometryParams("scan_to_map: {normal_distance_only: true}\n", "p.yaml");
    EXPECT_TRUE(p.scanToMap.registration.normalDistanceOnly);
    EXPECT_FALSE(p.scanToScan.registration.normalDistanceOnly);
    // Only the normal-GICP residual has an in-plane part to drop.
    const std::string e =
        errorOf("scan_to_scan: {residual: point_to_plane, normal_distance_only: true}\n");
    EXPECT_NE(e.find("p.yaml"), std::string::npos) << e;
    EXPECT_NE(e.find("scan_to_scan.normal_distance_only"), std::string::npos) << e;
    EXPECT_NE(e.find("normal_gicp"), std::string::npos) << e;
}

TEST(OdometryParams, RefineNormalsTakesTheNormalsNeighbourCount)
{
    EXPECT_EQ(locus::OdometryParams::defaults().map.refineNormalsK, 0);
    const auto p = locus::parseOdometryParams(
        "preprocess: {normals: {k: 15}}\nmap: {refine_normals: true}\n", "p.yaml");
    EXPECT_EQ(p.map.refineNormalsK, 15);
    EXPECT_EQ(
        locus::parseOdometryParams("map: {refine_normals: false}\n", "p.yaml").map.refineNormalsK,
        0);
    const std::string e = errorOf("map: {type: ikd_tree, refine_normals: true}\n");
    EXPECT_NE(e.find("p.yaml"), std::string::npos) << e;
    EXPECT_NE(e.find("map.refine_normals"), std::string::npos) << e;
    EXPECT_NE(e.find("double_buffered"), std::string::npos) << e;
}

TEST(OdometryParams, RefineBudgetIsReadAndChecked)
{
    EXPECT_EQ(locus::OdometryParams::defaults().map.refineBudget, 0.0);
    EXPECT_EQ(
        locus::parseOdometryParams("map: {refine_normals: true, refine_budget: 1.5}\n", "p.yaml")
            .map.refineBudget,
        1.5);
    const std::string e = errorOf("map: {refine_budget: -1}\n");
    EXPECT_NE(e.find("p.yaml"), std::string::npos) << e;
    EXPECT_NE(e.find("map.refine_budget"), std::string::npos) << e;
}

TEST(OdometryParams, RecoveryConvergenceKeysAreReadAndChecked)
{
    const auto d = locus::OdometryParams::defaults();
    EXPECT_FALSE(d.recovery.onUnconverged);
    EXPECT_EQ(d.recovery.convergedHypotheses, 1);
    const auto p = locus::parseOdometryParams(
        "recovery: {on_unconverged: true, converged_hypotheses: 2}\n", "p.yaml");
    EXPECT_TRUE(p.recovery.onUnconverged);
    EXPECT_EQ(p.recovery.convergedHypotheses, 2);
    const std::string e = errorOf("recovery: {converged_hypotheses: 0}\n");
    EXPECT_NE(e.find("key 'recovery.converged_hypotheses'"), std::string::npos) << e;
}

TEST(OdometryParams, IkdBackgroundRebuildSizeIsReadAndChecked)
{
    EXPECT_EQ(locus::OdometryParams::defaults().map.ikdBackgroundRebuildSize, 1500);
    const auto p = locus::parseOdometryParams(
        "map: {type: ikd_tree, refine_normals: false, ikd_background_rebuild_size: 0}\n", "p.yaml");
    EXPECT_EQ(p.map.ikdBackgroundRebuildSize, 0);
    const std::string e = errorOf("map: {ikd_background_rebuild_size: -1}\n");
    EXPECT_NE(e.find("key 'map.ikd_background_rebuild_size'"), std::string::npos) << e;
}

TEST(OdometryParams, AdaptiveGateAndRobustScaleKeysAreRead)
{
    const auto p = locus::parseOdometryParams(
        "scan_to_scan: {adaptive_gate: true, adaptive_gate_sigmas: 4, "
        "adaptive_gate_floor_leaves: 1.5}\n"
        "scan_to_map: {robust_loss: geman_mcclure, robust_scale: 2, "
        "robust_scale_from_residuals: true}\n",
        "p.yaml");
    EXPECT_TRUE(p.scanToScan.adaptiveGate);
    EXPECT_FALSE(p.scanToMap.adaptiveGate);
    EXPECT_DOUBLE_EQ(p.scanToScan.gateSigmas, 4.0);
    EXPECT_DOUBLE_EQ(p.scanToScan.gateFloorLeaves, 1.5);
    EXPECT_TRUE(p.scanToMap.registration.robustScaleFromResiduals);
    EXPECT_FALSE(p.scanToScan.registration.robustScaleFromResiduals);
    EXPECT_EQ(p.scanToMap.registration.robustLoss, locus::RobustLoss::GemanMcClure);
    const std::string e = errorOf("scan_to_map: {adaptive_gate_sigmas: 0}\n");
    EXPECT_NE(e.find("key 'scan_to_map.adaptive_gate_sigmas'"), std::string::npos) << e;
}

TEST(OdometryParams, NormalTiltKeysAreReadAndNeedTheTilts)
{
    const auto p = locus::parseOdometryParams(
        "preprocess: {normals: {tilt_variance: true}}\nscan_to_map: {normal_tilt: true}\n",
        "p.yaml");
    EXPECT_TRUE(p.preprocess.normals.tilt_variance);
    EXPECT_TRUE(p.scanToMap.registration.normalTilt);
    EXPECT_FALSE(p.scanToScan.registration.normalTilt);
    const auto d = locus::OdometryParams::defaults();
    EXPECT_FALSE(d.preprocess.normals.tilt_variance);
    EXPECT_FALSE(d.scanToMap.registration.normalTilt);
    const std::string e = errorOf("scan_to_scan: {normal_tilt: true}\n");
    EXPECT_NE(e.find("p.yaml: key 'scan_to_scan.normal_tilt': needs "
                     "preprocess.normals.tilt_variance"),
              std::string::npos)
        << e;
}

TEST(OdometryParams, BadValuesNameTheKeyAndTheRange)
{
    auto e = errorOf("preprocess:\n  voxel:\n    n_desired: 0\n");
    EXPECT_NE(e.find("p.yaml: key 'preprocess.voxel.n_desired'"), std::string::npos) << e;
    EXPECT_NE(e.find("out of range [10, 10000000]"), std::string::npos) << e;
    e = errorOf("scan_to_scan: {max_iterations: twenty}\n");
    EXPECT_NE(e.find("key 'scan_to_scan.max_iterations': expected an integer"), std::string::npos)
        << e;
    e = errorOf("keyframes: {translaton: 1.0}\n");
    EXPECT_NE(e.find("key 'keyframes.translaton': unknown key"), std::string::npos) << e;
    e = errorOf("preprocess: {voxel: {initial_leaf: -0.25}}\n");
    EXPECT_NE(e.find("initial_leaf"), std::string::npos) << e;
    e = errorOf("scan_to_map: {residual: icp}\n");
    EXPECT_NE(e.find("not one of {normal_gicp, gicp, point_to_plane}"), std::string::npos) << e;
    e = errorOf("map: [1, 2]\n");
    EXPECT_NE(e.find("key 'map': expected a map"), std::string::npos) << e;
    e = errorOf("threads: 1\n  bad indent: [\n");
    EXPECT_NE(e.find("malformed YAML"), std::string::npos) << e;
    e = errorOf("preprocess: {min_range: 5, max_range: 2}\n");
    EXPECT_NE(e.find("must be greater than min_range"), std::string::npos) << e;
}

TEST(OdometryParams, MissingFileIsNamed)
{
    try
    {
        locus::loadOdometryParams("/nonexistent/x.yaml");
        FAIL();
    }
    catch (const locus::Error& e)
    {
        EXPECT_NE(std::string(e.what()).find("/nonexistent/x.yaml"), std::string::npos);
    }
}

TEST(OdometryParams, BaseFileGivesEveryKeyTheFileDoesNotSet)
{
    const auto dir = locus::test::scratchDir("params_base");
    std::filesystem::create_directories(dir + "/sub");
    std::ofstream(dir + "/base.yaml") << "threads: 2\nscan_to_map:\n  max_iterations: 7\n"
                                         "  stop_on_cycle: true\npreprocess: {normals: {k: 12}}\n"
                                         "map: {refine_normals: true}\n";
    // Relative to the directory of the file that names it, not to the working directory.
    std::ofstream(dir + "/sub/child.yaml")
        << "base: ../base.yaml\nscan_to_map:\n  max_iterations: 9\npreprocess: {normals: {k: 8}}\n";
    const auto p = locus::loadOdometryParams(dir + "/sub/child.yaml");
    EXPECT_EQ(p.threads, 2);                               // from the base
    EXPECT_TRUE(p.scanToMap.registration.stopOnCycle);     // from the base
    EXPECT_EQ(p.scanToMap.registration.maxIterations, 9);  // the child's
    EXPECT_EQ(p.preprocess.normals.k, 8);                  // the child's
    EXPECT_EQ(p.map.refineNormalsK, 8);  // the base's refine_normals with the child's k
    EXPECT_EQ(p.scanToScan.registration.maxIterations, 20);  // neither: the built-in default
    // A base may have its own base.
    std::ofstream(dir + "/grandchild.yaml") << "base: sub/child.yaml\nthreads: 3\n";
    const auto g = locus::loadOdometryParams(dir + "/grandchild.yaml");
    EXPECT_EQ(g.threads, 3);
    EXPECT_EQ(g.scanToMap.registration.maxIterations, 9);
}

TEST(OdometryParams, BaseFileErrorsNameTheFileThatNamesIt)
{
    const auto dir = locus::test::scratchDir("params_base_errors");
    const auto errorLoading = [](const std::string& path) -> std::string
    {
        try
        {
            locus::loadOdometryParams(path);
        }
        catch (const locus::Error& e)
        {
            return e.what();
        }
        return "";
    };
    std::ofstream(dir + "/a.yaml") << "base: b.yaml\n";
    std::ofstream(dir + "/b.yaml") << "base: a.yaml\n";
    EXPECT_NE(errorLoading(dir + "/a.yaml").find("cycle of base files"), std::string::npos);
    std::ofstream(dir + "/missing.yaml") << "base: nothere.yaml\n";
    const std::string missing = errorLoading(dir + "/missing.yaml");
    EXPECT_NE(missing.find("missing.yaml: key 'base'"), std::string::npos) << missing;
    EXPECT_NE(missing.find("nothere.yaml"), std::string::npos) << missing;
    std::ofstream(dir + "/device.yaml") << "base: /dev/zero\n";  // would never end if read
    EXPECT_NE(errorLoading(dir + "/device.yaml").find("not a regular file"), std::string::npos);
    std::ofstream(dir + "/typo.yaml") << "base: b2.yaml\n";
    std::ofstream(dir + "/b2.yaml") << "scan_to_map: {max_iteration: 3}\n";
    EXPECT_NE(errorLoading(dir + "/typo.yaml").find("b2.yaml: key 'scan_to_map.max_iteration'"),
              std::string::npos);
    // Text has no directory to resolve a base in, and parsing never opens files.
    EXPECT_NE(errorOf("base: /etc/passwd\n").find("key 'base'"), std::string::npos);
}

TEST(OdometryParams, NormalsK2dIsReadAndGoesToTheMapRefinement)
{
    const auto p = locus::parseOdometryParams(
        "preprocess: {normals: {k: 12, k_2d: 5}}\nmap: {refine_normals: true}\n", "p.yaml");
    EXPECT_EQ(p.preprocess.normals.k, 12);
    EXPECT_EQ(p.preprocess.normals_k_2d, 5);
    EXPECT_EQ(p.map.refineNormalsK, 12);
    EXPECT_EQ(p.map.refineNormalsK2d, 5);
    const auto off = locus::parseOdometryParams("map: {refine_normals: false}\n", "p.yaml");
    EXPECT_EQ(off.map.refineNormalsK2d, 0);
    EXPECT_NE(errorOf("preprocess: {normals: {k_2d: 2}}\n").find("preprocess.normals.k_2d"),
              std::string::npos);
}

TEST(OdometryParams, Radish2dIsTheDefaultsWithTheLogsOwnSettings)
{
    // params/radish_2d.yaml changes only what the Radish logs get wrong (their aperture): every
    // estimator setting is params/default.yaml's (until session 18 the others were the built-in
    // ones, and none of default.yaml's estimator changes reached the 2D runs).
    const auto d = locus::loadOdometryParams(locus::test::sourcePath("params/default.yaml"));
    const auto r = locus::loadOdometryParams(locus::test::sourcePath("params/radish_2d.yaml"));
    EXPECT_DOUBLE_EQ(d.preprocess.laser_2d_aperture_deg, 0.0);
    EXPECT_DOUBLE_EQ(r.preprocess.laser_2d_aperture_deg, 180.0);
    EXPECT_EQ(r.preprocess.normals.k, d.preprocess.normals.k);
    EXPECT_EQ(r.preprocess.normals_k_2d, d.preprocess.normals_k_2d);
    EXPECT_EQ(r.map.refineNormalsK, d.map.refineNormalsK);
    EXPECT_EQ(r.map.refineNormalsK2d, d.map.refineNormalsK2d);
    EXPECT_EQ(r.priors.trackingVelocity, d.priors.trackingVelocity);
    EXPECT_EQ(r.scanToMap.registration.normalTilt, d.scanToMap.registration.normalTilt);
    EXPECT_DOUBLE_EQ(r.priors.odometryScaleWindow, d.priors.odometryScaleWindow);
    EXPECT_EQ(r.map.deterministicLag, d.map.deterministicLag);
}
