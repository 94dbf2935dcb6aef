#pragma once
// Shared command-line conventions of the locus apps (TCLAP as shipped with MRPT).
#include <locus/common/Error.h>
#include <mrpt/3rdparty/tclap/CmdLine.h>

#include <iostream>
#include <string>

namespace locus
{
/// TCLAP output that reports a command-line error as one "error: command line: ..." line on stderr
/// (the full usage stays on --help). MRPT's TCLAP copy has no setExceptionHandling(), and parse()
/// returns false after failure() instead of exiting.
class OneLineErrorOutput : public TCLAP::StdOutput
{
   public:
    bool failed = false;
    void failure(TCLAP::CmdLineInterface&, TCLAP::ArgException& e) override
    {
        failed = true;
        std::string where = e.argId();
        const std::string prefix = "Argument: ";
        if (where.rfind(prefix, 0) == 0) where = where.substr(prefix.size());
        std::cerr << "error: command line: " << e.error();
        if (where != " ") std::cerr << " " << where;
        std::cerr << "\n";
    }
};

/// One line from any exception text: MRPT exceptions carry a multi-line banner and backtrace, of
/// which the "Message:" line is kept; otherwise the lines are joined.
inline std::string oneLine(const std::string& what)
{
    std::string m = what;
    const auto k = m.find("Message:");
    if (k != std::string::npos)
    {
        m = m.substr(k + 8);
        m = m.substr(0, m.find('\n'));
    }
    for (char& c : m)
        if (c == '\n' || c == '\r') c = ' ';
    const auto b = m.find_first_not_of(' ');
    return b == std::string::npos ? std::string() : m.substr(b);
}

/// The body of every app's main(): runs `run` and turns any exception into ONE line on stderr,
/// "error: <message>" (locus::Error messages name the file or key), with exit code 1.
template <class Run>
int runApp(int argc, char** argv, Run run)
{
    try
    {
        return run(argc, argv);
    }
    catch (const std::exception& e)
    {
        std::cerr << "error: " << oneLine(e.what()) << "\n";
    }
    return 1;
}

}  // namespace locus
