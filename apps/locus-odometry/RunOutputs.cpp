#include "RunOutputs.h"

#include <locus/common/Error.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace locus
{
void writePlyWithNormals(const std::string& path, const PointCloud& c)
{
    const std::string tmp = path + ".tmp";
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw Error(path + ": cannot open for writing: " + std::strerror(errno));
    const bool withN = c.hasNormals();
    std::fprintf(f, "ply\nformat binary_little_endian 1.0\ncomment locus-odometry local map\n");
    std::fprintf(f, "element vertex %zu\nproperty float x\nproperty float y\nproperty float z\n",
                 c.size());
    if (withN) std::fprintf(f, "property float nx\nproperty float ny\nproperty float nz\n");
    std::fprintf(f, "end_header\n");
    bool ok = true;
    for (std::size_t i = 0; i < c.size() && ok; i++)
    {
        float v[6] = {c.x[i], c.y[i], c.z[i], 0, 0, 0};
        if (withN)
        {
            v[3] = c.nx[i];
            v[4] = c.ny[i];
            v[5] = c.nz[i];
        }
        ok = std::fwrite(v, sizeof(float), withN ? 6 : 3, f) == (withN ? 6u : 3u);
    }
    ok = (std::fclose(f) == 0) && ok;
    if (!ok)
    {
        std::remove(tmp.c_str());
        throw Error(path + ": write failed (disk full?)");
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
        throw Error(path + ": cannot rename temporary file: " + std::strerror(errno));
}

}  // namespace locus
