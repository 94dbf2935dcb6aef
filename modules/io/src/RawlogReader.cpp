#include <locus/common/Error.h>
#include <locus/io/RawlogReader.h>
#include <mrpt/serialization/CArchive.h>

#include <new>

#include "CheckedObjectRead.h"
#include "GzInputStream.h"

namespace locus
{
namespace
{
/// MRPT exception texts span several lines (call stack); keep the most specific message line.
std::string briefMrptMessage(const char* what)
{
    std::string best, line;
    const std::string s(what ? what : "");
    // MRPT exceptions: the "Message:" line says what went wrong (e.g. the unregistered class).
    const auto msg = s.find("Message:");
    if (msg != std::string::npos)
    {
        std::string m = s.substr(msg + 8, s.find('\n', msg) - msg - 8);
        const auto p0 = m.find_first_not_of(" \t");
        if (p0 != std::string::npos)
        {
            m = m.substr(p0);
            return m.size() > 160 ? m.substr(0, 160) + "..." : m;
        }
    }
    std::size_t b = 0;
    while (b <= s.size())
    {
        std::size_t e = s.find('\n', b);
        if (e == std::string::npos) e = s.size();
        line = s.substr(b, e - b);
        b = e + 1;
        const auto p = line.find_first_not_of(" \t=");
        if (p == std::string::npos) continue;
        line = line.substr(p);
        if (line.rfind("MRPT exception", 0) == 0 || line.rfind("Message:", 0) == 0) continue;
        // Lines of the form "file.cpp:123: [function] message": keep the message part.
        const auto close = line.find("] ");
        if (line.find(".cpp:") != std::string::npos && close != std::string::npos)
            line = line.substr(close + 2);
        if (!line.empty()) best = line;
    }
    if (best.size() > 160) best = best.substr(0, 160) + "...";
    return best.empty() ? std::string("unknown error") : best;
}
}  // namespace

RawlogReader::RawlogReader(const std::string& path)
    : path_(path), in_(std::make_unique<detail::GzInputStream>(path))
{
}

RawlogReader::~RawlogReader() = default;

void RawlogReader::fail(const std::string& problem)
{
    done_ = true;
    frame_.reset();
    failure_ = path_ + ": " + problem + " (reading observation #" + std::to_string(nObs_) +
               ", rawlog entry #" + std::to_string(nEntries_) + ")";
    throw Error(failure_);
}

bool RawlogReader::next(mrpt::obs::CObservation::Ptr& obs)
{
    obs.reset();
    if (!failure_.empty()) throw Error(failure_);
    while (true)
    {
        if (frame_)
        {
            while (frameNext_ < frame_->size())
            {
                auto o = frame_->getObservationByIndex(frameNext_++);
                if (!o) continue;
                obs = std::move(o);
                nObs_++;
                return true;
            }
            frame_.reset();
        }
        if (done_) return false;

        auto arch = mrpt::serialization::archiveFrom(*in_);
        const std::uint64_t before = in_->delivered();
        mrpt::serialization::CSerializable::Ptr object;
        try
        {
            // Not arch.ReadObject(): MRPT 2.5.8 crashes on some corrupted actions (see there).
            object = detail::readObjectChecked(*in_, arch);
        }
        catch (const mrpt::serialization::CExceptionEOF& e)
        {
            // MRPT reports both a clean end of file and a failure inside an object as "EOF":
            // it is clean only when not one byte of a new object could be read.
            if (in_->delivered() == before && in_->error().empty())
            {
                done_ = true;
                return false;
            }
            fail(!in_->error().empty()
                     ? in_->error()
                     : "corrupted or truncated object: " + briefMrptMessage(e.what()));
        }
        catch (const std::bad_alloc&)
        {
            fail("corrupted data (an absurd size was decoded)");
        }
        catch (const std::exception& e)
        {
            if (!in_->error().empty()) fail(in_->error());
            fail(std::string(nEntries_ == 0 ? "not a rawlog or corrupted at its start: "
                                            : "corrupted rawlog: ") +
                 briefMrptMessage(e.what()));
        }
        nEntries_++;
        if (!object) fail("null object stored in the rawlog");
        if (auto o = std::dynamic_pointer_cast<mrpt::obs::CObservation>(object))
        {
            obs = std::move(o);
            nObs_++;
            return true;
        }
        if (auto sf = std::dynamic_pointer_cast<mrpt::obs::CSensoryFrame>(object))
        {
            sfFormat_ = true;
            frame_ = std::move(sf);
            frameNext_ = 0;
            continue;
        }
        if (auto acts = std::dynamic_pointer_cast<mrpt::obs::CActionCollection>(object))
        {
            sfFormat_ = true;
            lastActions_ = std::move(acts);
            continue;
        }
        nEntries_--;
        fail(std::string("not a rawlog entry: object of class ") +
             object->GetRuntimeClass()->className);
    }
}

}  // namespace locus
