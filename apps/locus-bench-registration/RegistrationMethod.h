#pragma once
// One registration method under benchmark: ours (GICP from normals, classic GICP, point-to-plane)
// or a peer library (PCL, Open3D; optional at configure time). A method is built once per scan pair
// (input conversion is not timed) and run() does everything that one registration from scratch
// costs with that method: k-d trees, per-registration covariances or normals, the iterations.
#include <locus/common/PointCloud.h>

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

namespace locus::bench
{
/// The limits every method shares (peers otherwise keep their own defaults).
struct SharedLimits
{
    double maxCorrespondenceDistance = 1.0;  ///< m
    int maxIterations = 30;                  ///< outer iterations (correspondence updates)
    int neighbours = 20;                     ///< k of per-registration covariances / normals
};

/// The same input to every method: voxelized clouds (target with normals, source with normals),
/// initial guess T_target_source.
struct PairInput
{
    const PointCloud* source = nullptr;
    const PointCloud* target = nullptr;
    Eigen::Isometry3d guess = Eigen::Isometry3d::Identity();
};

struct MethodRun
{
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();  ///< T_target_source
    int iterations = -1;                                  ///< -1: the library does not report it
    int converged = -1;  ///< 1 converged, 0 stopped at the limit, -1 not reported
};

class RegistrationMethod
{
   public:
    virtual ~RegistrationMethod() = default;
    /// Family ("ours", "pcl", "open3d") and variant label, e.g. ("ours", "normal_gicp").
    virtual std::string family() const = 0;
    virtual std::string variant() const = 0;
    virtual int threads() const = 0;
    /// One full registration (timed by the caller).
    virtual MethodRun run() = 0;
};

/// Variants of ours.
enum class OursVariant
{
    NormalGicp,             ///< LOCUS 2.0 GICP from normals; normals precomputed (once per scan)
    NormalGicpWithNormals,  ///< the same, with the PCA normals of source and target in the timing
    ClassicGicp,            ///< Segal et al.: k-neighbour covariances of both clouds, per run
    PointToPlane,           ///< point-to-plane on the precomputed normals
};

/// Our registration (locus::Registration). `ourEpsilon` / `solverIterations` <= 0 keep the
/// RegistrationParams defaults.
std::unique_ptr<RegistrationMethod> makeOurs(OursVariant v, const PairInput& in,
                                             const SharedLimits& lim, int threads,
                                             double ourEpsilon, int solverIterations);

#ifdef LOCUS_BENCH_HAVE_PCL
/// pcl::GeneralizedIterativeClosestPoint<PointXYZ, PointXYZ> with its defaults except the shared
/// limits (single-threaded: PCL 1.13 GICP has no thread option). converged = true: transformation
/// and rotation epsilons 1e-12 (an info row: where PCL's cost has its minimum).
std::unique_ptr<RegistrationMethod> makePclGicp(const PairInput& in, const SharedLimits& lim,
                                                bool converged = false);
#endif

#ifdef LOCUS_BENCH_HAVE_OPEN3D
/// open3d::pipelines::registration::RegistrationGeneralizedICP with its defaults except the shared
/// limits. giveNormals = false: points only, Open3D estimates normals (20-NN) itself in every call;
/// true: our normals are passed, so it skips that (its covariance is then the normal-based one,
/// the same model as ours). Threads through OpenMP.
std::unique_ptr<RegistrationMethod> makeOpen3dGicp(const PairInput& in, const SharedLimits& lim,
                                                   int threads, bool giveNormals);
#endif

}  // namespace locus::bench
