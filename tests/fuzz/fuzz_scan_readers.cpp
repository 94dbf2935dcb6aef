// libFuzzer target: the KITTI .bin / 3-float .bin, PCD and PLY readers (one target per format,
// selected at compile time by LOCUS_FUZZ_FORMAT). Bad input must give a locus::Error naming the
// file; any other exception, a crash or a sanitizer report is a bug.
#include <locus/common/Error.h>
#include <locus/io/ScanReaders.h>

#include <cmath>
#include <cstring>

#include "fuzz_util.h"

#ifndef LOCUS_FUZZ_FORMAT
#error "define LOCUS_FUZZ_FORMAT as \"bin\", \"pcd\" or \"ply\""
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::string format = LOCUS_FUZZ_FORMAT;
    const std::string path = locus::fuzz::writeInput(data, size, "." + format);
    static locus::PointCloud cloud;  // reused, as in a real scan loop
    const char* formats[2] = {LOCUS_FUZZ_FORMAT, nullptr};
    if (format == "bin") formats[1] = "bin3";
    for (const char* f : formats)
    {
        if (!f) continue;
        try
        {
            locus::ReadStats st;
            locus::readCloud(path, f, cloud, &st);
            // What a reader returns is consistent and finite.
            if (cloud.size() + st.nonFiniteDropped != st.pointsInFile) __builtin_trap();
            if (cloud.y.size() != cloud.size() || cloud.z.size() != cloud.size()) __builtin_trap();
            if (cloud.hasIntensity() && cloud.intensity.size() != cloud.size()) __builtin_trap();
            if (cloud.hasTime() && cloud.time.size() != cloud.size()) __builtin_trap();
            for (std::size_t i = 0; i < cloud.size(); i++)
                if (!std::isfinite(cloud.x[i]) || !std::isfinite(cloud.y[i]) ||
                    !std::isfinite(cloud.z[i]))
                    __builtin_trap();
        }
        catch (const locus::Error& e)
        {
            // One line, naming the file.
            const char* m = e.what();
            if (std::strncmp(m, path.c_str(), path.size()) != 0 || std::strchr(m, '\n'))
                __builtin_trap();
        }
    }
    return 0;
}
