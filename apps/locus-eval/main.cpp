// locus-eval: compare an estimated trajectory with a reference (both TUM files).
//   locus-eval --gt GT.tum --est EST.tum [--align none|origin|se3|sim3] [--max-dt S]
//              [--segments 1,5,10] [--json OUT.json] [--plot DIR]
// Bad input prints one line "error: <file or option>: <problem>" on stderr and exits 1.
#include <locus/common/CommandLine.h>
#include <locus/common/Error.h>
#include <locus/common/Trajectory.h>
#include <locus/eval/Evaluate.h>
#include <locus/viz/RunPlots.h>
#include <mrpt/3rdparty/tclap/CmdLine.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace
{

std::vector<double> parseLengths(const std::string& text)
{
    std::vector<double> out;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ','))
    {
        char* end = nullptr;
        const double v = std::strtod(item.c_str(), &end);
        if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(v) || v <= 0)
            throw locus::Error("--segments: '" + item +
                               "' is not a positive length in metres (expected e.g. 1,5,10)");
        out.push_back(v);
    }
    if (out.empty()) throw locus::Error("--segments: empty list (expected e.g. 1,5,10)");
    return out;
}

void writeText(const std::string& path, const std::string& text)
{
    std::ofstream f(path);
    if (!f) throw locus::Error(path + ": cannot open for writing");
    f << text;
    if (!f) throw locus::Error(path + ": write failed");
}

int run(int argc, char** argv)
{
    TCLAP::CmdLine cmd("locus-eval: absolute and relative (KITTI-style) trajectory error", ' ',
                       "0.1");
    TCLAP::ValueArg<std::string> gtArg("", "gt", "reference trajectory (TUM)", true, "", "GT.tum",
                                       cmd);
    TCLAP::ValueArg<std::string> estArg("", "est", "estimated trajectory (TUM)", true, "",
                                        "EST.tum", cmd);
    std::vector<std::string> modes = {"none", "origin", "se3", "sim3"};
    TCLAP::ValuesConstraint<std::string> modeConstraint(modes);
    TCLAP::ValueArg<std::string> alignArg("", "align",
                                          "alignment before computing errors (default origin)",
                                          false, "origin", &modeConstraint, cmd);
    TCLAP::ValueArg<double> maxDtArg(
        "", "max-dt", "max timestamp difference to match poses, seconds (default 0.02)", false,
        0.02, "S", cmd);
    TCLAP::ValueArg<std::string> segArg("", "segments",
                                        "relative-error segment lengths in metres (default 1,5,10)",
                                        false, "1,5,10", "L1,L2,...", cmd);
    TCLAP::ValueArg<std::string> jsonArg("", "json", "also write the result as JSON", false, "",
                                         "OUT.json", cmd);
    TCLAP::ValueArg<std::string> plotArg(
        "", "plot", "also write PNG plots (trajectories top-down, APE over time) into DIR", false,
        "", "DIR", cmd);
    locus::OneLineErrorOutput out("locus-eval --gt gt.tum --est run.tum --align se3 --plot eval");
    cmd.setOutput(&out);
    if (!cmd.parse(argc, argv)) return out.failed ? 1 : 0;  // error, or --help / --version done

    locus::EvalOptions opt;
    opt.alignment = locus::parseAlignment(alignArg.getValue());
    opt.maxDt = maxDtArg.getValue();
    if (!(opt.maxDt >= 0) || !std::isfinite(opt.maxDt))
        throw locus::Error("--max-dt: must be a finite value >= 0");
    opt.segmentLengths = parseLengths(segArg.getValue());

    // readTum errors already name file:line.
    const locus::Trajectory gt = locus::readTum(gtArg.getValue());
    const locus::Trajectory est = locus::readTum(estArg.getValue());
    if (gt.empty()) throw locus::Error(gtArg.getValue() + ": no poses in file");
    if (est.empty()) throw locus::Error(estArg.getValue() + ": no poses in file");

    locus::EvalResult r;
    try
    {
        r = locus::evaluate(gt, est, opt);
    }
    catch (const locus::Error& e)
    {
        // Association / alignment problems concern the estimate as given against this reference.
        throw locus::Error(estArg.getValue() + ": " + e.what());
    }
    locus::printTable(std::cout, r);
    if (jsonArg.isSet())
    {
        writeText(jsonArg.getValue(), locus::toJson(r));
        std::cout << "wrote " << jsonArg.getValue() << "\n";
    }
    if (plotArg.isSet())
        for (const auto& f : locus::writeEvalPlots(plotArg.getValue(), r))
            std::cout << "wrote " << f.path << "\n";
    return 0;
}
}  // namespace

int main(int argc, char** argv)
{
    return locus::runApp(argc, argv, run);
}
