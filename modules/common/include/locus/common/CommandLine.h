#pragma once
// Shared command-line conventions of the locus apps (TCLAP as shipped with MRPT).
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

}  // namespace locus
