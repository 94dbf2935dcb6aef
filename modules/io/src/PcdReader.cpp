// PCD v0.7 reader (the Point Cloud Library file format): header, then DATA ascii or binary.
#include <locus/io/ScanReaders.h>

#include <algorithm>

#include "ReaderDetail.h"

namespace locus
{
namespace
{
using detail::Scalar;
using Tokens = std::vector<std::pair<const char*, const char*>>;

struct PcdField
{
    std::string name;
    int size = 0;
    char type = 0;
    std::uint64_t count = 1;
    Scalar scalar = Scalar::F32;
};

struct PcdHeader
{
    std::vector<PcdField> fields;
    bool haveFields = false, haveSize = false, haveType = false, haveCount = false;
    bool haveWidth = false, haveHeight = false, havePoints = false;
    std::uint64_t width = 0, height = 0, points = 0;
    std::string data;
};

bool toScalar(char type, int size, Scalar& s)
{
    switch (type)
    {
        case 'F':
            if (size == 4)
                s = Scalar::F32;
            else if (size == 8)
                s = Scalar::F64;
            else
                return false;
            return true;
        case 'U':
        case 'I':
        {
            const bool u = type == 'U';
            if (size == 1)
                s = u ? Scalar::U8 : Scalar::I8;
            else if (size == 2)
                s = u ? Scalar::U16 : Scalar::I16;
            else if (size == 4)
                s = u ? Scalar::U32 : Scalar::I32;
            else if (size == 8)
                s = u ? Scalar::U64 : Scalar::I64;
            else
                return false;
            return true;
        }
        default:
            return false;
    }
}

[[noreturn]] void fail(const std::string& path, int line, const std::string& msg)
{
    throw Error(path + ": line " + std::to_string(line) + ": " + msg);
}

/// One header line: its keyword, its values and where it is, for the error messages.
struct HeaderLine
{
    const std::string& path;
    int ln;
    const Tokens& tok;
    std::string key;
    std::size_t nv;  ///< values after the keyword

    std::string value(std::size_t i) const
    {
        return std::string(tok[i + 1].first, tok[i + 1].second);
    }
    [[noreturn]] void fail(const std::string& msg) const { locus::fail(path, ln, msg); }
    /// A per-field line (SIZE, TYPE, COUNT): after FIELDS, one value per field.
    void needFields(const PcdHeader& h) const
    {
        if (!h.haveFields) fail(key + " before FIELDS");
        if (nv != h.fields.size())
            fail(key + " has " + std::to_string(nv) + " values but FIELDS has " +
                 std::to_string(h.fields.size()));
    }
    /// A WIDTH, HEIGHT or POINTS line: one count, once.
    std::uint64_t count(const char* what, bool& seen) const
    {
        if (seen) fail(std::string("duplicate ") + what);
        seen = true;
        std::uint64_t v = 0;
        if (nv != 1 || !detail::parseCount(tok[1].first, tok[1].second, v))
            fail(std::string(what) + " must be one non-negative integer");
        return v;
    }
};

void parseFields(const HeaderLine& l, PcdHeader& h)
{
    if (h.haveFields) l.fail("duplicate FIELDS");
    if (l.nv == 0) l.fail("FIELDS is empty");
    h.haveFields = true;
    h.fields.resize(l.nv);
    for (std::size_t i = 0; i < l.nv; i++) h.fields[i].name = l.value(i);
}

void parseSizes(const HeaderLine& l, PcdHeader& h)
{
    l.needFields(h);
    if (h.haveSize) l.fail("duplicate SIZE");
    h.haveSize = true;
    for (std::size_t i = 0; i < l.nv; i++)
    {
        const std::string v = l.value(i);
        if (v != "1" && v != "2" && v != "4" && v != "8")
            l.fail("SIZE of field '" + h.fields[i].name + "' must be 1, 2, 4 or 8, not '" +
                   detail::token(v.data(), v.data() + v.size()) + "'");
        h.fields[i].size = v[0] - '0';
    }
}

void parseTypes(const HeaderLine& l, PcdHeader& h)
{
    l.needFields(h);
    if (h.haveType) l.fail("duplicate TYPE");
    h.haveType = true;
    for (std::size_t i = 0; i < l.nv; i++)
    {
        const std::string v = l.value(i);
        if (v != "F" && v != "U" && v != "I")
            l.fail("TYPE of field '" + h.fields[i].name + "' must be F, U or I, not '" +
                   detail::token(v.data(), v.data() + v.size()) + "'");
        h.fields[i].type = v[0];
    }
}

void parseCounts(const HeaderLine& l, PcdHeader& h)
{
    l.needFields(h);
    if (h.haveCount) l.fail("duplicate COUNT");
    h.haveCount = true;
    for (std::size_t i = 0; i < l.nv; i++)
    {
        std::uint64_t c = 0;
        if (!detail::parseCount(l.tok[i + 1].first, l.tok[i + 1].second, c) || c == 0 ||
            c > (1u << 20))
            l.fail("COUNT of field '" + h.fields[i].name + "' must be an integer in 1..1048576");
        h.fields[i].count = c;
    }
}

void parseData(const HeaderLine& l, PcdHeader& h)
{
    if (!h.haveFields) l.fail("DATA before FIELDS");
    if (!h.haveSize) l.fail("DATA before SIZE (SIZE line missing)");
    if (!h.haveType) l.fail("DATA before TYPE (TYPE line missing)");
    if (l.nv != 1) l.fail("DATA must be ascii, binary or binary_compressed");
    h.data = l.value(0);
    if (h.data == "binary_compressed")
        l.fail("DATA binary_compressed is not supported (re-save as binary or ascii)");
    if (h.data != "ascii" && h.data != "binary")
        l.fail("DATA must be ascii or binary, not '" +
               detail::token(l.tok[1].first, l.tok[1].second) + "'");
}

/// Checks done once the DATA line is reached: field encodings, and the point count from POINTS
/// or WIDTH x HEIGHT.
void checkHeader(const std::string& path, PcdHeader& h)
{
    for (auto& f : h.fields)
        if (!toScalar(f.type, f.size, f.scalar))
            throw Error(path + ": field '" + f.name + "' has TYPE " + f.type + " with SIZE " +
                        std::to_string(f.size) + " (F needs 4 or 8)");
    if (!h.havePoints && !(h.haveWidth && h.haveHeight))
        throw Error(path + ": PCD header has neither POINTS nor WIDTH and HEIGHT");
    if (h.haveWidth && h.haveHeight && h.width > 0 && h.height > 0)
    {
        if (h.width > (std::uint64_t(1) << 31) || h.height > (std::uint64_t(1) << 31))
            throw Error(path + ": WIDTH/HEIGHT too large");
        const std::uint64_t wh = h.width * h.height;
        if (h.havePoints && wh != h.points)
            throw Error(path + ": POINTS " + std::to_string(h.points) +
                        " disagrees with WIDTH x HEIGHT = " + std::to_string(wh));
        if (!h.havePoints) h.points = wh;
    }
    else if (!h.havePoints)
        h.points = 0;  // WIDTH or HEIGHT 0 and no POINTS: an empty cloud
}

/// Parses the header; leaves `cur` at the first byte after the DATA line.
PcdHeader parseHeader(const std::string& path, detail::LineCursor& cur)
{
    PcdHeader h;
    Tokens tok;
    const char *b, *e;
    while (true)
    {
        if (!cur.next(b, e))
            throw Error(path + ": PCD header ends without a DATA line (empty or not a PCD file)");
        const int ln = cur.lineNo();
        const std::size_t nt = detail::tokenize(b, e, tok);
        if (nt == 0 || *tok[0].first == '#') continue;
        const HeaderLine l{path, ln, tok, std::string(tok[0].first, tok[0].second), nt - 1};
        if (l.key == "VERSION")
        {
            if (l.nv != 1) l.fail("VERSION must have one value");
        }
        else if (l.key == "FIELDS")
            parseFields(l, h);
        else if (l.key == "SIZE")
            parseSizes(l, h);
        else if (l.key == "TYPE")
            parseTypes(l, h);
        else if (l.key == "COUNT")
            parseCounts(l, h);
        else if (l.key == "WIDTH")
            h.width = l.count("WIDTH", h.haveWidth);
        else if (l.key == "HEIGHT")
            h.height = l.count("HEIGHT", h.haveHeight);
        else if (l.key == "POINTS")
            h.points = l.count("POINTS", h.havePoints);
        else if (l.key == "VIEWPOINT")
        {
            if (l.nv != 7) l.fail("VIEWPOINT must have 7 values");
        }
        else if (l.key == "DATA")
        {
            parseData(l, h);
            break;
        }
        else
            l.fail("unexpected header line '" + detail::token(b, e) + "' (not PCD v0.7)");
    }
    checkHeader(path, h);
    return h;
}

/// Where the kept channels sit in a record: byte offsets (binary) and token columns (ascii);
/// `recordSize` and `columns` get the record's bytes and tokens.
detail::RecordLayout fieldLayout(const std::string& path, const PcdHeader& h,
                                 std::size_t& recordSize, std::size_t& columns)
{
    detail::RecordLayout L;
    std::size_t offset = 0, column = 0;
    for (const auto& f : h.fields)
    {
        detail::ChannelSlot s;
        s.present = true;
        s.offset = offset;
        s.column = column;
        s.type = f.scalar;
        detail::ChannelSlot* target = nullptr;
        if (f.name == "x")
            target = &L.x;
        else if (f.name == "y")
            target = &L.y;
        else if (f.name == "z")
            target = &L.z;
        else if (f.name == "intensity")
            target = &L.intensity;
        else if (f.name == "t" || f.name == "time" || f.name == "offset_ns")
        {
            target = &L.time;
            s.scale = f.name == "offset_ns" ? 1e-9 : 1.0;
        }
        if (target && !target->present) *target = s;
        offset += static_cast<std::size_t>(f.size) * f.count;
        column += f.count;
    }
    if (!L.x.present || !L.y.present || !L.z.present)
        throw Error(path + ": PCD has no x, y and z fields");
    recordSize = offset;
    columns = column;
    return L;
}

void reserveChannels(PointCloud& out, const detail::RecordLayout& L, std::size_t n)
{
    out.reserve(n);
    if (L.intensity.present) out.intensity.reserve(n);
    if (L.time.present) out.time.reserve(n);
}

void readBinaryPoints(const std::string& path, const PcdHeader& h, const detail::RecordLayout& L,
                      std::size_t recordSize, const char* data, const char* end, PointCloud& out,
                      ReadStats& st)
{
    const std::size_t avail = static_cast<std::size_t>(end - data);
    if (h.points > avail / recordSize)
        throw Error(path + ": binary data has " + std::to_string(avail) + " bytes, POINTS " +
                    std::to_string(h.points) + " x " + std::to_string(recordSize) +
                    " bytes needs " + std::to_string(h.points * recordSize) + " (truncated file?)");
    const std::size_t n = h.points;
    reserveChannels(out, L, n);
    detail::decodeBinaryRecords(data, n, recordSize, L, out, st);
}

/// One point per line, `columns` tokens; `fileSize` bounds the reservation.
void readAsciiPoints(const std::string& path, const PcdHeader& h, const detail::RecordLayout& L,
                     std::size_t columns, std::size_t fileSize, detail::LineCursor& cur,
                     PointCloud& out, ReadStats& st)
{
    // At least 2 bytes per ascii value: do not trust POINTS for the reservation.
    reserveChannels(out, L, std::min<std::uint64_t>(h.points, fileSize / (2 * columns) + 1));
    Tokens tok;
    const char *b, *e;
    auto value = [&](const detail::ChannelSlot& s, double& v)
    {
        if (!s.present) return;
        const auto& t = tok[s.column];
        if (!detail::parseDouble(t.first, t.second, v))
            fail(path, cur.lineNo(), "bad number '" + detail::token(t.first, t.second) + "'");
    };
    for (std::uint64_t i = 0; i < h.points; i++)
    {
        if (!cur.nextNonBlank(b, e))
            throw Error(path + ": ascii data has only " + std::to_string(i) + " of POINTS " +
                        std::to_string(h.points) + " points (truncated file?)");
        const std::size_t nt = detail::tokenize(b, e, tok);
        if (nt != columns)
            fail(path, cur.lineNo(),
                 "expected " + std::to_string(columns) + " values, found " + std::to_string(nt));
        double vx = 0, vy = 0, vz = 0, vi = 0, vt = 0;
        value(L.x, vx);
        value(L.y, vy);
        value(L.z, vz);
        value(L.intensity, vi);
        value(L.time, vt);
        detail::appendRecord(out, L, vx, vy, vz, vi, vt, st);
    }
}

}  // namespace

void readPcd(const std::string& path, PointCloud& out, ReadStats* stats)
{
    thread_local std::vector<char> buf;
    const std::size_t size = detail::readWholeFile(path, buf);
    const char* const begin = buf.data();
    const char* const end = begin + size;
    detail::LineCursor cur(begin, end, 1);
    const PcdHeader h = parseHeader(path, cur);
    std::size_t recordSize = 0, columns = 0;
    const detail::RecordLayout L = fieldLayout(path, h, recordSize, columns);

    ReadStats st;
    st.pointsInFile = h.points;
    out.clear();
    if (h.data == "binary")
        readBinaryPoints(path, h, L, recordSize, cur.position(), end, out, st);
    else
        readAsciiPoints(path, h, L, columns, size, cur, out, st);
    if (stats) *stats = st;
}

PointCloud readPcd(const std::string& path, ReadStats* stats)
{
    PointCloud c;
    readPcd(path, c, stats);
    return c;
}

}  // namespace locus
