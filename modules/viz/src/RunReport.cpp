#include <locus/common/Error.h>
#include <locus/common/Statistics.h>
#include <locus/viz/Plot.h>
#include <locus/viz/RunPlots.h>
#include <locus/viz/RunReport.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

namespace locus
{
namespace
{
namespace fs = std::filesystem;

std::string fmt(const char* f, double v)
{
    char buf[64];
    std::snprintf(buf, sizeof(buf), f, v);
    return buf;
}

std::string base64(const std::string& bytes)
{
    static const char* tbl = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    std::size_t i = 0;
    for (; i + 2 < bytes.size(); i += 3)
    {
        const unsigned v = (unsigned char)bytes[i] << 16 | (unsigned char)bytes[i + 1] << 8 |
                           (unsigned char)bytes[i + 2];
        for (int k = 3; k >= 0; k--) out.push_back(tbl[(v >> (6 * k)) & 63]);
    }
    if (i < bytes.size())
    {
        unsigned v = (unsigned char)bytes[i] << 16;
        if (i + 1 < bytes.size()) v |= (unsigned char)bytes[i + 1] << 8;
        out.push_back(tbl[(v >> 18) & 63]);
        out.push_back(tbl[(v >> 12) & 63]);
        out.push_back(i + 1 < bytes.size() ? tbl[(v >> 6) & 63] : '=');
        out.push_back('=');
    }
    return out;
}

std::string readAll(const std::string& path)
{
    std::ifstream f(path, std::ios::binary);
    if (!f) throw Error(path + ": cannot read");
    return std::string(std::istreambuf_iterator<char>(f), {});
}

void writeAll(const std::string& path, const std::string& text)
{
    std::ofstream f(path, std::ios::binary);
    if (!f) throw Error(path + ": cannot open for writing");
    f << text;
    f.flush();
    if (!f) throw Error(path + ": write failed");
}

std::string htmlEscape(const std::string& s)
{
    std::string o;
    for (char c : s)
    {
        if (c == '<')
            o += "&lt;";
        else if (c == '>')
            o += "&gt;";
        else if (c == '&')
            o += "&amp;";
        else if (c == '"')
            o += "&quot;";
        else
            o.push_back(c);
    }
    return o;
}

std::string mdCell(const std::string& s)
{
    std::string o;
    for (char c : s) o += (c == '|') ? std::string("\\|") : std::string(1, c);
    return o;
}

/// Report content independent of the output format.
struct Section
{
    std::string heading;
    std::vector<std::pair<std::string, std::string>> rows;
    std::vector<PlotFile> images;
    std::string code;  ///< verbatim block
    std::string note;
};

/// Summary rows: the caller's, then figures from the per-scan stats and the estimate.
Section summarySection(const RunReportInputs& in)
{
    Section summary{"Summary", in.summary, {}, {}, {}};
    if (!in.stats.empty())
    {
        std::vector<double> ms, pts, leaf;
        std::size_t skipped = 0, keyframes = 0;
        for (const auto& r : in.stats)
        {
            if (r.skipped)
            {
                skipped++;
                continue;
            }
            ms.push_back(r.msTotal);
            pts.push_back(double(r.pointsFiltered));
            leaf.push_back(r.leafSize);
            keyframes += r.keyframe ? 1 : 0;
        }
        const double mean = locus::mean(ms);
        summary.rows.push_back({"scans (stats rows)", std::to_string(in.stats.size())});
        summary.rows.push_back({"scans skipped", std::to_string(skipped)});
        summary.rows.push_back({"keyframes", std::to_string(keyframes)});
        summary.rows.push_back({"ms per scan (mean / p95 / max)",
                                fmt("%.2f", mean) + " / " + fmt("%.2f", percentile(ms, 0.95)) +
                                    " / " + fmt("%.2f", ms.empty() ? 0.0 : percentile(ms, 1.0))});
        summary.rows.push_back({"points after filter (median)", fmt("%.0f", percentile(pts, 0.5))});
        summary.rows.push_back({"leaf size (median, m)", fmt("%.3f", percentile(leaf, 0.5))});
        summary.rows.push_back(
            {"time span (s)", fmt("%.2f", in.stats.back().stamp - in.stats.front().stamp)});
    }
    if (!in.estimate.empty())
    {
        double len = 0;
        for (std::size_t i = 1; i < in.estimate.size(); i++)
            len += (in.estimate[i].T.translation() - in.estimate[i - 1].T.translation()).norm();
        summary.rows.push_back({"poses", std::to_string(in.estimate.size())});
        summary.rows.push_back({"path length (m)", fmt("%.2f", len)});
    }
    return summary;
}

/// APE / relative-error rows of an evaluation.
std::vector<std::pair<std::string, std::string>> accuracyRows(const EvalResult& r)
{
    std::vector<std::pair<std::string, std::string>> rows = {
        {"alignment", alignmentName(r.alignment)},
        {"matched poses", std::to_string(r.matched) + " of " + std::to_string(r.estPoses)},
        {"APE translation RMSE / mean / max (m)", fmt("%.4f", r.ape.transRmse) + " / " +
                                                      fmt("%.4f", r.ape.transMean) + " / " +
                                                      fmt("%.4f", r.ape.transMax)},
        {"APE rotation mean / max (deg)",
         fmt("%.3f", r.ape.rotMeanDeg) + " / " + fmt("%.3f", r.ape.rotMaxDeg)},
        {"ground-truth path length (m)", fmt("%.2f", r.gtPathLength)}};
    for (const auto& s : r.relative)
        rows.push_back({"relative error over " + fmt("%g", s.length) + " m",
                        fmt("%.3f", s.transPercent) + " % / " + fmt("%.4f", s.rotDegPerM) +
                            " deg/m (" + std::to_string(s.segments) + " segments)"});
    return rows;
}

/// The trajectory plot, and the accuracy against the ground truth when there is one. A failed
/// evaluation is a warning (in `warnings` and the section's note); the plot then shows the
/// estimate alone.
void trajectoryAndAccuracySections(const std::string& dir, const RunReportInputs& in, Section& traj,
                                   Section& ape, std::vector<std::string>& warnings)
{
    bool evaluated = false;
    if (!in.groundTruth.empty() && !in.estimate.empty())
    {
        try
        {
            const EvalResult r = evaluate(in.groundTruth, in.estimate, in.eval);
            ape.rows = accuracyRows(r);
            const auto plots = writeEvalPlots(dir, r, in.estimateLabel, "ground truth");
            traj.images.push_back(plots[0]);
            ape.images.push_back(plots[1]);
            evaluated = true;
        }
        catch (const Error& e)
        {
            warnings.push_back(std::string("evaluation against the ground truth failed: ") +
                               e.what());
            ape.note = warnings.back();
        }
    }
    if (!evaluated && !in.estimate.empty())
        traj.images.push_back(
            writeTrajectoryPlot(dir, {{in.estimateLabel, in.estimate, std::nullopt}}));
}

/// A snapshot rendered from the map, or the given PNG copied into `dir`.
Section mapSection(const std::string& dir, const RunReportInputs& in)
{
    Section map{"Map", {}, {}, {}, {}};
    if (in.map)
    {
        SnapshotOptions so = in.snapshot;
        std::vector<TrajectoryLayer> layers;
        if (!in.estimate.empty()) layers.push_back({in.estimateLabel, in.estimate, std::nullopt});
        if (!in.groundTruth.empty())
            layers.push_back({"ground truth", in.groundTruth, std::nullopt});
        SnapshotInfo info;
        const std::string p = (fs::path(dir) / "map_snapshot.png").string();
        saveImage(renderMapSnapshot(*in.map, layers, so, &info), p);
        map.images.push_back({p, "Map (" + std::to_string(in.map->size()) + " points, " +
                                     toString(so.view) + " view) and trajectory"});
    }
    else if (!in.snapshotPng.empty())
    {
        const std::string p = (fs::path(dir) / "map_snapshot.png").string();
        std::error_code ec;
        if (fs::absolute(in.snapshotPng, ec) != fs::absolute(p, ec))
            fs::copy_file(in.snapshotPng, p, fs::copy_options::overwrite_existing, ec);
        if (ec) throw Error(in.snapshotPng + ": cannot copy into the report: " + ec.message());
        map.images.push_back({p, "Map snapshot"});
    }
    return map;
}

std::string markdownReport(const std::string& title, const std::vector<std::string>& warnings,
                           const std::vector<Section>& sections)
{
    std::ostringstream md;
    md << "# " << title << "\n\n";
    for (const auto& w : warnings) md << "> **Warning:** " << w << "\n\n";
    for (const auto& s : sections)
    {
        md << "## " << s.heading << "\n\n";
        if (!s.note.empty()) md << s.note << "\n\n";
        if (!s.rows.empty())
        {
            md << "| | |\n|---|---|\n";
            for (const auto& [k, v] : s.rows)
                md << "| " << mdCell(k) << " | " << mdCell(v) << " |\n";
            md << "\n";
        }
        for (const auto& im : s.images)
            md << "![" << im.caption << "](" << fs::path(im.path).filename().string() << ")\n\n"
               << "*" << im.caption << "*\n\n";
        if (!s.code.empty())
            md << "```yaml\n" << s.code << (s.code.back() == '\n' ? "" : "\n") << "```\n\n";
    }
    return md.str();
}

/// The HTML page, images embedded, so the one file is enough.
std::string htmlReport(const std::string& title, const std::vector<std::string>& warnings,
                       const std::vector<Section>& sections)
{
    std::ostringstream html;
    html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" << htmlEscape(title)
         << "</title>\n<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;}"
            "table{border-collapse:collapse}td{border:1px solid #ccc;padding:3px 8px}"
            "img{max-width:100%}pre{background:#f4f4f4;padding:1em;overflow:auto}"
            ".warn{color:#a00}</style></head><body>\n";
    html << "<h1>" << htmlEscape(title) << "</h1>\n";
    for (const auto& w : warnings)
        html << "<p class=\"warn\"><b>Warning:</b> " << htmlEscape(w) << "</p>\n";
    for (const auto& s : sections)
    {
        html << "<h2>" << htmlEscape(s.heading) << "</h2>\n";
        if (!s.note.empty()) html << "<p>" << htmlEscape(s.note) << "</p>\n";
        if (!s.rows.empty())
        {
            html << "<table>\n";
            for (const auto& [k, v] : s.rows)
                html << "<tr><td>" << htmlEscape(k) << "</td><td>" << htmlEscape(v)
                     << "</td></tr>\n";
            html << "</table>\n";
        }
        for (const auto& im : s.images)
            html << "<figure><img alt=\"" << htmlEscape(im.caption)
                 << "\" src=\"data:image/png;base64," << base64(readAll(im.path))
                 << "\"><figcaption>" << htmlEscape(im.caption) << "</figcaption></figure>\n";
        if (!s.code.empty()) html << "<pre>" << htmlEscape(s.code) << "</pre>\n";
    }
    html << "</body></html>\n";
    return html.str();
}

}  // namespace

RunReportFiles writeRunReport(const std::string& dir, const RunReportInputs& in)
{
    ensureDirectory(dir);
    RunReportFiles files;
    Section summary = summarySection(in);
    Section traj{"Trajectory", {}, {}, {}, {}};
    Section ape{"Accuracy against the ground truth", {}, {}, {}, {}};
    trajectoryAndAccuracySections(dir, in, traj, ape, files.warnings);
    Section map = mapSection(dir, in);
    Section perf{"Per-scan statistics", {}, {}, {}, {}};
    if (!in.stats.empty()) perf.images = writeStatsPlots(dir, in.stats, in.desiredPoints);
    Section params{"Parameters", {}, {}, in.paramsText, {}};
    if (!in.paramsSource.empty()) params.note = "From `" + in.paramsSource + "`.";

    // Empty sections are left out.
    std::vector<Section> sections;
    for (Section* s : {&summary, &map, &traj, &ape, &perf, &params})
        if (!s->rows.empty() || !s->images.empty() || !s->code.empty() || !s->note.empty())
            sections.push_back(*s);
    for (const auto& s : sections)
        for (const auto& im : s.images) files.images.push_back(im.path);

    files.markdown = (fs::path(dir) / "report.md").string();
    writeAll(files.markdown, markdownReport(in.title, files.warnings, sections));
    files.html = (fs::path(dir) / "report.html").string();
    writeAll(files.html, htmlReport(in.title, files.warnings, sections));
    return files;
}

}  // namespace locus
