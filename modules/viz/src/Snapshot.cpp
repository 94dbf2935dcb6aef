#include <locus/common/EnumNames.h>
#include <locus/common/Error.h>
#include <locus/viz/Colormap.h>
#include <locus/viz/Snapshot.h>
#include <mrpt/opengl/CGridPlaneXY.h>
#include <mrpt/opengl/COpenGLScene.h>
#include <mrpt/opengl/CPointCloudColoured.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "OffscreenContext.h"
#include "Overlay.h"

namespace locus
{
namespace
{
/// First line of an exception message (MRPT exceptions carry a multi-line trace).
std::string firstLine(const std::string& s)
{
    const auto p = s.find('\n');
    return p == std::string::npos ? s : s.substr(0, p);
}

/// Quantiles q (each in [0, 1]) of v, computed in place (v is reordered).
std::vector<double> quantiles(std::vector<float>& v, const std::vector<double>& q)
{
    std::vector<double> out;
    for (double qi : q)
    {
        if (v.empty())
        {
            out.push_back(0);
            continue;
        }
        const auto k = static_cast<std::size_t>(std::lround(qi * double(v.size() - 1)));
        std::nth_element(v.begin(), v.begin() + k, v.end());
        out.push_back(v[k]);
    }
    return out;
}

/// Every stride-th value of a channel (at most about `maxSamples` of them).
void sampleChannel(const std::vector<float>& c, std::size_t maxSamples, std::vector<float>& out)
{
    out.clear();
    const std::size_t stride = std::max<std::size_t>(1, c.size() / maxSamples);
    for (std::size_t i = 0; i < c.size(); i += stride)
        if (std::isfinite(c[i])) out.push_back(c[i]);
}

constexpr std::size_t kSamples = 200000;

Eigen::AlignedBox3d sceneBox(const PointCloud& map, const std::vector<TrajectoryLayer>& trajs)
{
    Eigen::AlignedBox3d box;
    if (!map.empty())
    {
        std::vector<float> s;
        Eigen::Vector3d lo, hi;
        const std::vector<float>* ch[3] = {&map.x, &map.y, &map.z};
        for (int k = 0; k < 3; k++)
        {
            sampleChannel(*ch[k], kSamples, s);
            const auto q = quantiles(s, {0.01, 0.99});
            lo[k] = q[0];
            hi[k] = q[1];
        }
        box.extend(lo);
        box.extend(hi);
    }
    for (const auto& t : trajs)
        for (const auto& p : t.poses) box.extend(p.T.translation());
    return box;
}

/// Moves an orthographic camera's target back along the view axis until the whole box is in
/// front of it (the image does not change), then sets clip distances that hold the box.
void fitClipToBox(ViewCamera& c, const Eigen::AlignedBox3d& box)
{
    if (box.isEmpty()) return;
    auto depthRange = [&](double& dmin, double& dmax)
    {
        const Eigen::Vector3d e = c.eye(), f = c.forward();
        dmin = std::numeric_limits<double>::max();
        dmax = -dmin;
        for (int i = 0; i < 8; i++)
        {
            const double d =
                (box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(i)) - e).dot(f);
            dmin = std::min(dmin, d);
            dmax = std::max(dmax, d);
        }
    };
    double dmin, dmax;
    depthRange(dmin, dmax);
    if (c.orthographic)
    {
        if (dmin < 1.0)
        {
            c.target -= c.forward() * (1.0 - dmin);
            depthRange(dmin, dmax);
        }
        c.zNear = std::max(0.01, 0.5 * dmin);
    }
    else
        c.zNear = std::max(0.05, 0.5 * dmin);
    c.zFar = std::max(c.zNear + 1.0, 1.1 * dmax + 10.0);
}

bool isLight(const mrpt::img::TColor& c)
{
    return 0.299 * c.R + 0.587 * c.G + 0.114 * c.B > 127;
}

/// Throws for options outside their ranges and a map that cannot be drawn as asked (the field
/// of view is checked with the camera).
void checkSnapshotInput(const PointCloud& map, const SnapshotOptions& opt)
{
    if (opt.width < 16 || opt.height < 16 || opt.width > 8192 || opt.height > 8192)
        throw Error("snapshot size: " + std::to_string(opt.width) + "x" +
                    std::to_string(opt.height) + " is outside 16x16 .. 8192x8192");
    if (!(opt.pointSize > 0) || opt.pointSize > 64)
        throw Error("snapshot point size: must be in (0, 64] pixels");
    if (opt.trajectoryWidth < 1 || opt.trajectoryWidth > 64)
        throw Error("snapshot trajectory width: must be in [1, 64] pixels");
    map.checkConsistent();
    if (opt.coloring == PointColoring::Intensity && !map.empty() && !map.hasIntensity())
        throw Error("color intensity: the map has no intensity channel (use height)");
}

/// The camera framing `box` (the percentile box of the scene) as the options ask, with clip
/// distances that hold every finite point of the map.
ViewCamera snapshotCamera(const PointCloud& map, const Eigen::AlignedBox3d& box,
                          const SnapshotOptions& opt)
{
    ViewCamera base;
    base.azimuthDeg = opt.azimuthDeg;
    base.elevationDeg = opt.elevationDeg;
    base.fovDeg = opt.fovDeg;
    if (!(opt.fovDeg > 1 && opt.fovDeg < 170))
        throw Error("snapshot field of view: must be in (1, 170) degrees");
    ViewCamera cam = fitCamera(opt.view, box, opt.width, opt.height, opt.marginFraction, base);
    if (opt.target)
    {
        if (cam.orthographic)
        {
            // Only the in-image components move the view; the depth component stays fitted.
            const Eigen::Vector3d f = cam.forward();
            const Eigen::Vector3d d = *opt.target - cam.target;
            cam.target += d - f * d.dot(f);
        }
        else
            cam.target = *opt.target;
    }
    if (opt.metresPerPixel > 0 && cam.orthographic) cam.setMetresPerPixel(opt.metresPerPixel);
    if (opt.distance > 0 && !cam.orthographic) cam.distance = opt.distance;
    Eigen::AlignedBox3d clipBox = box;
    // Clip distances hold every (finite) point, not only the percentile box.
    for (std::size_t i = 0; i < map.size(); i++)
    {
        const Eigen::Vector3d p = map.pointd(i);
        if (p.allFinite()) clipBox.extend(p);
    }
    fitClipToBox(cam, clipBox);
    return cam;
}

/// The colour range: the options' bounds, a missing one from the channel's 2nd/98th percentile.
void colourRange(const std::vector<float>& channel, const SnapshotOptions& opt,
                 std::vector<float>& scratch, double& cmin, double& cmax)
{
    cmin = opt.colorMin;
    cmax = opt.colorMax;
    if (!std::isfinite(cmin) || !std::isfinite(cmax))
    {
        sampleChannel(channel, kSamples, scratch);
        const auto q = quantiles(scratch, {0.02, 0.98});
        if (!std::isfinite(cmin)) cmin = q[0];
        if (!std::isfinite(cmax)) cmax = q[1];
    }
    if (!(cmax > cmin)) cmax = cmin + 1.0;
}

/// Fills `cloud` with every stride-th map point (at most opt.maxPoints), coloured by `channel`
/// over [cmin, cmax]; returns the number of points.
std::size_t fillColouredCloud(mrpt::opengl::CPointCloudColoured& cloud, const PointCloud& map,
                              const std::vector<float>& channel, double cmin, double cmax,
                              const SnapshotOptions& opt)
{
    std::array<mrpt::img::TColor, 256> lut;
    for (int i = 0; i < 256; i++) lut[i] = colormapMap(i / 255.0);
    const std::size_t stride =
        opt.maxPoints > 0
            ? std::max<std::size_t>(1, (map.size() + opt.maxPoints - 1) / opt.maxPoints)
            : 1;
    const std::size_t n = (map.size() + stride - 1) / stride;
    cloud.resize(n);
    const double scale = 255.0 / (cmax - cmin);
    for (std::size_t k = 0, i = 0; k < n; k++, i += stride)
    {
        const double v = (channel[i] - cmin) * scale;
        const int li =
            std::isfinite(v) ? static_cast<int>(std::lround(std::clamp(v, 0.0, 255.0))) : 0;
        const mrpt::img::TColor& c = lut[li];
        cloud.setPoint_fast(
            k, mrpt::math::TPointXYZfRGBAu8(map.x[i], map.y[i], map.z[i], c.R, c.G, c.B, 255));
    }
    cloud.setPointSize(opt.pointSize);
    cloud.enableVariablePointSize(false);
    return n;
}

mrpt::img::TColor gridColour(const mrpt::img::TColor& background)
{
    return isLight(background) ? mrpt::img::TColor(170, 170, 170) : mrpt::img::TColor(90, 90, 100);
}

/// Perspective views get a ground grid under the box as their metric reference; returns its
/// spacing (0: no grid).
double setUpGroundGrid(mrpt::opengl::CGridPlaneXY& grid, const ViewCamera& cam,
                       const Eigen::AlignedBox3d& box, const mrpt::img::TColor& background)
{
    grid.setVisibility(false);
    if (cam.orthographic || box.isEmpty()) return 0;
    const Eigen::Vector3d s = box.sizes();
    const double step = detail::niceStep(std::max({s.x(), s.y(), 1.0}) / 10.0);
    const double x0 = std::floor(box.min().x() / step) * step;
    const double x1 = std::ceil(box.max().x() / step) * step;
    const double y0 = std::floor(box.min().y() / step) * step;
    const double y1 = std::ceil(box.max().y() / step) * step;
    grid.setPlaneLimits(float(x0), float(x1), float(y0), float(y1));
    grid.setPlaneZcoord(float(box.min().z()));
    grid.setGridFrequency(float(step));
    grid.setColor_u8(gridColour(background));
    grid.setVisibility(true);
    return step;
}

/// Colours and font of the 2-D overlays drawn over the rendered image.
struct OverlayStyle
{
    bool light;
    mrpt::img::TColor text, panel, halo;
    detail::Font font;
    int pad;
};

OverlayStyle overlayStyle(const SnapshotOptions& opt)
{
    OverlayStyle st;
    st.light = isLight(opt.background);
    st.text = st.light ? mrpt::img::TColor(20, 20, 20) : mrpt::img::TColor(235, 235, 235);
    st.panel = st.light ? mrpt::img::TColor(255, 255, 255) : mrpt::img::TColor(0, 0, 0);
    st.halo = st.panel;
    st.font = detail::fontForWidth(opt.width);
    st.pad = st.font.h / 2;
    return st;
}

/// Each trajectory as a haloed polyline with a start disc; returns their legend entries.
std::vector<detail::LegendEntry> drawTrajectories(mrpt::img::CImage& img,
                                                  const std::vector<TrajectoryLayer>& trajs,
                                                  const ViewCamera& cam, const SnapshotOptions& opt,
                                                  const OverlayStyle& st)
{
    std::vector<detail::LegendEntry> legend;
    std::vector<Eigen::Vector2d> px;
    for (std::size_t li = 0; li < trajs.size(); li++)
    {
        const auto& t = trajs[li];
        const mrpt::img::TColor col = t.color ? *t.color : trajectoryColorOnDark(li);
        px.clear();
        for (const auto& p : t.poses)
        {
            Eigen::Vector2d q;
            if (!cam.project(p.T.translation(), q))
                q.setConstant(std::numeric_limits<double>::quiet_NaN());
            px.push_back(q);
        }
        detail::drawPolyline(img, px, st.halo, opt.trajectoryWidth + 2);
        detail::drawPolyline(img, px, col, opt.trajectoryWidth);
        if (!px.empty() && std::isfinite(px.front().x()))
        {
            detail::fillDisc(img, px.front().x(), px.front().y(), opt.trajectoryWidth + 3, st.halo);
            detail::fillDisc(img, px.front().x(), px.front().y(), opt.trajectoryWidth + 2, col);
        }
        legend.push_back({t.label.empty() ? "trajectory " + std::to_string(li + 1) : t.label, col});
    }
    return legend;
}

void drawTitle(mrpt::img::CImage& img, const SnapshotOptions& opt, const OverlayStyle& st)
{
    const int tw = detail::textWidth(opt.title, st.font);
    detail::blendBox(img, (opt.width - tw) / 2 - st.pad, 0, (opt.width + tw) / 2 + st.pad,
                     st.font.h + 2 * st.pad, st.panel, 0.55);
    detail::drawText(img, (opt.width - tw) / 2, st.pad, opt.title, st.text, st.font);
}

/// The colour bar at the top right, from `top` down, with ticks at round values.
void drawColourBar(mrpt::img::CImage& img, const SnapshotOptions& opt, const OverlayStyle& st,
                   int top, double cmin, double cmax)
{
    const detail::Font& font = st.font;
    const int pad = st.pad;
    const int barW = std::max(10, opt.width / 80), barH = opt.height * 2 / 5;
    const int labelW = detail::textWidth("-000.00", font) + font.w;
    const int x1 = opt.width - pad - labelW - pad, x0 = x1 - barW;
    const int y0 = top + font.h + pad, y1 = y0 + barH;
    const std::string caption = opt.coloring == PointColoring::Intensity ? "intensity" : "z [m]";
    const int capW = detail::textWidth(caption, font);
    detail::blendBox(img, std::min(x0, opt.width - pad - capW) - pad, top - pad / 2, opt.width - 1,
                     y1 + font.h / 2 + pad, st.panel, 0.55);
    detail::drawText(img, std::min(x0, opt.width - pad - capW), top, caption, st.text, font);
    for (int y = y0; y <= y1; y++)
    {
        const mrpt::img::TColor c = colormapMap(double(y1 - y) / barH);
        img.line(x0, y, x1, y, c, 1);
    }
    // Ticks at round values inside the range.
    const double step = detail::niceStep((cmax - cmin) / 5);
    for (double v = std::ceil(cmin / step) * step; v <= cmax + 1e-9 * step; v += step)
    {
        const int y = y1 - static_cast<int>(std::lround(barH * (v - cmin) / (cmax - cmin)));
        img.line(x1 + 1, y, x1 + 4, y, st.text, 1);
        detail::drawText(img, x1 + 4 + font.w, y - font.h / 2, detail::formatTick(v, step), st.text,
                         font);
    }
}

/// A round-length scale bar at the bottom left (orthographic views); returns its length (m).
double drawScaleBar(mrpt::img::CImage& img, const ViewCamera& cam, const SnapshotOptions& opt,
                    const OverlayStyle& st)
{
    const detail::Font& font = st.font;
    const int pad = st.pad;
    const double mpp = cam.metresPerPixel();
    const double L = detail::niceStep(0.12 * opt.width * mpp);
    const int len = static_cast<int>(std::lround(L / mpp));
    const int x0 = pad + font.w, y = opt.height - pad - font.h / 2;
    const std::string label = detail::formatTick(L, L) + " m";
    detail::blendBox(img, x0 - pad, y - font.h - 2 * pad,
                     x0 + std::max(len, detail::textWidth(label, font)) + pad, opt.height - 1,
                     st.panel, 0.55);
    img.filledRectangle(x0, y - 2, x0 + len - 1, y + 1, st.text);
    img.filledRectangle(x0, y - 7, x0 + 1, y + 1, st.text);
    img.filledRectangle(x0 + len - 2, y - 7, x0 + len - 1, y + 1, st.text);
    detail::drawText(img, x0, y - font.h - pad, label, st.text, font);
    return L;
}

/// Trajectories, title, legend, colour bar and scale bar over the rendered map; sets
/// info.scaleBarMetres.
void drawOverlays(mrpt::img::CImage& img, const PointCloud& map,
                  const std::vector<TrajectoryLayer>& trajs, const ViewCamera& cam,
                  const SnapshotOptions& opt, SnapshotInfo& info)
{
    const OverlayStyle st = overlayStyle(opt);
    std::vector<detail::LegendEntry> legend = drawTrajectories(img, trajs, cam, opt, st);
    if (!opt.title.empty()) drawTitle(img, opt, st);
    const int top = opt.title.empty() ? st.pad : st.font.h + 3 * st.pad;
    if (opt.legend)
    {
        if (info.gridMetres > 0)
        {
            char buf[64];
            std::snprintf(buf, sizeof(buf), "grid %s m",
                          detail::formatTick(info.gridMetres, info.gridMetres).c_str());
            legend.push_back({buf, gridColour(opt.background)});
        }
        detail::drawLegend(img, st.pad, top, legend, st.font, st.text, st.panel, 0.55, false);
    }
    if (opt.colorBar && !map.empty())
        drawColourBar(img, opt, st, top, info.colorMin, info.colorMax);
    if (opt.scaleBar && cam.orthographic) info.scaleBarMetres = drawScaleBar(img, cam, opt, st);
}
constexpr auto kPointColoringNames = makeEnumNames<PointColoring>(
    "color", {{PointColoring::Height, "height"}, {PointColoring::Intensity, "intensity"}});

}  // namespace

PointColoring parsePointColoring(const std::string& name)
{
    return kPointColoringNames.parse(name);
}

struct SnapshotRenderer::Impl
{
    /// The scene's OpenGL objects belong to the context they were first rendered in (ctxId, of
    /// size w x h): a change of size builds a new scene, and an old scene is destroyed with its
    /// own context current.
    int ctxId = -1, w = 0, h = 0;
    std::unique_ptr<mrpt::opengl::COpenGLScene> scene;
    mrpt::opengl::CPointCloudColoured::Ptr cloud;
    mrpt::opengl::CGridPlaneXY::Ptr grid;
    std::vector<float> scratch;

    void dropScene()
    {
        if (!scene) return;
        if (ctxId >= 0)
        {
            detail::ScopedRenderContext ctx(w, h);
            cloud.reset();
            grid.reset();
            scene.reset();
        }
        scene.reset();
        ctxId = -1;
    }
    void ensureScene(int width, int height)
    {
        if (scene && width == w && height == h) return;
        dropScene();
        scene = std::make_unique<mrpt::opengl::COpenGLScene>();
        cloud = mrpt::opengl::CPointCloudColoured::Create();
        grid = mrpt::opengl::CGridPlaneXY::Create();
        scene->insert(grid);
        scene->insert(cloud);
        w = width;
        h = height;
    }
    /// Renders the scene with `cam` off-screen into an RGB image of the options' size.
    mrpt::img::CImage renderScene(const ViewCamera& cam, const SnapshotOptions& opt)
    {
        mrpt::img::CImage img;
        {
            detail::ScopedRenderContext ctx(opt.width, opt.height);
            ctxId = ctx.id();
            auto vp = scene->getViewport();
            vp->setCustomBackgroundColor(mrpt::img::TColorf(opt.background));
            cam.applyTo(ctx.renderer().getCamera(*scene), *vp);
            try
            {
                ctx.renderer().render_RGB(*scene, img);
            }
            catch (const std::exception& e)
            {
                throw Error("off-screen rendering failed: " + firstLine(e.what()));
            }
        }
        if (static_cast<int>(img.getWidth()) != opt.width ||
            static_cast<int>(img.getHeight()) != opt.height || img.channelCount() != 3)
            throw Error("off-screen rendering returned an image of unexpected size");
        return img;
    }
    ~Impl()
    {
        try
        {
            dropScene();
        }
        catch (const std::exception&)
        {
            // No context to free the objects in: they go with the process.
        }
    }
};

SnapshotRenderer::SnapshotRenderer() : impl_(std::make_unique<Impl>()) {}

SnapshotRenderer::~SnapshotRenderer() = default;

mrpt::img::CImage SnapshotRenderer::render(const PointCloud& map,
                                           const std::vector<TrajectoryLayer>& trajs,
                                           const SnapshotOptions& opt, SnapshotInfo* infoOut)
{
    checkSnapshotInput(map, opt);
    SnapshotInfo info;
    Impl& I = *impl_;
    I.ensureScene(opt.width, opt.height);

    const Eigen::AlignedBox3d box = sceneBox(map, trajs);
    const ViewCamera cam = snapshotCamera(map, box, opt);
    info.camera = cam;
    const bool byIntensity = opt.coloring == PointColoring::Intensity;
    const std::vector<float>& channel = byIntensity ? map.intensity : map.z;
    colourRange(channel, opt, I.scratch, info.colorMin, info.colorMax);
    info.pointsDrawn = fillColouredCloud(*I.cloud, map, channel, info.colorMin, info.colorMax, opt);
    info.gridMetres = setUpGroundGrid(*I.grid, cam, box, opt.background);

    mrpt::img::CImage img = I.renderScene(cam, opt);
    drawOverlays(img, map, trajs, cam, opt, info);
    if (infoOut) *infoOut = info;
    return img;
}

mrpt::img::CImage renderMapSnapshot(const PointCloud& map,
                                    const std::vector<TrajectoryLayer>& trajs,
                                    const SnapshotOptions& opt, SnapshotInfo* info)
{
    SnapshotRenderer r;
    return r.render(map, trajs, opt, info);
}

SnapshotTimeLapse::SnapshotTimeLapse(const std::string& dir, std::size_t every,
                                     const SnapshotOptions& opt)
    : dir_(dir), every_(every), opt_(opt)
{
    if (every == 0) throw Error("snapshot period: must be at least 1 scan");
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec || !std::filesystem::is_directory(dir))
        throw Error(dir + ": cannot create the snapshot directory" +
                    (ec ? ": " + ec.message() : std::string()));
}

std::string SnapshotTimeLapse::write(std::size_t scanIndex, const PointCloud& map,
                                     const Trajectory& estimate, const std::string& label)
{
    char name[64];
    std::snprintf(name, sizeof(name), "snapshot_%06zu.png", scanIndex);
    const std::string path = (std::filesystem::path(dir_) / name).string();
    SnapshotOptions o = opt_;
    if (o.title.empty()) o.title = "scan " + std::to_string(scanIndex);
    saveImage(renderer_.render(map, {{label, estimate, std::nullopt}}, o), path);
    written_.push_back(path);
    return path;
}

}  // namespace locus
