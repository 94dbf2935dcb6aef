#include <locus/common/Error.h>
#include <locus/common/PointCloud.h>

#include <string>

namespace locus
{
void PointCloud::clear()
{
    for (auto* v : {&x, &y, &z, &nx, &ny, &nz, &tilt, &support, &intensity, &time}) v->clear();
}

void PointCloud::reserve(std::size_t n)
{
    for (auto* v : {&x, &y, &z}) v->reserve(n);
}

void PointCloud::resize(std::size_t n)
{
    const bool withN = hasNormals(), withV = hasTilt(), withS = hasSupport(),
               withI = hasIntensity(), withT = hasTime();
    for (auto* v : {&x, &y, &z}) v->resize(n);
    if (withN)
        for (auto* v : {&nx, &ny, &nz}) v->resize(n);
    if (withV) tilt.resize(n);
    if (withS) support.resize(n);
    if (withI) intensity.resize(n);
    if (withT) time.resize(n);
}

void PointCloud::checkConsistent() const
{
    const std::size_t n = x.size();
    auto check = [n](const std::vector<float>& v, const char* name, bool optional)
    {
        if ((optional && v.empty()) || v.size() == n) return;
        throw Error(std::string("PointCloud: channel '") + name + "' has " +
                    std::to_string(v.size()) + " elements, expected " + std::to_string(n));
    };
    check(y, "y", false);
    check(z, "z", false);
    check(nx, "nx", true);
    check(ny, "ny", true);
    check(nz, "nz", true);
    check(tilt, "tilt", true);
    if (!tilt.empty() && nx.empty())
        throw Error("PointCloud: channel 'tilt' is filled but the cloud has no normals");
    check(support, "support", true);
    if (!support.empty() && nx.empty())
        throw Error("PointCloud: channel 'support' is filled but the cloud has no normals");
    check(intensity, "intensity", true);
    check(time, "time", true);
}

void transformCloud(const PointCloud& in, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                    PointCloud& out)
{
    const Eigen::Matrix3f Rf = R.cast<float>();
    const Eigen::Vector3f tf = t.cast<float>();
    const std::size_t n = in.size();
    if (&in != &out)
    {
        out.tilt = in.tilt;        // an angle's variance: unchanged by a rigid motion
        out.support = in.support;  // a length: unchanged too
        out.intensity = in.intensity;
        out.time = in.time;
    }
    out.x.resize(n);
    out.y.resize(n);
    out.z.resize(n);
    for (std::size_t i = 0; i < n; i++)
    {
        const Eigen::Vector3f p = Rf * in.point(i) + tf;
        out.x[i] = p.x();
        out.y[i] = p.y();
        out.z[i] = p.z();
    }
    if (in.hasNormals())
    {
        out.nx.resize(n);
        out.ny.resize(n);
        out.nz.resize(n);
        for (std::size_t i = 0; i < n; i++)
        {
            const Eigen::Vector3f nn = Rf * in.normal(i);
            out.nx[i] = nn.x();
            out.ny[i] = nn.y();
            out.nz[i] = nn.z();
        }
    }
    else
    {
        out.nx.clear();
        out.ny.clear();
        out.nz.clear();
    }
}

}  // namespace locus
