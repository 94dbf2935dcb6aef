// libFuzzer target: locus::RawlogReader on arbitrary bytes (plain or gzip), then point extraction
// from every observation it returns. Bad input must give a locus::Error naming the file.
#include <locus/common/Error.h>
#include <locus/io/RawlogReader.h>
#include <locus/preprocess/ObservationProcessor.h>

#include <cstring>

#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::string path = locus::fuzz::writeInput(data, size, ".rawlog");
    static locus::PointCloud cloud;
    try
    {
        locus::RawlogReader reader(path);
        mrpt::obs::CObservation::Ptr obs;
        for (int n = 0; n < 64 && reader.next(obs); n++)
        {
            if (!obs) __builtin_trap();
            try
            {
                locus::ObservationProcessor::extractSensorPoints(*obs, cloud);
            }
            catch (const locus::Error&)
            {
                // An observation whose content cannot be turned into points: skipped by the
                // odometry, fine here.
            }
        }
    }
    catch (const locus::Error& e)
    {
        const char* m = e.what();
        if (std::strncmp(m, path.c_str(), path.size()) != 0 || std::strchr(m, '\n'))
            __builtin_trap();
    }
    return 0;
}
