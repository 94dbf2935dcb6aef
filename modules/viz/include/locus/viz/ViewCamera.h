#pragma once
// The camera of a map snapshot, with the same projection as MRPT's OpenGL viewport, so overlays
// (trajectories, scale bar) drawn into the rendered image land on the rendered points.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

namespace mrpt::opengl
{
class CCamera;
class COpenGLViewport;
}  // namespace mrpt::opengl

namespace locus
{
/// Snapshot views: top-down orthographic (x right, y up), side orthographic (looking along +y from
/// the -y side: x right, z up), and 3D perspective.
enum class SnapshotView
{
    TopDown,
    Side,
    Perspective
};
/// "top", "side", "perspective" -> view; throws locus::Error for another name.
SnapshotView parseSnapshotView(const std::string& name);
const char* toString(SnapshotView v);

/// An orbit camera as MRPT defines it (mrpt::opengl::CCamera): it looks at `target` from
/// `distance` metres away, from the direction given by azimuth (from +x towards +y) and elevation
/// (above the xy plane). Orthographic views show 0.5 * distance metres across the shorter image
/// side (MRPT 2.5 TRenderMatrices), perspective views use the vertical field of view `fovDeg`.
struct ViewCamera
{
    int width = 640, height = 480;  ///< image size, pixels
    bool orthographic = true;
    Eigen::Vector3d target = Eigen::Vector3d::Zero();
    double azimuthDeg = -90, elevationDeg = 90;  ///< defaults: top-down, +y up in the image
    double distance = 10;                        ///< eye to target, m
    double fovDeg = 45;                          ///< vertical field of view (perspective)
    double zNear = 0.1, zFar = 1000;             ///< clip distances along the view axis, m

    Eigen::Vector3d eye() const;
    /// Unit vectors of the image axes in the world: right (image +u) and up (image -v), and the
    /// viewing direction (into the image).
    Eigen::Vector3d right() const;
    Eigen::Vector3d up() const;
    Eigen::Vector3d forward() const;

    /// Orthographic views: metres per pixel. Setting it sets `distance`.
    double metresPerPixel() const;
    void setMetresPerPixel(double mpp);

    /// Continuous pixel coordinates (origin at the top-left image corner, pixel (i, j) covers
    /// [i, i+1) x [j, j+1)) of a world point. Returns false for a point behind a perspective
    /// camera (px is then left unchanged).
    bool project(const Eigen::Vector3d& world, Eigen::Vector2d& px) const;

    /// Copies this camera into MRPT's camera and the viewport's clip distances.
    void applyTo(mrpt::opengl::CCamera& cam, mrpt::opengl::COpenGLViewport& viewport) const;
};

/// Automatic camera for a view that frames `box` (world, metres) with `marginFraction` of the
/// image left free on each side. Top-down and side views pick the metres per pixel that fit the
/// box, perspective views the distance at which the box's bounding sphere fits the field of view
/// (azimuthDeg / elevationDeg / fovDeg are kept from `base` for perspective views).
ViewCamera fitCamera(SnapshotView view, const Eigen::AlignedBox3d& box, int width, int height,
                     double marginFraction = 0.05, const ViewCamera& base = ViewCamera());

}  // namespace locus
