// PLY reader (Stanford polygon format), vertex element only: ascii and binary_little_endian.
#include <locus/io/ScanReaders.h>

#include <algorithm>

#include "ReaderDetail.h"

namespace locus
{
namespace
{
using detail::Scalar;
using Tokens = std::vector<std::pair<const char*, const char*>>;

struct PlyProperty
{
    std::string name;
    bool isList = false;
    Scalar type = Scalar::F32;      // value type (element type for lists)
    Scalar countType = Scalar::U8;  // list length type
};

struct PlyElement
{
    std::string name;
    std::uint64_t count = 0;
    std::vector<PlyProperty> props;
};

bool plyScalar(const std::string& s, Scalar& t)
{
    if (s == "char" || s == "int8")
        t = Scalar::I8;
    else if (s == "uchar" || s == "uint8")
        t = Scalar::U8;
    else if (s == "short" || s == "int16")
        t = Scalar::I16;
    else if (s == "ushort" || s == "uint16")
        t = Scalar::U16;
    else if (s == "int" || s == "int32")
        t = Scalar::I32;
    else if (s == "uint" || s == "uint32")
        t = Scalar::U32;
    else if (s == "float" || s == "float32")
        t = Scalar::F32;
    else if (s == "double" || s == "float64")
        t = Scalar::F64;
    else
        return false;
    return true;
}

[[noreturn]] void fail(const std::string& path, int line, const std::string& msg)
{
    throw Error(path + ": line " + std::to_string(line) + ": " + msg);
}

}  // namespace

void readPly(const std::string& path, PointCloud& out, ReadStats* stats)
{
    thread_local std::vector<char> buf;
    const std::size_t size = detail::readWholeFile(path, buf);
    const char* const end = buf.data() + size;
    detail::LineCursor cur(buf.data(), end, 1);
    Tokens tok;
    const char *b, *e;

    if (!cur.next(b, e) || detail::tokenize(b, e, tok) != 1 ||
        std::string(tok[0].first, tok[0].second) != "ply")
        throw Error(path + ": not a PLY file (first line is not 'ply')");

    std::string format;
    std::vector<PlyElement> elements;
    while (true)
    {
        if (!cur.next(b, e)) throw Error(path + ": PLY header has no end_header line");
        const int ln = cur.lineNo();
        const std::size_t nt = detail::tokenize(b, e, tok);
        if (nt == 0) continue;
        const std::string key(tok[0].first, tok[0].second);
        auto word = [&](std::size_t i) { return std::string(tok[i].first, tok[i].second); };
        if (key == "comment" || key == "obj_info") continue;
        if (key == "end_header") break;
        if (key == "format")
        {
            if (nt != 3) fail(path, ln, "format line must be 'format <type> 1.0'");
            format = word(1);
            if (format == "binary_big_endian")
                fail(path, ln, "binary_big_endian PLY is not supported");
            if (format != "ascii" && format != "binary_little_endian")
                fail(path, ln,
                     "unknown PLY format '" + detail::token(tok[1].first, tok[1].second) + "'");
        }
        else if (key == "element")
        {
            PlyElement el;
            if (nt != 3 || !detail::parseCount(tok[2].first, tok[2].second, el.count))
                fail(path, ln, "element line must be 'element <name> <count>'");
            el.name = word(1);
            elements.push_back(el);
        }
        else if (key == "property")
        {
            if (elements.empty()) fail(path, ln, "property before any element");
            PlyProperty p;
            if (nt == 5 && word(1) == "list")
            {
                p.isList = true;
                if (!plyScalar(word(2), p.countType) || !plyScalar(word(3), p.type))
                    fail(path, ln, "unknown list property type");
                if (p.countType == Scalar::F32 || p.countType == Scalar::F64)
                    fail(path, ln, "list length type must be an integer type");
                p.name = word(4);
            }
            else if (nt == 3)
            {
                if (!plyScalar(word(1), p.type))
                    fail(path, ln,
                         "unknown property type '" + detail::token(tok[1].first, tok[1].second) +
                             "'");
                p.name = word(2);
            }
            else
                fail(path, ln, "property line must be 'property <type> <name>'");
            elements.back().props.push_back(p);
        }
        else
            fail(path, ln, "unexpected header line '" + detail::token(b, e) + "'");
    }
    if (format.empty()) throw Error(path + ": PLY header has no format line");

    const auto vit = std::find_if(elements.begin(), elements.end(),
                                  [](const PlyElement& el) { return el.name == "vertex"; });
    if (vit == elements.end()) throw Error(path + ": PLY has no vertex element");
    const PlyElement& vertex = *vit;

    detail::RecordLayout L;
    std::size_t recordSize = 0;
    for (std::size_t i = 0; i < vertex.props.size(); i++)
    {
        const auto& p = vertex.props[i];
        if (p.isList)
            throw Error(path + ": vertex property '" + p.name + "' is a list (not supported)");
        detail::ChannelSlot s;
        s.present = true;
        s.offset = recordSize;
        s.column = i;
        s.type = p.type;
        detail::ChannelSlot* target = nullptr;
        if (p.name == "x")
            target = &L.x;
        else if (p.name == "y")
            target = &L.y;
        else if (p.name == "z")
            target = &L.z;
        else if (p.name == "intensity" || p.name == "scalar_intensity")
            target = &L.intensity;
        if (target && !target->present) *target = s;
        recordSize += static_cast<std::size_t>(detail::scalarSize(p.type));
    }
    if (!L.x.present || !L.y.present || !L.z.present)
        throw Error(path + ": PLY vertex element has no x, y and z properties");

    ReadStats st;
    st.pointsInFile = vertex.count;
    out.clear();
    const bool binary = format == "binary_little_endian";
    const char* data = cur.position();

    // Skip the elements stored before the vertices.
    for (auto it = elements.begin(); it != vit; ++it)
    {
        for (std::uint64_t k = 0; k < it->count; k++)
        {
            if (!binary)
            {
                if (!cur.nextNonBlank(b, e))
                    throw Error(path + ": data ends inside element '" + it->name + "'");
                continue;
            }
            for (const auto& p : it->props)
            {
                std::size_t bytes = static_cast<std::size_t>(detail::scalarSize(p.type));
                if (p.isList)
                {
                    const std::size_t cs =
                        static_cast<std::size_t>(detail::scalarSize(p.countType));
                    if (static_cast<std::size_t>(end - data) < cs)
                        throw Error(path + ": data ends inside element '" + it->name + "'");
                    const double len = detail::loadScalar(data, p.countType);
                    data += cs;
                    if (len < 0)
                        throw Error(path + ": negative list length in element '" + it->name + "'");
                    bytes *= static_cast<std::size_t>(len);
                }
                if (static_cast<std::size_t>(end - data) < bytes)
                    throw Error(path + ": data ends inside element '" + it->name + "'");
                data += bytes;
            }
        }
    }

    if (binary)
    {
        const std::size_t avail = static_cast<std::size_t>(end - data);
        if (recordSize == 0 || vertex.count > avail / recordSize)
            throw Error(path + ": binary data has " + std::to_string(avail) + " bytes for " +
                        std::to_string(vertex.count) + " vertices of " +
                        std::to_string(recordSize) + " bytes (truncated file?)");
        const std::size_t n = vertex.count;
        out.reserve(n);
        if (L.intensity.present) out.intensity.reserve(n);
        detail::decodeBinaryRecords(data, n, recordSize, L, out, st);
    }
    else
    {
        const std::size_t columns = vertex.props.size();
        const std::size_t n = std::min<std::uint64_t>(vertex.count, size / (2 * columns) + 1);
        out.reserve(n);
        if (L.intensity.present) out.intensity.reserve(n);
        auto value = [&](const detail::ChannelSlot& s, double& v)
        {
            if (!s.present) return;
            const auto& t = tok[s.column];
            if (!detail::parseDouble(t.first, t.second, v))
                fail(path, cur.lineNo(), "bad number '" + detail::token(t.first, t.second) + "'");
        };
        for (std::uint64_t i = 0; i < vertex.count; i++)
        {
            if (!cur.nextNonBlank(b, e))
                throw Error(path + ": ascii data has only " + std::to_string(i) + " of " +
                            std::to_string(vertex.count) + " vertices (truncated file?)");
            const std::size_t nt = detail::tokenize(b, e, tok);
            if (nt != columns)
                fail(
                    path, cur.lineNo(),
                    "expected " + std::to_string(columns) + " values, found " + std::to_string(nt));
            double vx = 0, vy = 0, vz = 0, vi = 0;
            value(L.x, vx);
            value(L.y, vy);
            value(L.z, vz);
            value(L.intensity, vi);
            detail::appendRecord(out, L, vx, vy, vz, vi, 0.0, st);
        }
    }
    if (stats) *stats = st;
}

PointCloud readPly(const std::string& path, ReadStats* stats)
{
    PointCloud c;
    readPly(path, c, stats);
    return c;
}

}  // namespace locus
