#pragma once
// Tiny readers for the two real scan formats used by the preprocess tests (the io module is not a
// dependency of locus::preprocess): KITTI .bin (float32 x y z intensity) and binary PCD v0.7 with
// exactly FIELDS x y z intensity, float32.
#include <locus/common/PointCloud.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace locus::test
{
inline void fillXYZI(const std::vector<float>& raw, PointCloud& out)
{
    const std::size_t n = raw.size() / 4;
    out.clear();
    out.x.resize(n);
    out.y.resize(n);
    out.z.resize(n);
    out.intensity.resize(n);
    for (std::size_t i = 0; i < n; i++)
    {
        out.x[i] = raw[4 * i];
        out.y[i] = raw[4 * i + 1];
        out.z[i] = raw[4 * i + 2];
        out.intensity[i] = raw[4 * i + 3];
    }
}

inline PointCloud readKittiBin(const std::string& path)
{
    std::ifstream f(path, std::ios::binary | std::ios::ate);
    if (!f) throw std::runtime_error("cannot open " + path);
    const auto bytes = std::size_t(f.tellg());
    if (bytes % 16 != 0) throw std::runtime_error(path + ": size is not a multiple of 16");
    std::vector<float> raw(bytes / 4);
    f.seekg(0);
    f.read(reinterpret_cast<char*>(raw.data()), std::streamsize(bytes));
    PointCloud c;
    fillXYZI(raw, c);
    return c;
}

inline PointCloud readPcdXYZIBinary(const std::string& path)
{
    std::ifstream f(path, std::ios::binary);
    if (!f) throw std::runtime_error("cannot open " + path);
    std::string line;
    std::size_t points = 0;
    bool fieldsOk = false, sizeOk = false, typeOk = false;
    while (std::getline(f, line))
    {
        if (line.rfind("FIELDS", 0) == 0) fieldsOk = line == "FIELDS x y z intensity";
        if (line.rfind("SIZE", 0) == 0) sizeOk = line == "SIZE 4 4 4 4";
        if (line.rfind("TYPE", 0) == 0) typeOk = line == "TYPE F F F F";
        if (line.rfind("POINTS", 0) == 0) points = std::stoul(line.substr(6));
        if (line.rfind("DATA", 0) == 0)
        {
            if (line != "DATA binary") throw std::runtime_error(path + ": not DATA binary");
            break;
        }
    }
    if (!fieldsOk || !sizeOk || !typeOk || points == 0)
        throw std::runtime_error(path + ": unsupported PCD header");
    std::vector<float> raw(points * 4);
    f.read(reinterpret_cast<char*>(raw.data()), std::streamsize(raw.size() * 4));
    if (std::size_t(f.gcount()) != raw.size() * 4) throw std::runtime_error(path + ": truncated");
    PointCloud c;
    fillXYZI(raw, c);
    return c;
}

}  // namespace locus::test
