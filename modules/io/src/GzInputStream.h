#pragma once
// Internal: an mrpt::io::CStream over zlib's gzFile that, unlike mrpt::io::CFileGZInputStream,
// reports read errors (gzread() < 0 or a gzip stream cut short) instead of passing them to
// CArchive as a huge byte count, and counts the bytes delivered so the rawlog reader can tell a
// clean end of file from a truncated object. Reads plain (uncompressed) files transparently.
#include <mrpt/io/CStream.h>

#include <cstdint>
#include <string>
#include <string_view>

namespace locus::detail
{
class GzInputStream : public mrpt::io::CStream
{
   public:
    /// Opens `path`; throws locus::Error naming the file when it cannot.
    explicit GzInputStream(const std::string& path);
    ~GzInputStream() override;
    GzInputStream(const GzInputStream&) = delete;
    GzInputStream& operator=(const GzInputStream&) = delete;

    size_t Read(void* buffer, size_t count) override;
    size_t Write(const void* buffer, size_t count) override;
    uint64_t Seek(int64_t offset, TSeekOrigin origin = sFromBeginning) override;
    uint64_t getTotalBytesCount() const override { return fileSize_; }
    uint64_t getPosition() const override { return delivered_; }
    std::string getStreamDescription() const override { return "gz stream '" + path_ + "'"; }

    /// Uncompressed bytes delivered so far.
    std::uint64_t delivered() const { return delivered_; }
    /// Non-empty when zlib reported a problem (corrupt data, stream cut short).
    const std::string& error() const { return error_; }

    /// Looks `n` bytes ahead without consuming them (the next Read() still returns them): a view
    /// of at most `n` bytes, shorter only at the end of the data or on a zlib error. Used to
    /// check an MRPT object header before CArchive parses the object (RawlogReader).
    std::string_view peek(std::size_t n);

   private:
    /// gzread() until `count` bytes or the end; sets error_ on a zlib error only.
    size_t readRaw(char* out, size_t count);

    void* f_ = nullptr;  // gzFile
    std::string path_, error_;
    std::uint64_t fileSize_ = 0, delivered_ = 0;
    std::string ahead_;  // bytes peeked and not yet delivered (served first by Read)
};

}  // namespace locus::detail
