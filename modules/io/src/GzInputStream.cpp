#include "GzInputStream.h"

#include <locus/common/Error.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace locus::detail
{
GzInputStream::GzInputStream(const std::string& path) : path_(path)
{
    std::error_code ec;
    const auto st = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(st)) throw Error(path + ": file not found");
    if (!std::filesystem::is_regular_file(st)) throw Error(path + ": not a regular file");
    fileSize_ = std::filesystem::file_size(path, ec);
    f_ = gzopen(path.c_str(), "rb");
    if (!f_) throw Error(path + ": cannot open: " + std::strerror(errno));
    gzbuffer(static_cast<gzFile>(f_), 1 << 18);
}

GzInputStream::~GzInputStream()
{
    if (f_) gzclose_r(static_cast<gzFile>(f_));
}

size_t GzInputStream::readRaw(char* out, size_t count)
{
    auto* gz = static_cast<gzFile>(f_);
    size_t done = 0;
    while (done < count && error_.empty())
    {
        const unsigned chunk = static_cast<unsigned>(std::min<size_t>(count - done, 1u << 30));
        const int r = gzread(gz, out + done, chunk);
        if (r > 0) done += static_cast<size_t>(r);
        if (r == static_cast<int>(chunk)) continue;
        // A short read: the end of the data, a gzip stream cut short (Z_BUF_ERROR), or corrupt
        // data. zlib hands out everything decodable first, so this is checked only here.
        int errnum = Z_OK;
        const char* msg = gzerror(gz, &errnum);
        if (r < 0 || (errnum != Z_OK && errnum != Z_STREAM_END))
            error_ = errnum == Z_BUF_ERROR ? std::string("compressed stream is truncated")
                                           : std::string("zlib error: ") + (msg ? msg : "?");
        break;
    }
    return done;
}

std::string_view GzInputStream::peek(std::size_t n)
{
    if (ahead_.size() < n && error_.empty())
    {
        const size_t have = ahead_.size();
        ahead_.resize(n);
        ahead_.resize(have + readRaw(ahead_.data() + have, n - have));
    }
    return std::string_view(ahead_).substr(0, n);
}

size_t GzInputStream::Read(void* buffer, size_t count)
{
    auto* out = static_cast<char*>(buffer);
    // Peeked bytes first (they were read before any error was seen).
    const size_t fromAhead = std::min(count, ahead_.size());
    std::copy_n(ahead_.data(), fromAhead, out);
    ahead_.erase(0, fromAhead);
    size_t done = fromAhead;
    if (done < count && error_.empty()) done += readRaw(out + done, count - done);
    delivered_ += done;
    if (done < count && done > 0)
    {
        // A short read is never useful to CArchive (it would decode the partial bytes as a whole
        // value, e.g. a vector length): report nothing so it throws right here.
        if (error_.empty()) error_ = "file ends inside an object (truncated)";
        return 0;
    }
    return done;
}

size_t GzInputStream::Write(const void*, size_t)
{
    throw Error(path_ + ": write to an input stream");
}

uint64_t GzInputStream::Seek(int64_t, TSeekOrigin)
{
    throw Error(path_ + ": seek is not supported on a rawlog input stream");
}

}  // namespace locus::detail
