#include <locus/eval/Evaluate.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ostream>
#include <sstream>

namespace locus
{
namespace
{
/// Shortest of %.15g / %.17g that reads back to the same double; null for NaN / inf (not JSON).
std::string num(double v)
{
    if (!std::isfinite(v)) return "null";
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.15g", v);
    if (std::strtod(buf, nullptr) != v) std::snprintf(buf, sizeof(buf), "%.17g", v);
    return buf;
}

std::string fmt(const char* f, double v)
{
    char buf[64];
    std::snprintf(buf, sizeof(buf), f, v);
    return buf;
}
}  // namespace

std::string toJson(const EvalResult& r)
{
    std::ostringstream o;
    o << "{\n";
    o << "  \"gt_poses\": " << r.gtPoses << ",\n";
    o << "  \"est_poses\": " << r.estPoses << ",\n";
    o << "  \"matched\": " << r.matched << ",\n";
    o << "  \"max_dt_s\": " << num(r.maxDt) << ",\n";
    o << "  \"gt_path_length_m\": " << num(r.gtPathLength) << ",\n";
    o << "  \"alignment\": {\"mode\": \"" << alignmentName(r.alignment)
      << "\", \"scale\": " << num(r.alignTransform.s)
      << ", \"degenerate\": " << (r.alignDegenerate ? "true" : "false") << ",\n    \"rotation\": [";
    for (int i = 0; i < 3; i++)
    {
        o << (i ? ", [" : "[");
        for (int k = 0; k < 3; k++) o << (k ? ", " : "") << num(r.alignTransform.R(i, k));
        o << "]";
    }
    o << "],\n    \"translation\": [" << num(r.alignTransform.t.x()) << ", "
      << num(r.alignTransform.t.y()) << ", " << num(r.alignTransform.t.z()) << "]},\n";
    const AbsoluteError& a = r.ape;
    o << "  \"ape\": {\"count\": " << a.count << ",\n";
    o << "    \"translation_m\": {\"rmse\": " << num(a.transRmse)
      << ", \"mean\": " << num(a.transMean) << ", \"median\": " << num(a.transMedian)
      << ", \"max\": " << num(a.transMax) << ", \"std\": " << num(a.transStd) << "},\n";
    o << "    \"rotation_deg\": {\"mean\": " << num(a.rotMeanDeg)
      << ", \"max\": " << num(a.rotMaxDeg) << "},\n";
    // per axis of the reference's body frame (Metrics.h)
    const auto axes = [&](const AxisError* e)
    {
        const char* name[3] = {"x", "y", "z"};
        for (int k = 0; k < 3; k++)
            o << (k ? ", " : "") << "\"" << name[k] << "\": {\"rmse\": " << num(e[k].rmse)
              << ", \"max_abs\": " << num(e[k].maxAbs) << "}";
    };
    o << "    \"body_frame\": {\"translation_m\": {";
    axes(a.bodyTrans);
    o << "},\n      \"rotation_deg\": {";
    axes(a.bodyRotDeg);
    o << "},\n      \"at_max\": {\"distance_m\": " << num(a.maxAtDistance)
      << ", \"x\": " << num(a.maxBody.x()) << ", \"y\": " << num(a.maxBody.y())
      << ", \"z\": " << num(a.maxBody.z()) << "}}},\n";
    o << "  \"relative\": [";
    for (std::size_t i = 0; i < r.relative.size(); i++)
    {
        const SegmentError& s = r.relative[i];
        o << (i ? ",\n    " : "\n    ") << "{\"length_m\": " << num(s.length)
          << ", \"segments\": " << s.segments
          << ", \"translation_percent\": " << num(s.transPercent)
          << ", \"rotation_deg_per_m\": " << num(s.rotDegPerM) << "}";
    }
    o << (r.relative.empty() ? "],\n" : "\n  ],\n");
    o << "  \"skipped_lengths_m\": [";
    for (std::size_t i = 0; i < r.skippedLengths.size(); i++)
        o << (i ? ", " : "") << num(r.skippedLengths[i]);
    o << "]\n}\n";
    return o.str();
}

void printTable(std::ostream& os, const EvalResult& r)
{
    os << "matched poses     : " << r.matched << " (estimate " << r.estPoses << ", ground truth "
       << r.gtPoses << ", max dt " << fmt("%.3f", r.maxDt) << " s)\n";
    os << "gt path length    : " << fmt("%.3f", r.gtPathLength) << " m\n";
    os << "alignment         : " << alignmentName(r.alignment);
    if (r.alignment == Alignment::Sim3) os << " (scale " << fmt("%.6f", r.alignTransform.s) << ")";
    if (r.alignDegenerate)
        os << "  WARNING: positions are collinear, rotation about the line is not observable";
    os << "\n";
    const AbsoluteError& a = r.ape;
    os << "APE translation m : rmse " << fmt("%.6f", a.transRmse) << "  mean "
       << fmt("%.6f", a.transMean) << "  median " << fmt("%.6f", a.transMedian) << "  max "
       << fmt("%.6f", a.transMax) << "  std " << fmt("%.6f", a.transStd) << "\n";
    os << "APE rotation deg  : mean " << fmt("%.4f", a.rotMeanDeg) << "  max "
       << fmt("%.4f", a.rotMaxDeg) << "\n";
    // per axis of the reference's body frame (x forward, y left, z up for a base_link)
    const auto axes = [&](const AxisError* e, const char* f)
    {
        const char* name[3] = {"x", "y", "z"};
        for (int k = 0; k < 3; k++)
            os << "  " << name[k] << " rmse " << fmt(f, e[k].rmse) << " max "
               << fmt(f, e[k].maxAbs);
        os << "\n";
    };
    os << "APE body frame m  :";
    axes(a.bodyTrans, "%.4f");
    os << "APE body rot deg  :";
    axes(a.bodyRotDeg, "%.4f");
    os << "largest APE       : at " << fmt("%.2f", a.maxAtDistance)
       << " m along the reference, body frame (" << fmt("%.4f", a.maxBody.x()) << ", "
       << fmt("%.4f", a.maxBody.y()) << ", " << fmt("%.4f", a.maxBody.z()) << ") m\n";
    os << "relative error (segments along ground truth, every start pose):\n";
    os << "  length m  segments  drift %   rotation deg/m\n";
    for (const SegmentError& s : r.relative)
    {
        char line[128];
        std::snprintf(line, sizeof(line), "  %8.2f  %8zu  %8.4f  %10.5f\n", s.length, s.segments,
                      s.transPercent, s.rotDegPerM);
        os << line;
    }
    for (double L : r.skippedLengths)
        os << "  " << fmt("%8.2f", L) << "  skipped (ground-truth path is only "
           << fmt("%.2f", r.gtPathLength) << " m)\n";
}

}  // namespace locus
