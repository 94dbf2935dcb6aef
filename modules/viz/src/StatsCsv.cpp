#include <locus/common/Error.h>
#include <locus/viz/StatsCsv.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>

namespace locus
{
namespace
{
void splitCsv(const std::string& line, std::vector<std::string>& out)
{
    out.clear();
    std::string cur;
    for (char c : line)
    {
        if (c == ',')
        {
            out.push_back(cur);
            cur.clear();
        }
        else if (c != '\r')
            cur.push_back(c);
    }
    out.push_back(cur);
}

using Setter = std::function<void(ScanStats&, const std::string&)>;

struct Field
{
    const char* name;
    bool required;
    Setter set;
};

}  // namespace

std::vector<ScanStats> readStatsCsv(const std::string& path)
{
    std::ifstream f(path);
    if (!f) throw Error(path + ": cannot open stats CSV");
    std::string line;
    std::size_t lineNo = 0;
    std::string where;  // "<path>:<line>: column '<name>'" of the value being parsed
    auto num = [&](const std::string& s) -> double
    {
        char* end = nullptr;
        errno = 0;
        const double v = std::strtod(s.c_str(), &end);
        if (s.empty() || end == s.c_str() || *end != '\0' || errno == ERANGE)
            throw Error(where + ": '" + s + "' is not a number");
        return v;
    };
    auto count = [&](const std::string& s) -> std::size_t
    {
        const double v = num(s);
        if (!(v >= 0) || v != std::floor(v) || v > 1e15)
            throw Error(where + ": '" + s + "' is not a non-negative integer");
        return static_cast<std::size_t>(v);
    };
    auto flag = [&](const std::string& s) -> bool
    {
        if (s == "0") return false;
        if (s == "1") return true;
        throw Error(where + ": '" + s + "' is not 0 or 1");
    };
    const std::vector<Field> fields = {
        {"index", true, [&](ScanStats& r, const std::string& s) { r.index = count(s); }},
        {"stamp", true, [&](ScanStats& r, const std::string& s) { r.stamp = num(s); }},
        {"points_in", true, [&](ScanStats& r, const std::string& s) { r.pointsIn = count(s); }},
        {"points_filtered", true,
         [&](ScanStats& r, const std::string& s) { r.pointsFiltered = count(s); }},
        {"leaf_size", true, [&](ScanStats& r, const std::string& s) { r.leafSize = num(s); }},
        {"ms_total", true, [&](ScanStats& r, const std::string& s) { r.msTotal = num(s); }},
        {"ms_preprocess", false,
         [&](ScanStats& r, const std::string& s) { r.msPreprocess = num(s); }},
        {"ms_scan_to_scan", true,
         [&](ScanStats& r, const std::string& s) { r.msScanToScan = num(s); }},
        {"ms_scan_to_map", true,
         [&](ScanStats& r, const std::string& s) { r.msScanToMap = num(s); }},
        {"ms_map_update", false,
         [&](ScanStats& r, const std::string& s) { r.msMapUpdate = num(s); }},
        {"s2s_iterations", false,
         [&](ScanStats& r, const std::string& s) { r.s2sIterations = int(count(s)); }},
        {"s2m_iterations", false,
         [&](ScanStats& r, const std::string& s) { r.s2mIterations = int(count(s)); }},
        {"s2s_cost", false, [&](ScanStats& r, const std::string& s) { r.s2sCost = num(s); }},
        {"s2m_cost", false, [&](ScanStats& r, const std::string& s) { r.s2mCost = num(s); }},
        {"s2m_inlier_ratio", false,
         [&](ScanStats& r, const std::string& s) { r.s2mInlierRatio = num(s); }},
        {"condition_number", false,
         [&](ScanStats& r, const std::string& s) { r.conditionNumber = num(s); }},
        {"prior", false, [&](ScanStats& r, const std::string& s) { r.prior = s; }},
        {"keyframe", false, [&](ScanStats& r, const std::string& s) { r.keyframe = flag(s); }},
        {"recovered", false, [&](ScanStats& r, const std::string& s) { r.recovered = flag(s); }},
        {"hypotheses", false,
         [&](ScanStats& r, const std::string& s) { r.hypotheses = int(count(s)); }},
        {"s2s_rejected", false,
         [&](ScanStats& r, const std::string& s) { r.s2sRejected = flag(s); }},
        {"s2m_rejected", false,
         [&](ScanStats& r, const std::string& s) { r.s2mRejected = flag(s); }},
        {"skipped", false, [&](ScanStats& r, const std::string& s) { r.skipped = flag(s); }},
        {"skip_reason", false, [&](ScanStats& r, const std::string& s) { r.skipReason = s; }},
        {"map_points", false, [&](ScanStats& r, const std::string& s) { r.mapPoints = count(s); }},
    };

    if (!std::getline(f, line)) throw Error(path + ": empty stats CSV (no header line)");
    lineNo = 1;
    std::vector<std::string> header, cells;
    splitCsv(line, header);
    std::map<std::string, std::size_t> column;
    for (std::size_t i = 0; i < header.size(); i++) column[header[i]] = i;
    // (field, column) pairs of the fields present.
    std::vector<std::pair<const Field*, std::size_t>> used;
    for (const auto& fd : fields)
    {
        const auto it = column.find(fd.name);
        if (it != column.end())
            used.emplace_back(&fd, it->second);
        else if (fd.required)
            throw Error(path + ": missing column '" + fd.name +
                        "' (not a locus-odometry stats CSV?)");
    }
    std::vector<ScanStats> rows;
    while (std::getline(f, line))
    {
        lineNo++;
        if (line.empty() || line == "\r") continue;
        splitCsv(line, cells);
        if (cells.size() != header.size())
            throw Error(path + ":" + std::to_string(lineNo) + ": " + std::to_string(cells.size()) +
                        " fields, the header has " + std::to_string(header.size()));
        ScanStats r;
        for (const auto& [fd, col] : used)
        {
            where = path + ":" + std::to_string(lineNo) + ": column '" + fd->name + "'";
            fd->set(r, cells[col]);
        }
        rows.push_back(std::move(r));
    }
    if (f.bad()) throw Error(path + ": read error");
    return rows;
}

}  // namespace locus
