// nebula_gt2tum: NeBula ground-truth odometry bag -> TUM trajectory for locus-eval.
//   nebula_gt2tum --out GT.tum [--topic T] [--fiducial fiducial_calibration_<robot>.yaml |
//                 --relative-to-first] BAG [BAG ...]
// The ground truth is the robot pose in the survey map and does not start at the origin;
// --fiducial re-expresses it relative to the dataset's start pose (the frame locus-odometry
// starts in), --relative-to-first relative to its own first pose. Bad input: one line
// "error: <file/key>: <problem>", exit 1.
#include <locus/common/CommandLine.h>
#include <locus/common/Error.h>

#include <cstdio>
#include <iostream>

#include "GroundTruth.h"

namespace
{
int run(int argc, char** argv)
{
    TCLAP::CmdLine cmd("nebula_gt2tum: ground-truth odometry bag (nav_msgs/Odometry) -> TUM", ' ',
                       "0.1");
    TCLAP::ValueArg<std::string> outArg("o", "out", "output TUM file", true, "", "GT.tum", cmd);
    TCLAP::ValueArg<std::string> topicArg("", "topic",
                                          "pose topic (default: the only pose topic of the bags)",
                                          false, "", "TOPIC", cmd);
    TCLAP::ValueArg<std::string> fidArg("", "fiducial",
                                        "start pose yaml (fiducial_calibration: position, "
                                        "orientation): output relative to it",
                                        false, "", "FID.yaml", cmd);
    TCLAP::SwitchArg firstArg("", "relative-to-first", "output relative to the first pose", cmd);
    TCLAP::UnlabeledMultiArg<std::string> bagsArg("bags", "ground-truth bag(s)", true, "BAG", cmd);
    locus::OneLineErrorOutput out("nebula_gt2tum --out gt.tum --relative-to-first husky4_odom.bag");
    cmd.setOutput(&out);
    if (!cmd.parse(argc, argv)) return out.failed ? 1 : 0;
    if (fidArg.isSet() && firstArg.getValue())
        throw locus::Error("--fiducial and --relative-to-first: choose one");

    locus::nebula::GroundTruthOptions opt;
    opt.topic = topicArg.getValue();
    std::string topic;
    locus::Trajectory traj = locus::nebula::readGroundTruth(bagsArg.getValue(), opt, &topic);
    const char* mode = "as recorded (map frame)";
    if (fidArg.isSet())
    {
        locus::nebula::expressRelativeTo(traj, locus::nebula::loadFiducialPose(fidArg.getValue()));
        mode = "relative to the fiducial start pose";
    }
    else if (firstArg.getValue())
    {
        const Eigen::Isometry3d first = traj.front().T;
        locus::nebula::expressRelativeTo(traj, first);
        mode = "relative to the first pose";
    }
    locus::writeTum(outArg.getValue(), traj);
    std::printf("nebula_gt2tum: %s: %zu poses, %.6f .. %.6f, %s -> %s\n", topic.c_str(),
                traj.size(), traj.front().t, traj.back().t, mode, outArg.getValue().c_str());
    return 0;
}
}  // namespace

int main(int argc, char** argv)
{
    return locus::runApp(argc, argv, run);
}
