#pragma once
// Shared command-line conventions of the locus apps (TCLAP as shipped with MRPT).
#include <locus/common/Error.h>
#include <mrpt/3rdparty/tclap/CmdLine.h>

#include <iostream>
#include <string>

namespace locus
{
/// TCLAP output that reports a command-line error as one "error: command line: ..." line on stderr
/// (the full usage stays on --help), naming the missing arguments when required ones are missing
/// (TCLAP only says "One or more required arguments missing!"), and ends --help with an example
/// line. MRPT's TCLAP copy has no setExceptionHandling(), and parse() returns false after
/// failure() instead of exiting.
class OneLineErrorOutput : public TCLAP::StdOutput
{
   public:
    explicit OneLineErrorOutput(std::string example = "") : example_(std::move(example)) {}

    bool failed = false;
    void failure(TCLAP::CmdLineInterface& c, TCLAP::ArgException& e) override
    {
        failed = true;
        std::string where = e.argId();
        const std::string prefix = "Argument: ";
        if (where.rfind(prefix, 0) == 0) where = where.substr(prefix.size());
        std::cerr << "error: command line: " << e.error();
        if (where != " ") std::cerr << " " << where;
        std::string missing;
        const auto& args = c.getArgList();  // TCLAP adds each argument at the front
        for (auto it = args.rbegin(); it != args.rend(); ++it)
            if ((*it)->isRequired() && !(*it)->isSet())
                missing += (missing.empty() ? "" : ", ") + std::string("--") + (*it)->getName();
        if (!missing.empty()) std::cerr << " (missing: " << missing << ")";
        std::cerr << "\n";
    }
    void usage(TCLAP::CmdLineInterface& c) override
    {
        TCLAP::StdOutput::usage(c);
        if (!example_.empty()) std::cout << "Example:\n   " << example_ << "\n\n";
    }

   private:
    std::string example_;
};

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
