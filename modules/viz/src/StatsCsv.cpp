#include <locus/common/Error.h>
#include <locus/viz/StatsCsv.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <type_traits>
#include <variant>

namespace locus
{
namespace
{
/// One column: its name, the ScanStats member it holds and, for a real number, its printf format.
/// Counts print as %zu, integers as %d, flags as 0 / 1, text as is.
struct Column
{
    const char* name;
    bool required;  ///< readStatsCsv rejects a file without it
    std::variant<std::size_t ScanStats::*, int ScanStats::*, double ScanStats::*, bool ScanStats::*,
                 std::string ScanStats::*>
        field;
    const char* format = nullptr;
};

// File order. Appending a column here adds it to the writer and the reader at once.
const Column kColumns[] = {
    {"index", true, &ScanStats::index},
    {"stamp", true, &ScanStats::stamp, "%.6f"},
    {"points_in", true, &ScanStats::pointsIn},
    {"points_filtered", true, &ScanStats::pointsFiltered},
    {"leaf_size", true, &ScanStats::leafSize, "%.4f"},
    {"ms_total", true, &ScanStats::msTotal, "%.3f"},
    {"ms_preprocess", false, &ScanStats::msPreprocess, "%.3f"},
    {"ms_scan_to_scan", true, &ScanStats::msScanToScan, "%.3f"},
    {"ms_scan_to_map", true, &ScanStats::msScanToMap, "%.3f"},
    {"ms_map_update", false, &ScanStats::msMapUpdate, "%.3f"},
    {"s2s_iterations", false, &ScanStats::s2sIterations},
    {"s2m_iterations", false, &ScanStats::s2mIterations},
    {"s2s_cost", false, &ScanStats::s2sCost, "%.6g"},
    {"s2m_cost", false, &ScanStats::s2mCost, "%.6g"},
    {"s2m_inlier_ratio", false, &ScanStats::s2mInlierRatio, "%.4f"},
    {"condition_number", false, &ScanStats::conditionNumber, "%.4g"},
    {"prior", false, &ScanStats::prior},
    {"keyframe", false, &ScanStats::keyframe},
    {"recovered", false, &ScanStats::recovered},
    {"hypotheses", false, &ScanStats::hypotheses},
    {"s2s_rejected", false, &ScanStats::s2sRejected},
    {"s2m_rejected", false, &ScanStats::s2mRejected},
    {"skipped", false, &ScanStats::skipped},
    {"skip_reason", false, &ScanStats::skipReason},
    {"map_points", false, &ScanStats::mapPoints},
    {"lidars", false, &ScanStats::lidars},
    {"deskewed", false, &ScanStats::deskewed},
    {"degenerate_directions", false, &ScanStats::degenerateDirections},
    {"cpu_ms", false, &ScanStats::cpuMs, "%.3f"},
    {"prior_rejected", false, &ScanStats::priorRejected},
    {"innovation_d2", false, &ScanStats::innovationD2, "%.4g"},
    {"innovation_dof", false, &ScanStats::innovationDof},
    {"sd_translation", false, &ScanStats::sdTranslation, "%.4g"},
    {"sd_rotation", false, &ScanStats::sdRotation, "%.4g"},
    {"minor_faults", false, &ScanStats::minorFaults},
    {"odometry_scale", false, &ScanStats::odometryScale, "%.5f"},
    {"ms_map_wait", false, &ScanStats::msMapWait, "%.3f"},
    {"recovery_vetoed", false, &ScanStats::recoveryVetoed},
};

template <class T>
void appendFormatted(std::string& out, const char* format, T value)
{
    char buf[64];
    const int n = std::snprintf(buf, sizeof(buf), format, value);
    if (n < 0) throw Error(std::string("stats CSV: cannot format a value with ") + format);
    if (n < int(sizeof(buf)))
    {
        out.append(buf, std::size_t(n));
        return;
    }
    std::string big(std::size_t(n) + 1, '\0');
    std::snprintf(big.data(), big.size(), format, value);
    out.append(big.data(), std::size_t(n));
}

void appendCell(std::string& out, const Column& c, const ScanStats& s)
{
    std::visit(
        [&](auto member)
        {
            const auto& v = s.*member;
            using T = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<T, std::size_t>)
                appendFormatted(out, "%zu", v);
            else if constexpr (std::is_same_v<T, int>)
                appendFormatted(out, "%d", v);
            else if constexpr (std::is_same_v<T, double>)
                appendFormatted(out, c.format, v);
            else if constexpr (std::is_same_v<T, bool>)
                out += v ? '1' : '0';
            else
                for (char ch : v) out += (ch == ',' || ch == '\n' || ch == '"') ? ' ' : ch;
        },
        c.field);
}

double parseNumber(const std::string& s, const std::string& where)
{
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end == s.c_str() || *end != '\0' || errno == ERANGE)
        throw Error(where + ": '" + s + "' is not a number");
    return v;
}

std::size_t parseCount(const std::string& s, const std::string& where)
{
    const double v = parseNumber(s, where);
    if (!(v >= 0) || v != std::floor(v) || v > 1e15)
        throw Error(where + ": '" + s + "' is not a non-negative integer");
    return static_cast<std::size_t>(v);
}

bool parseFlag(const std::string& s, const std::string& where)
{
    if (s == "0") return false;
    if (s == "1") return true;
    throw Error(where + ": '" + s + "' is not 0 or 1");
}

void readCell(const Column& c, const std::string& cell, const std::string& where, ScanStats& s)
{
    std::visit(
        [&](auto member)
        {
            auto& v = s.*member;
            using T = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<T, std::size_t>)
                v = parseCount(cell, where);
            else if constexpr (std::is_same_v<T, int>)
                v = int(parseCount(cell, where));
            else if constexpr (std::is_same_v<T, double>)
                v = parseNumber(cell, where);
            else if constexpr (std::is_same_v<T, bool>)
                v = parseFlag(cell, where);
            else
                v = cell;
        },
        c.field);
}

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

}  // namespace

std::string statsCsvHeader()
{
    std::string h;
    for (const Column& c : kColumns) h += (h.empty() ? "" : ",") + std::string(c.name);
    return h;
}

std::string statsCsvRow(const ScanStats& s)
{
    std::string row;
    for (const Column& c : kColumns)
    {
        if (&c != kColumns) row += ',';
        appendCell(row, c, s);
    }
    row += '\n';
    return row;
}

StatsCsvWriter::StatsCsvWriter(const std::string& path) : path_(path)
{
    f_ = std::fopen(path.c_str(), "w");
    if (!f_) throw Error(path + ": cannot open for writing: " + std::strerror(errno));
    std::fputs((statsCsvHeader() + "\n").c_str(), f_);
    std::fflush(f_);
}

StatsCsvWriter::~StatsCsvWriter()
{
    if (f_) std::fclose(f_);
}

void StatsCsvWriter::write(const ScanStats& s)
{
    const std::string row = statsCsvRow(s);
    const long good = std::ftell(f_);
    if (std::fputs(row.c_str(), f_) < 0 || std::fflush(f_) != 0)
    {
        const int err = errno;
        // Disk full: cut the partial row so the CSV stays parseable up to the last scan.
        if (good >= 0 && ftruncate(fileno(f_), good) == 0) std::fseek(f_, good, SEEK_SET);
        throw Error(path_ + ": write failed: " + std::strerror(err));
    }
}

std::vector<ScanStats> readStatsCsv(const std::string& path)
{
    std::ifstream f(path);
    if (!f) throw Error(path + ": cannot open stats CSV");
    std::string line;
    if (!std::getline(f, line)) throw Error(path + ": empty stats CSV (no header line)");
    std::size_t lineNo = 1;
    std::vector<std::string> header, cells;
    splitCsv(line, header);
    std::map<std::string, std::size_t> position;
    for (std::size_t i = 0; i < header.size(); i++) position[header[i]] = i;
    // (column, position in the file) of the columns present.
    std::vector<std::pair<const Column*, std::size_t>> used;
    for (const Column& c : kColumns)
    {
        const auto it = position.find(c.name);
        if (it != position.end())
            used.emplace_back(&c, it->second);
        else if (c.required)
            throw Error(path + ": missing column '" + c.name +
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
        for (const auto& [c, col] : used)
            readCell(*c, cells[col],
                     path + ":" + std::to_string(lineNo) + ": column '" + c->name + "'", r);
        rows.push_back(std::move(r));
    }
    if (f.bad()) throw Error(path + ": read error");
    return rows;
}

}  // namespace locus
