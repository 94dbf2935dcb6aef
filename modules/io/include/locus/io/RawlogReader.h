#pragma once
// Streaming reader of MRPT .rawlog files (plain or gzip-compressed), one observation at a time.
#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CObservation.h>
#include <mrpt/obs/CSensoryFrame.h>

#include <cstddef>
#include <memory>
#include <string>

namespace locus
{
namespace detail
{
class GzInputStream;
}

/// Reads a rawlog entry by entry with constant memory. Both rawlog layouts are handled:
/// observation-only files, and the action / sensory-frame layout, whose sensory frames are
/// flattened into their observations (actions are not returned by next() but the most recent one
/// is available through lastActions(), e.g. for odometry).
/// Errors (missing file, not a rawlog, corrupted or truncated stream) throw locus::Error naming
/// the file and the index of the observation that could not be read; a clean end of file is not
/// an error.
class RawlogReader
{
   public:
    explicit RawlogReader(const std::string& path);
    ~RawlogReader();
    RawlogReader(const RawlogReader&) = delete;
    RawlogReader& operator=(const RawlogReader&) = delete;

    /// The next observation; false at the end of the file (then `obs` is reset).
    bool next(mrpt::obs::CObservation::Ptr& obs);

    /// Observations returned so far (the failing index in error messages).
    std::size_t observationsRead() const { return nObs_; }
    /// Serialized objects (observations, sensory frames, action collections) read so far.
    std::size_t entriesRead() const { return nEntries_; }
    /// True once an action collection or sensory frame was seen.
    bool isSensoryFrameFormat() const { return sfFormat_; }
    /// The last action collection read (nullptr if none yet): with the sensory-frame layout it
    /// precedes the frame of the observation just returned (odometry lives here).
    const mrpt::obs::CActionCollection::Ptr& lastActions() const { return lastActions_; }
    const std::string& path() const { return path_; }

   private:
    [[noreturn]] void fail(const std::string& problem);

    std::string path_;
    std::unique_ptr<detail::GzInputStream> in_;
    mrpt::obs::CSensoryFrame::Ptr frame_;
    std::size_t frameNext_ = 0;
    mrpt::obs::CActionCollection::Ptr lastActions_;
    std::size_t nObs_ = 0, nEntries_ = 0;
    bool sfFormat_ = false, done_ = false;
    std::string failure_;
};

}  // namespace locus
