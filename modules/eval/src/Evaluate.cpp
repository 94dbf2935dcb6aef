#include <locus/eval/Evaluate.h>

namespace locus
{
EvalResult evaluate(const Trajectory& gt, const Trajectory& est, const EvalOptions& opt)
{
    EvalResult r;
    r.gtPoses = gt.size();
    r.estPoses = est.size();
    r.maxDt = opt.maxDt;
    r.alignment = opt.alignment;
    r.aligned = associate(gt, est, opt.maxDt);
    r.matched = r.aligned.size();
    const AlignmentResult al = alignTrajectory(r.aligned, opt.alignment);
    r.alignTransform = al.transform;
    r.alignDegenerate = al.degenerate;
    r.ape = computeAbsoluteError(r.aligned);
    r.relative = computeRelativeError(r.aligned, opt.segmentLengths, &r.skippedLengths);
    const std::vector<double> dist = gtPathDistances(r.aligned);
    r.gtPathLength = dist.empty() ? 0.0 : dist.back();
    return r;
}

}  // namespace locus
