#include "ReaderDetail.h"

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <system_error>

namespace locus::detail
{
std::size_t readWholeFile(const std::string& path, std::vector<char>& buf)
{
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(status)) throw Error(path + ": file not found");
    if (!std::filesystem::is_regular_file(status)) throw Error(path + ": not a regular file");
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw Error(path + ": cannot open: " + std::strerror(errno));
    const auto size = std::filesystem::file_size(path, ec);
    if (ec)
    {
        std::fclose(f);
        throw Error(path + ": cannot get the file size: " + ec.message());
    }
    buf.resize(static_cast<std::size_t>(size) + 1);
    const std::size_t got = size ? std::fread(buf.data(), 1, size, f) : 0;
    const bool readError = std::ferror(f) != 0;
    std::fclose(f);
    if (readError || got != size)
        throw Error(path + ": read error (got " + std::to_string(got) + " of " +
                    std::to_string(size) + " bytes)");
    buf[got] = '\0';
    return got;
}

int scalarSize(Scalar s)
{
    switch (s)
    {
        case Scalar::U8:
        case Scalar::I8:
            return 1;
        case Scalar::U16:
        case Scalar::I16:
            return 2;
        case Scalar::F32:
        case Scalar::U32:
        case Scalar::I32:
            return 4;
        case Scalar::F64:
        case Scalar::U64:
        case Scalar::I64:
            return 8;
    }
    return 0;
}

void decodeBinaryRecords(const char* data, std::size_t n, std::size_t recordSize,
                         const RecordLayout& L, PointCloud& out, ReadStats& st)
{
    for (std::size_t i = 0; i < n; i++)
    {
        const char* r = data + i * recordSize;
        const double vx = loadScalar(r + L.x.offset, L.x.type);
        const double vy = loadScalar(r + L.y.offset, L.y.type);
        const double vz = loadScalar(r + L.z.offset, L.z.type);
        const double vi =
            L.intensity.present ? loadScalar(r + L.intensity.offset, L.intensity.type) : 0.0;
        const double vt = L.time.present ? loadScalar(r + L.time.offset, L.time.type) : 0.0;
        appendRecord(out, L, vx, vy, vz, vi, vt, st);
    }
}

bool LineCursor::next(const char*& b, const char*& e)
{
    if (p_ >= end_) return false;
    b = p_;
    const void* nl = std::memchr(p_, '\n', static_cast<std::size_t>(end_ - p_));
    e = nl ? static_cast<const char*>(nl) : end_;
    p_ = nl ? e + 1 : end_;
    if (e > b && e[-1] == '\r') e--;
    lineNo_++;
    return true;
}

bool LineCursor::nextNonBlank(const char*& b, const char*& e)
{
    while (next(b, e))
    {
        for (const char* q = b; q < e; q++)
            if (*q != ' ' && *q != '\t') return true;
    }
    return false;
}

std::size_t tokenize(const char* b, const char* e,
                     std::vector<std::pair<const char*, const char*>>& tok)
{
    tok.clear();
    const char* q = b;
    while (q < e)
    {
        while (q < e && (*q == ' ' || *q == '\t')) q++;
        if (q >= e) break;
        const char* s = q;
        while (q < e && *q != ' ' && *q != '\t') q++;
        tok.emplace_back(s, q);
    }
    return tok.size();
}

bool parseDouble(const char* b, const char* e, double& v)
{
    if (b < e && *b == '+') b++;
    if (b >= e) return false;
    const auto r = std::from_chars(b, e, v);
    if (r.ec == std::errc::result_out_of_range)
    {
        // from_chars leaves v untouched on overflow/underflow: map to +-inf or 0 like strtod.
        const std::string s(b, e);
        v = std::strtod(s.c_str(), nullptr);
        return true;
    }
    return r.ec == std::errc() && r.ptr == e;
}

bool parseCount(const char* b, const char* e, std::uint64_t& v)
{
    if (b >= e) return false;
    const auto r = std::from_chars(b, e, v);
    return r.ec == std::errc() && r.ptr == e && v < (std::uint64_t(1) << 62);
}

std::string token(const char* b, const char* e)
{
    std::string s(b, e);
    if (s.size() > 40) s = s.substr(0, 40) + "...";
    for (char& c : s)
        if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
    return s;
}

}  // namespace locus::detail
