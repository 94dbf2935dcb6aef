// Inputs found by the libFuzzer targets (scripts/fuzz.sh), kept as regression tests: each must end
// in a one-line locus::Error naming the file (or parse cleanly), never a crash.
#include <gtest/gtest.h>
#include <locus/common/Error.h>
#include <locus/io/RawlogReader.h>
#include <locus/odometry/OdometryParams.h>
#include <locus/preprocess/ObservationProcessor.h>

#include <filesystem>

#include "reliability_util.h"

namespace fs = std::filesystem;

namespace
{
std::vector<std::string> inputs(const std::string& target)
{
    std::vector<std::string> v;
    const fs::path dir = fs::path(LOCUS_SOURCE_DIR) / "tests/reliability/fuzz_regressions" / target;
    for (const auto& e : fs::directory_iterator(dir)) v.push_back(e.path().string());
    std::sort(v.begin(), v.end());
    return v;
}
}  // namespace

TEST(ReliabilityFuzzRegressions, RawlogInputsEndInANamedError)
{
    // huge_string_length.rawlog (611 bytes): a corrupted length field makes MRPT's CArchive
    // allocate ~2 GB of strings (4 x ~490 MB) before the read fails; it must still end in an error.
    const auto files = inputs("rawlog");
    ASSERT_FALSE(files.empty());
    for (const auto& f : files)
    {
        try
        {
            locus::RawlogReader r(f);
            mrpt::obs::CObservation::Ptr o;
            locus::PointCloud cloud;
            while (r.next(o))
            {
                // What fuzz_rawlog does with each observation (a 2D scan whose rightToLeft byte
                // is 3: bad_bool_2d_scan.rawlog).
                try
                {
                    locus::ObservationProcessor::extractSensorPoints(*o, cloud);
                }
                catch (const locus::Error&)
                {
                }
            }
        }
        catch (const locus::Error& e)
        {
            const std::string m = e.what();
            EXPECT_EQ(m.rfind(f + ": ", 0), 0u) << m;
            EXPECT_EQ(m.find('\n'), std::string::npos) << m;
        }
    }
}

TEST(ReliabilityFuzzRegressions, ParamsInputsEndInANamedError)
{
    const auto files = inputs("params");
    ASSERT_FALSE(files.empty());
    for (const auto& f : files)
    {
        try
        {
            locus::loadOdometryParams(f);
            ADD_FAILURE() << f << " was accepted";
        }
        catch (const locus::Error& e)
        {
            const std::string m = e.what();
            EXPECT_EQ(m.rfind(f, 0), 0u) << m;
            EXPECT_EQ(m.find('\n'), std::string::npos) << m;
        }
    }
}
