// libFuzzer target: locus::parseOdometryParams on arbitrary text. Bad input must give a one-line
// locus::Error starting with the origin; a crash, another exception type or a parameter set that
// fails its own validate() is a bug.
#include <locus/common/Error.h>
#include <locus/odometry/OdometryParams.h>

#include <cstring>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::string text(reinterpret_cast<const char*>(data), size);
    try
    {
        const locus::OdometryParams p = locus::parseOdometryParams(text, "fuzz.yaml");
        p.validate();  // accepted parameters are valid parameters
    }
    catch (const locus::Error& e)
    {
        const char* m = e.what();
        if (std::strncmp(m, "fuzz.yaml", 9) != 0 || std::strchr(m, '\n')) __builtin_trap();
    }
    return 0;
}
