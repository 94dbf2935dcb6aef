#pragma once
// Writer of observation-only, gzip-compressed MRPT .rawlog files.
#include <mrpt/obs/CObservation.h>

#include <cstddef>
#include <memory>
#include <string>

namespace mrpt::io
{
class CFileGZOutputStream;
}

namespace locus
{
/// Appends observations one at a time to a gzip-compressed rawlog (mrpt::io::CFileGZOutputStream,
/// observation-only layout, readable by rawlog-edit, RawlogViewer and RawlogReader).
/// close() (or the destructor) flushes and closes the file. Errors throw locus::Error naming the
/// file.
class RawlogWriter
{
   public:
    /// compressionLevel: 0 (none) .. 9 (best); 1 is fastest.
    explicit RawlogWriter(const std::string& path, int compressionLevel = 1);
    ~RawlogWriter();
    RawlogWriter(const RawlogWriter&) = delete;
    RawlogWriter& operator=(const RawlogWriter&) = delete;

    void write(const mrpt::obs::CObservation& obs);
    void write(const mrpt::obs::CObservation::Ptr& obs);
    /// Flushes and closes; further writes throw. Called by the destructor (which cannot report
    /// errors: call close() explicitly to learn about a failed flush).
    void close();

    std::size_t count() const { return count_; }
    const std::string& path() const { return path_; }

   private:
    std::string path_;
    std::unique_ptr<mrpt::io::CFileGZOutputStream> out_;
    std::size_t count_ = 0;
};

}  // namespace locus
