#include <locus/common/Error.h>
#include <locus/io/RawlogWriter.h>
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/serialization/CArchive.h>

namespace locus
{
RawlogWriter::RawlogWriter(const std::string& path, int compressionLevel)
    : path_(path), out_(std::make_unique<mrpt::io::CFileGZOutputStream>())
{
    if (compressionLevel < 0 || compressionLevel > 9)
        throw Error(path + ": compression level must be 0..9");
    std::string err;
    if (!out_->open(path, compressionLevel, err))
        throw Error(path + ": cannot create the rawlog: " + (err.empty() ? "open failed" : err));
}

RawlogWriter::~RawlogWriter()
{
    try
    {
        close();
    }
    catch (...)
    {
    }
}

void RawlogWriter::write(const mrpt::obs::CObservation& obs)
{
    if (!out_) throw Error(path_ + ": write after close()");
    try
    {
        auto arch = mrpt::serialization::archiveFrom(*out_);
        arch << obs;
    }
    catch (const std::exception&)
    {
        throw Error(path_ + ": write failed at observation #" + std::to_string(count_) +
                    " (disk full?)");
    }
    count_++;
}

void RawlogWriter::write(const mrpt::obs::CObservation::Ptr& obs)
{
    if (!obs) throw Error(path_ + ": null observation at #" + std::to_string(count_));
    write(*obs);
}

void RawlogWriter::close()
{
    if (!out_) return;
    out_->close();
    out_.reset();
}

}  // namespace locus
