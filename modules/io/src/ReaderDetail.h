#pragma once
// Internal helpers shared by the scan readers (not installed).
#include <locus/common/Error.h>
#include <locus/common/PointCloud.h>
#include <locus/io/ScanReaders.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "locus::io scan readers assume a little-endian host"
#endif

namespace locus::detail
{
/// Reads a whole file into `buf` (reused across calls) and appends a NUL byte that is not counted
/// in the returned size, so text parsers can never run past the end.
std::size_t readWholeFile(const std::string& path, std::vector<char>& buf);

/// The scalar encodings used by PCD and PLY.
enum class Scalar : std::uint8_t
{
    F32,
    F64,
    U8,
    U16,
    U32,
    U64,
    I8,
    I16,
    I32,
    I64
};
int scalarSize(Scalar s);

/// Decodes one little-endian scalar at `p` (no alignment needed).
inline double loadScalar(const char* p, Scalar s)
{
    switch (s)
    {
        case Scalar::F32:
        {
            float v;
            std::memcpy(&v, p, 4);
            return v;
        }
        case Scalar::F64:
        {
            double v;
            std::memcpy(&v, p, 8);
            return v;
        }
        case Scalar::U8:
            return static_cast<double>(static_cast<unsigned char>(*p));
        case Scalar::U16:
        {
            std::uint16_t v;
            std::memcpy(&v, p, 2);
            return v;
        }
        case Scalar::U32:
        {
            std::uint32_t v;
            std::memcpy(&v, p, 4);
            return v;
        }
        case Scalar::U64:
        {
            std::uint64_t v;
            std::memcpy(&v, p, 8);
            return static_cast<double>(v);
        }
        case Scalar::I8:
            return static_cast<double>(static_cast<signed char>(*p));
        case Scalar::I16:
        {
            std::int16_t v;
            std::memcpy(&v, p, 2);
            return v;
        }
        case Scalar::I32:
        {
            std::int32_t v;
            std::memcpy(&v, p, 4);
            return v;
        }
        case Scalar::I64:
        {
            std::int64_t v;
            std::memcpy(&v, p, 8);
            return static_cast<double>(v);
        }
    }
    return 0;
}

/// Where one channel (x, y, z, intensity, time) sits in a record: byte offset for binary data,
/// token column for ASCII data; `scale` converts units (1e-9 for nanosecond times).
struct ChannelSlot
{
    bool present = false;
    std::size_t offset = 0;
    std::size_t column = 0;
    Scalar type = Scalar::F32;
    double scale = 1.0;
};

/// Slots of the channels a reader keeps.
struct RecordLayout
{
    ChannelSlot x, y, z, intensity, time;
};

/// Appends one decoded record to `out` unless a kept value is not finite (then counts it).
/// Returns false when the record was dropped.
inline bool appendRecord(PointCloud& out, const RecordLayout& L, double vx, double vy, double vz,
                         double vi, double vt, ReadStats& st)
{
    const float fx = static_cast<float>(vx), fy = static_cast<float>(vy),
                fz = static_cast<float>(vz);
    const float fi = static_cast<float>(vi), ft = static_cast<float>(vt * L.time.scale);
    if (!std::isfinite(fx) || !std::isfinite(fy) || !std::isfinite(fz) ||
        (L.intensity.present && !std::isfinite(fi)) || (L.time.present && !std::isfinite(ft)))
    {
        st.nonFiniteDropped++;
        return false;
    }
    out.x.push_back(fx);
    out.y.push_back(fy);
    out.z.push_back(fz);
    if (L.intensity.present) out.intensity.push_back(fi);
    if (L.time.present) out.time.push_back(ft);
    return true;
}

/// Decodes `n` fixed-size binary records starting at `data` (caller checked the bounds).
void decodeBinaryRecords(const char* data, std::size_t n, std::size_t recordSize,
                         const RecordLayout& L, PointCloud& out, ReadStats& st);

/// A cursor over the lines of a NUL-terminated text buffer.
class LineCursor
{
   public:
    LineCursor(const char* begin, const char* end, int firstLineNo)
        : p_(begin), end_(end), lineNo_(firstLineNo - 1)
    {
    }
    /// Next line [b, e) without the newline and a trailing '\r'; false at the end of the buffer.
    bool next(const char*& b, const char*& e);
    /// Next line that holds anything but blanks.
    bool nextNonBlank(const char*& b, const char*& e);
    int lineNo() const { return lineNo_; }
    const char* position() const { return p_; }

   private:
    const char* p_;
    const char* end_;
    int lineNo_;
};

/// Splits [b, e) into blank-separated tokens (stored in `tok`, reused); returns their number.
std::size_t tokenize(const char* b, const char* e,
                     std::vector<std::pair<const char*, const char*>>& tok);

/// Parses a whole token as a floating-point number (accepts nan/inf and a leading '+').
bool parseDouble(const char* b, const char* e, double& v);
/// Parses a whole token as a non-negative integer that fits in 63 bits.
bool parseCount(const char* b, const char* e, std::uint64_t& v);

/// A token for an error message: at most 40 characters, non-printable ones shown as ?.
std::string token(const char* b, const char* e);

}  // namespace locus::detail
