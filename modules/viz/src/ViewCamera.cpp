#include <locus/common/EnumNames.h>
#include <locus/common/Error.h>
#include <locus/viz/ViewCamera.h>
#include <mrpt/opengl/CCamera.h>
#include <mrpt/opengl/COpenGLViewport.h>

#include <algorithm>
#include <cmath>

namespace locus
{
namespace
{
constexpr double kDeg = M_PI / 180.0;

constexpr auto kSnapshotViewNames =
    makeEnumNames<SnapshotView>("view", {{SnapshotView::TopDown, "top"},
                                         {SnapshotView::Side, "side"},
                                         {SnapshotView::Perspective, "perspective"}});

/// The up hint MRPT derives from azimuth/elevation (COpenGLViewport), before re-orthogonalising.
Eigen::Vector3d upHint(double az, double el)
{
    return {-std::cos(az) * std::sin(el), -std::sin(az) * std::sin(el), std::cos(el)};
}
}  // namespace

SnapshotView parseSnapshotView(const std::string& name)
{
    return kSnapshotViewNames.parse(name);
}

const char* toString(SnapshotView v)
{
    return kSnapshotViewNames.name(v);
}

Eigen::Vector3d ViewCamera::eye() const
{
    const double az = azimuthDeg * kDeg, el = elevationDeg * kDeg;
    const double d = std::max(0.01, distance);
    return target + d * Eigen::Vector3d(std::cos(az) * std::cos(el), std::sin(az) * std::cos(el),
                                        std::sin(el));
}

Eigen::Vector3d ViewCamera::forward() const
{
    return (target - eye()).normalized();
}

// Same construction as gluLookAt (MRPT TRenderMatrices::applyLookAt): side = forward x up.
Eigen::Vector3d ViewCamera::right() const
{
    return forward().cross(upHint(azimuthDeg * kDeg, elevationDeg * kDeg)).normalized();
}

Eigen::Vector3d ViewCamera::up() const
{
    return right().cross(forward());
}

double ViewCamera::metresPerPixel() const
{
    return 0.5 * distance / std::min(width, height);
}

void ViewCamera::setMetresPerPixel(double mpp)
{
    distance = 2.0 * mpp * std::min(width, height);
}

bool ViewCamera::project(const Eigen::Vector3d& world, Eigen::Vector2d& px) const
{
    const Eigen::Vector3d r = right(), u = up();
    if (orthographic)
    {
        const double mpp = metresPerPixel();
        const Eigen::Vector3d d = world - target;
        px = {0.5 * width + d.dot(r) / mpp, 0.5 * height - d.dot(u) / mpp};
        return true;
    }
    const Eigen::Vector3d d = world - eye();
    const double zc = d.dot(forward());
    if (zc <= 1e-9) return false;
    const double f = 1.0 / std::tan(0.5 * fovDeg * kDeg);  // gluPerspective focal term
    const double s = 0.5 * height * f / zc;
    px = {0.5 * width + d.dot(r) * s, 0.5 * height - d.dot(u) * s};
    return true;
}

void ViewCamera::applyTo(mrpt::opengl::CCamera& cam, mrpt::opengl::COpenGLViewport& vp) const
{
    cam.setOrthogonal(orthographic);
    cam.setPointingAt(static_cast<float>(target.x()), static_cast<float>(target.y()),
                      static_cast<float>(target.z()));
    cam.setAzimuthDegrees(static_cast<float>(azimuthDeg));
    cam.setElevationDegrees(static_cast<float>(elevationDeg));
    cam.setZoomDistance(static_cast<float>(distance));
    cam.setProjectiveFOVdeg(static_cast<float>(fovDeg));
    vp.setViewportClipDistances(static_cast<float>(zNear), static_cast<float>(zFar));
}

ViewCamera fitCamera(SnapshotView view, const Eigen::AlignedBox3d& boxIn, int width, int height,
                     double marginFraction, const ViewCamera& base)
{
    if (width < 16 || height < 16) throw Error("snapshot size: must be at least 16x16 pixels");
    Eigen::AlignedBox3d box = boxIn;
    if (box.isEmpty())
        box = Eigen::AlignedBox3d(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1));
    // A flat or point-like box still gets a visible extent.
    const Eigen::Vector3d minSize(1, 1, 1);
    const Eigen::Vector3d grow = (minSize - box.sizes()).cwiseMax(0.0) * 0.5;
    box.min() -= grow;
    box.max() += grow;

    ViewCamera c = base;
    c.width = width;
    c.height = height;
    const Eigen::Vector3d size = box.sizes(), centre = box.center();
    const double m = std::clamp(marginFraction, 0.0, 0.45);
    const double usableW = width * (1 - 2 * m), usableH = height * (1 - 2 * m);
    const double depthExtent = size.norm();
    switch (view)
    {
        case SnapshotView::TopDown:
        case SnapshotView::Side:
        {
            const bool top = view == SnapshotView::TopDown;
            c.orthographic = true;
            c.azimuthDeg = -90;
            c.elevationDeg = top ? 90 : 0;
            const double vertical = top ? size.y() : size.z();
            c.setMetresPerPixel(std::max(size.x() / usableW, vertical / usableH));
            // The target sits on the box face nearest the eye, so every point is in front of it.
            c.target = top ? Eigen::Vector3d(centre.x(), centre.y(), box.max().z() + 1)
                           : Eigen::Vector3d(centre.x(), box.min().y() - 1, centre.z());
            c.zNear = 0.5 * c.distance;
            c.zFar = c.distance + depthExtent + 10;
            break;
        }
        case SnapshotView::Perspective:
        {
            c.orthographic = false;
            c.target = centre;
            const double r = 0.5 * depthExtent;
            const double halfV = 0.5 * c.fovDeg * kDeg;
            const double halfH = std::atan(std::tan(halfV) * width / double(height));
            const double halfMin = std::min(halfV, halfH) * (1 - 2 * m);
            c.distance = r / std::sin(halfMin);
            c.zNear = std::max(0.01, 0.5 * (c.distance - r));
            c.zFar = c.distance + 2 * r + 10;
            break;
        }
    }
    return c;
}

}  // namespace locus
