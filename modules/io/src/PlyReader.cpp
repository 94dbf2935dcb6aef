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

/// What the header declares: the data format and the elements in file order.
struct PlyHeader
{
    std::string format;
    std::vector<PlyElement> elements;
};

/// Checks the first line ("ply").
void readMagic(const std::string& path, detail::LineCursor& cur, Tokens& tok)
{
    const char *b, *e;
    if (!cur.next(b, e) || detail::tokenize(b, e, tok) != 1 ||
        std::string(tok[0].first, tok[0].second) != "ply")
        throw Error(path + ": not a PLY file (first line is not 'ply')");
}

/// A "format <type> 1.0" line (nt tokens in tok); returns the type.
std::string parseFormatLine(const std::string& path, int ln, std::size_t nt, const Tokens& tok)
{
    if (nt != 3) fail(path, ln, "format line must be 'format <type> 1.0'");
    const std::string format(tok[1].first, tok[1].second);
    if (format == "binary_big_endian") fail(path, ln, "binary_big_endian PLY is not supported");
    if (format != "ascii" && format != "binary_little_endian")
        fail(path, ln, "unknown PLY format '" + detail::token(tok[1].first, tok[1].second) + "'");
    return format;
}

/// An "element <name> <count>" line.
PlyElement parseElementLine(const std::string& path, int ln, std::size_t nt, const Tokens& tok)
{
    PlyElement el;
    if (nt != 3 || !detail::parseCount(tok[2].first, tok[2].second, el.count))
        fail(path, ln, "element line must be 'element <name> <count>'");
    el.name = std::string(tok[1].first, tok[1].second);
    return el;
}

/// A "property <type> <name>" or "property list <count type> <type> <name>" line.
PlyProperty parsePropertyLine(const std::string& path, int ln, std::size_t nt, const Tokens& tok)
{
    auto word = [&](std::size_t i) { return std::string(tok[i].first, tok[i].second); };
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
                 "unknown property type '" + detail::token(tok[1].first, tok[1].second) + "'");
        p.name = word(2);
    }
    else
        fail(path, ln, "property line must be 'property <type> <name>'");
    return p;
}

/// Parses the header lines up to end_header; leaves `cur` at the first byte of the data.
PlyHeader parseHeader(const std::string& path, detail::LineCursor& cur, Tokens& tok)
{
    PlyHeader h;
    const char *b, *e;
    while (true)
    {
        if (!cur.next(b, e)) throw Error(path + ": PLY header has no end_header line");
        const int ln = cur.lineNo();
        const std::size_t nt = detail::tokenize(b, e, tok);
        if (nt == 0) continue;
        const std::string key(tok[0].first, tok[0].second);
        if (key == "comment" || key == "obj_info") continue;
        if (key == "end_header") break;
        if (key == "format")
            h.format = parseFormatLine(path, ln, nt, tok);
        else if (key == "element")
            h.elements.push_back(parseElementLine(path, ln, nt, tok));
        else if (key == "property")
        {
            if (h.elements.empty()) fail(path, ln, "property before any element");
            h.elements.back().props.push_back(parsePropertyLine(path, ln, nt, tok));
        }
        else
            fail(path, ln, "unexpected header line '" + detail::token(b, e) + "'");
    }
    if (h.format.empty()) throw Error(path + ": PLY header has no format line");
    return h;
}

/// Where x, y, z and intensity sit in a vertex record; `recordSize` gets the record's bytes.
detail::RecordLayout vertexLayout(const std::string& path, const PlyElement& vertex,
                                  std::size_t& recordSize)
{
    detail::RecordLayout L;
    recordSize = 0;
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
    return L;
}

/// Skips the binary records of one element at `data` (lists included); returns the end.
const char* skipBinaryElement(const std::string& path, const PlyElement& el, const char* data,
                              const char* end)
{
    // Every record takes at least the fixed-size properties and the list counts: a count the
    // remaining bytes cannot hold fails at once instead of looping (a header can claim 2^64
    // records; records without properties take no bytes at all).
    std::size_t minRecord = 0;
    for (const auto& p : el.props)
        minRecord += static_cast<std::size_t>(detail::scalarSize(p.isList ? p.countType : p.type));
    if (minRecord == 0) return data;
    if (el.count > static_cast<std::uint64_t>(end - data) / minRecord)
        throw Error(path + ": data ends inside element '" + el.name + "'");
    for (std::uint64_t k = 0; k < el.count; k++)
    {
        for (const auto& p : el.props)
        {
            std::size_t bytes = static_cast<std::size_t>(detail::scalarSize(p.type));
            if (p.isList)
            {
                const std::size_t cs = static_cast<std::size_t>(detail::scalarSize(p.countType));
                if (static_cast<std::size_t>(end - data) < cs)
                    throw Error(path + ": data ends inside element '" + el.name + "'");
                const double len = detail::loadScalar(data, p.countType);
                data += cs;
                if (len < 0)
                    throw Error(path + ": negative list length in element '" + el.name + "'");
                bytes *= static_cast<std::size_t>(len);
            }
            if (static_cast<std::size_t>(end - data) < bytes)
                throw Error(path + ": data ends inside element '" + el.name + "'");
            data += bytes;
        }
    }
    return data;
}

/// Skips the ascii lines (one per record) of one element.
void skipAsciiElement(const std::string& path, const PlyElement& el, detail::LineCursor& cur)
{
    const char *b, *e;
    for (std::uint64_t k = 0; k < el.count; k++)
        if (!cur.nextNonBlank(b, e))
            throw Error(path + ": data ends inside element '" + el.name + "'");
}

void readBinaryVertices(const std::string& path, const PlyElement& vertex,
                        const detail::RecordLayout& L, std::size_t recordSize, const char* data,
                        const char* end, PointCloud& out, ReadStats& st)
{
    const std::size_t avail = static_cast<std::size_t>(end - data);
    if (recordSize == 0 || vertex.count > avail / recordSize)
        throw Error(path + ": binary data has " + std::to_string(avail) + " bytes for " +
                    std::to_string(vertex.count) + " vertices of " + std::to_string(recordSize) +
                    " bytes (truncated file?)");
    const std::size_t n = vertex.count;
    out.reserve(n);
    if (L.intensity.present) out.intensity.reserve(n);
    detail::decodeBinaryRecords(data, n, recordSize, L, out, st);
}

/// One vertex per line, one token per property; `fileSize` bounds the reservation.
void readAsciiVertices(const std::string& path, const PlyElement& vertex,
                       const detail::RecordLayout& L, std::size_t fileSize, detail::LineCursor& cur,
                       Tokens& tok, PointCloud& out, ReadStats& st)
{
    const std::size_t columns = vertex.props.size();
    const std::size_t n = std::min<std::uint64_t>(vertex.count, fileSize / (2 * columns) + 1);
    out.reserve(n);
    if (L.intensity.present) out.intensity.reserve(n);
    auto value = [&](const detail::ChannelSlot& s, double& v)
    {
        if (!s.present) return;
        const auto& t = tok[s.column];
        if (!detail::parseDouble(t.first, t.second, v))
            fail(path, cur.lineNo(), "bad number '" + detail::token(t.first, t.second) + "'");
    };
    const char *b, *e;
    for (std::uint64_t i = 0; i < vertex.count; i++)
    {
        if (!cur.nextNonBlank(b, e))
            throw Error(path + ": ascii data has only " + std::to_string(i) + " of " +
                        std::to_string(vertex.count) + " vertices (truncated file?)");
        const std::size_t nt = detail::tokenize(b, e, tok);
        if (nt != columns)
            fail(path, cur.lineNo(),
                 "expected " + std::to_string(columns) + " values, found " + std::to_string(nt));
        double vx = 0, vy = 0, vz = 0, vi = 0;
        value(L.x, vx);
        value(L.y, vy);
        value(L.z, vz);
        value(L.intensity, vi);
        detail::appendRecord(out, L, vx, vy, vz, vi, 0.0, st);
    }
}

}  // namespace

void readPly(const std::string& path, PointCloud& out, ReadStats* stats)
{
    thread_local std::vector<char> buf;
    const std::size_t size = detail::readWholeFile(path, buf);
    const char* const end = buf.data() + size;
    detail::LineCursor cur(buf.data(), end, 1);
    Tokens tok;
    readMagic(path, cur, tok);
    const PlyHeader h = parseHeader(path, cur, tok);

    const auto vit = std::find_if(h.elements.begin(), h.elements.end(),
                                  [](const PlyElement& el) { return el.name == "vertex"; });
    if (vit == h.elements.end()) throw Error(path + ": PLY has no vertex element");
    const PlyElement& vertex = *vit;
    std::size_t recordSize = 0;
    const detail::RecordLayout L = vertexLayout(path, vertex, recordSize);

    ReadStats st;
    st.pointsInFile = vertex.count;
    out.clear();
    const bool binary = h.format == "binary_little_endian";
    const char* data = cur.position();
    // Skip the elements stored before the vertices.
    for (auto it = h.elements.begin(); it != vit; ++it)
    {
        if (binary)
            data = skipBinaryElement(path, *it, data, end);
        else
            skipAsciiElement(path, *it, cur);
    }
    if (binary)
        readBinaryVertices(path, vertex, L, recordSize, data, end, out, st);
    else
        readAsciiVertices(path, vertex, L, size, cur, tok, out, st);
    if (stats) *stats = st;
}

PointCloud readPly(const std::string& path, ReadStats* stats)
{
    PointCloud c;
    readPly(path, c, stats);
    return c;
}

}  // namespace locus
