// bag2rawlog: ROS1 bags -> observation-only MRPT rawlog (gz), without a ROS installation.
//   bag2rawlog --config robot.yaml --out OUT.rawlog [--namespace NS] [--reorder-window S]
//              [--quiet] BAG [BAG ...]
//   bag2rawlog --info BAG [BAG ...]         (topics, types, counts, tf_static of each bag)
// Several bags are merged by record time. PointCloud2, VelodyneScan, Imu and Odometry topics named
// in the config become MRPT observations with their sensorPose from /tf_static and the config
// (see rawlog_tools/nebula/README.md). Bad input: one line "error: <file/key>: <problem>", exit 1.
#include <locus/common/CommandLine.h>
#include <locus/common/Error.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "BagConfig.h"
#include "BagConverter.h"

namespace
{
int run(int argc, char** argv)
{
    TCLAP::CmdLine cmd(
        "bag2rawlog: ROS1 bags -> MRPT rawlog (PointCloud2, VelodyneScan, Imu, "
        "Odometry, extrinsics from /tf_static and the config)",
        ' ', "0.1");
    TCLAP::ValueArg<std::string> configArg("c", "config", "sensor configuration (YAML)", false, "",
                                           "robot.yaml", cmd);
    TCLAP::ValueArg<std::string> outArg("o", "out", "output rawlog (gz-compressed)", false, "",
                                        "OUT.rawlog", cmd);
    TCLAP::ValueArg<std::string> nsArg("", "namespace",
                                       "robot namespace for relative topic/frame names "
                                       "(overrides the config's 'namespace')",
                                       false, "", "NS", cmd);
    TCLAP::ValueArg<double> windowArg("", "reorder-window",
                                      "seconds of sensor time used to re-sort the output "
                                      "(overrides the config's 'reorder_window')",
                                      false, 0.5, "S", cmd);
    TCLAP::SwitchArg infoArg("", "info", "list the topics, types and tf_static of the bags", cmd);
    TCLAP::SwitchArg quietArg("q", "quiet", "no progress line", cmd);
    TCLAP::UnlabeledMultiArg<std::string> bagsArg("bags", "input ROS1 bag files", true, "BAG", cmd);
    locus::OneLineErrorOutput out(
        "bag2rawlog --config robot.yaml --out run.rawlog run_0.bag run_1.bag");
    cmd.setOutput(&out);
    if (!cmd.parse(argc, argv)) return out.failed ? 1 : 0;

    const std::vector<std::string>& bags = bagsArg.getValue();
    if (infoArg.getValue())
    {
        locus::bag::BagConverter::describeBags(bags, std::cout);
        return 0;
    }
    if (!configArg.isSet()) throw locus::Error("--config: required (unless --info)");
    if (!outArg.isSet()) throw locus::Error("--out: required (unless --info)");

    std::optional<std::string> ns;
    if (nsArg.isSet()) ns = nsArg.getValue();
    locus::bag::BagConfig cfg = locus::bag::loadBagConfig(configArg.getValue(), ns);
    if (windowArg.isSet())
    {
        if (!(windowArg.getValue() >= 0 && windowArg.getValue() <= 60))
            throw locus::Error("--reorder-window: must be in [0, 60] s");
        cfg.reorderWindow = windowArg.getValue();
    }
    locus::bag::BagConverter conv(cfg, bags);
    const bool showProgress = !quietArg.getValue() && isatty(fileno(stderr));
    const auto rep = conv.convert(outArg.getValue(), showProgress ? &std::cerr : nullptr);

    std::printf("bag2rawlog: %zu bag(s) -> %s: %zu observations, sensor time %.6f .. %.6f\n",
                bags.size(), outArg.getValue().c_str(), rep.written, rep.firstStamp, rep.lastStamp);
    std::printf(
        "  frames: body '%s', %zu from the config, %zu tf_static transforms (%zu "
        "overridden by the config)\n",
        cfg.bodyFrame.c_str(), cfg.frames.size(), rep.tfStaticTransforms, rep.tfOverriddenByConfig);
    for (const auto& s : rep.sensors)
    {
        if (!s.found)
        {
            std::printf("  %-14s %s: topic not in the bags (optional), nothing written\n",
                        s.label.c_str(), s.topic.c_str());
            continue;
        }
        std::printf("  %-14s %s [%s] -> %s: %zu written", s.label.c_str(), s.topic.c_str(),
                    s.rosType.c_str(), s.mrptClass.c_str(), s.written);
        if (s.skipped) std::printf(", %zu skipped", s.skipped);
        std::printf("\n");
        if (!s.sensorPose.empty()) std::printf("      sensorPose %s\n", s.sensorPose.c_str());
        if (!s.notes.empty()) std::printf("      note: %s\n", s.notes.c_str());
        if (!s.firstProblem.empty())
        {
            std::fprintf(stderr, "warning: %s: %zu message(s) skipped, first: %s\n",
                         s.label.c_str(), s.skipped, s.firstProblem.c_str());
        }
    }
    if (rep.late)
    {
        std::fprintf(stderr,
                     "warning: %zu observation(s) were older than one already written (sensor "
                     "clocks disagree by more than the reorder window %.3f s)\n",
                     rep.late, cfg.reorderWindow);
    }
    return 0;
}
}  // namespace

int main(int argc, char** argv)
{
    return locus::runApp(argc, argv, run);
}
