#pragma once
// Runs a command line (an app under test, an MRPT tool) and keeps its exit code and output.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace locus::test
{
struct AppRun
{
    int status = -1;  ///< the exit code (or the raw wait status if the command did not exit)
    std::string out;  ///< stdout and stderr together
};

/// `cmd` through the shell with stderr joined to stdout and stdin from /dev/null.
inline AppRun runApp(const std::string& cmd)
{
    AppRun r;
    std::FILE* p = popen((cmd + " 2>&1 </dev/null").c_str(), "r");
    std::array<char, 4096> buf{};
    while (p && std::fgets(buf.data(), buf.size(), p)) r.out += buf.data();
    r.status = p ? pclose(p) : -1;
    if (WIFEXITED(r.status)) r.status = WEXITSTATUS(r.status);
    return r;
}

}  // namespace locus::test
