#pragma once
// Off-screen map snapshots (mrpt::opengl::CFBORender: headless through EGL, e.g. Mesa's software
// renderer): a point map coloured by height or intensity, trajectories with a legend, a colour bar
// and a scale bar in metres.
#include <locus/common/PointCloud.h>
#include <locus/common/Trajectory.h>
#include <locus/viz/ImageIO.h>
#include <locus/viz/TrajectoryLayer.h>
#include <locus/viz/ViewCamera.h>
#include <mrpt/img/CImage.h>
#include <mrpt/img/TColor.h>

#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace locus
{
enum class PointColoring
{
    Height,    ///< world z
    Intensity  ///< the cloud's intensity channel (required)
};
/// "height" or "intensity"; throws locus::Error otherwise.
PointColoring parsePointColoring(const std::string& name);

struct SnapshotOptions
{
    int width = 1280, height = 960;  ///< pixels
    SnapshotView view = SnapshotView::TopDown;
    PointColoring coloring = PointColoring::Height;
    float pointSize = 2.0f;        ///< pixels
    int trajectoryWidth = 3;       ///< pixels
    double marginFraction = 0.05;  ///< free border when the camera is fitted automatically
    // Camera. Left at their defaults, the camera frames the bounding box of the map (1st-99th
    // percentile per axis, so stray points do not shrink the map) and of the trajectories.
    std::optional<Eigen::Vector3d> target;  ///< look-at point (top/side: only the in-image axes)
    double metresPerPixel = 0;              ///< top/side views; 0 = fit
    double distance = 0;                    ///< perspective eye-target distance; 0 = fit
    double azimuthDeg = -60, elevationDeg = 35, fovDeg = 45;  ///< perspective view direction
    /// Colour range of the heights/intensities; both NaN = the 2nd-98th percentile of the map.
    double colorMin = std::numeric_limits<double>::quiet_NaN();
    double colorMax = std::numeric_limits<double>::quiet_NaN();
    bool legend = true, colorBar = true, scaleBar = true;
    std::string title;  ///< drawn top centre when not empty
    mrpt::img::TColor background{20, 22, 28};
    /// Points drawn at most (uniform stride over the cloud); 0 = all.
    std::size_t maxPoints = 0;
};

/// What a render did (camera used, for mapping world points to pixels; counts; colour range).
struct SnapshotInfo
{
    ViewCamera camera;
    std::size_t pointsDrawn = 0;
    double colorMin = 0, colorMax = 0;
    double scaleBarMetres = 0;  ///< 0 when no scale bar was drawn
    double gridMetres = 0;      ///< perspective ground grid spacing (0: none)
};

/// Renders snapshots, keeping the off-screen OpenGL context between calls (creating one costs a
/// few hundred ms), e.g. for a time-lapse. Not thread-safe: use one instance per thread.
class SnapshotRenderer
{
   public:
    SnapshotRenderer();
    ~SnapshotRenderer();
    SnapshotRenderer(const SnapshotRenderer&) = delete;
    SnapshotRenderer& operator=(const SnapshotRenderer&) = delete;

    /// Throws locus::Error for bad options (size, intensity colouring of a cloud without
    /// intensity) or when no off-screen OpenGL context can be created.
    mrpt::img::CImage render(const PointCloud& map, const std::vector<TrajectoryLayer>& trajs,
                             const SnapshotOptions& opt, SnapshotInfo* info = nullptr);

   private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// One-shot snapshot (creates and drops an off-screen context).
mrpt::img::CImage renderMapSnapshot(const PointCloud& map,
                                    const std::vector<TrajectoryLayer>& trajs,
                                    const SnapshotOptions& opt, SnapshotInfo* info = nullptr);

/// A time-lapse of snapshots during a run: write() every `every` scans renders
/// DIR/snapshot_<scan index, 6 digits>.png.
class SnapshotTimeLapse
{
   public:
    /// Creates `dir`; throws locus::Error if it cannot, or if every == 0.
    SnapshotTimeLapse(const std::string& dir, std::size_t every, const SnapshotOptions& opt = {});
    /// True when `scansSoFar` (1-based count) is a multiple of the period.
    bool due(std::size_t scansSoFar) const { return scansSoFar > 0 && scansSoFar % every_ == 0; }
    /// Renders the map and the trajectory so far; returns the PNG path.
    std::string write(std::size_t scanIndex, const PointCloud& map, const Trajectory& estimate,
                      const std::string& label = "estimate");
    const std::vector<std::string>& written() const { return written_; }

   private:
    std::string dir_;
    std::size_t every_;
    SnapshotOptions opt_;
    SnapshotRenderer renderer_;
    std::vector<std::string> written_;
};

}  // namespace locus
