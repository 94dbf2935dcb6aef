#include <locus/common/Error.h>
#include <locus/io/ScanReaders.h>
#include <locus/io/SequenceFiles.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

namespace locus
{
namespace fs = std::filesystem;

bool naturalLess(const std::string& a, const std::string& b)
{
    std::size_t i = 0, j = 0;
    auto isDigit = [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; };
    while (i < a.size() && j < b.size())
    {
        if (isDigit(a[i]) && isDigit(b[j]))
        {
            std::size_t ie = i, je = j;
            while (ie < a.size() && isDigit(a[ie])) ie++;
            while (je < b.size() && isDigit(b[je])) je++;
            std::size_t is = i, js = j;  // skip leading zeros for the value comparison
            while (is + 1 < ie && a[is] == '0') is++;
            while (js + 1 < je && b[js] == '0') js++;
            const std::size_t la = ie - is, lb = je - js;
            if (la != lb) return la < lb;
            const int c = a.compare(is, la, b, js, lb);
            if (c != 0) return c < 0;
            i = ie;
            j = je;
            continue;
        }
        if (a[i] != b[j]) return a[i] < b[j];
        i++;
        j++;
    }
    if (i < a.size() || j < b.size()) return a.size() - i < b.size() - j;
    return a < b;  // equal in natural order (e.g. "01" vs "1"): fall back to plain text
}

std::vector<std::string> listScanFiles(const std::string& dir, const std::string& format)
{
    const std::string ext = cloudFormatExtension(format);
    std::error_code ec;
    if (!fs::exists(dir, ec)) throw Error(dir + ": folder not found");
    if (!fs::is_directory(dir, ec)) throw Error(dir + ": not a folder");
    std::vector<std::string> names;
    std::size_t entries = 0;
    for (const auto& e : fs::directory_iterator(dir, ec))
    {
        entries++;
        if (!e.is_regular_file(ec)) continue;
        std::string x = e.path().extension().string();
        std::transform(x.begin(), x.end(), x.begin(),
                       [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
        if (x == ext) names.push_back(e.path().filename().string());
    }
    if (ec) throw Error(dir + ": cannot list the folder: " + ec.message());
    if (entries == 0) throw Error(dir + ": folder is empty");
    if (names.empty())
        throw Error(dir + ": no " + ext + " file (format " + format + ") in the folder");
    std::sort(names.begin(), names.end(), naturalLess);
    std::vector<std::string> out;
    out.reserve(names.size());
    for (const auto& n : names) out.push_back((fs::path(dir) / n).string());
    return out;
}

namespace
{
/// Calls f(lineNo, stream) for every non-blank, non-comment line.
template <class F>
void forEachDataLine(const std::string& path, const char* what, F&& f)
{
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) throw Error(path + ": " + what + " file not found");
    std::ifstream in(path);
    if (!in) throw Error(path + ": cannot open " + what + " file");
    std::string line;
    int ln = 0;
    while (std::getline(in, line))
    {
        ln++;
        const auto b = line.find_first_not_of(" \t\r");
        if (b == std::string::npos || line[b] == '#') continue;
        std::istringstream ss(line);
        f(ln, ss);
    }
}
}  // namespace

std::vector<double> readTimesFile(const std::string& path)
{
    std::vector<double> out;
    forEachDataLine(
        path, "times",
        [&](int ln, std::istringstream& ss)
        {
            double t;
            std::string extra;
            if (!(ss >> t) || (ss >> extra))
                throw Error(path + ":" + std::to_string(ln) + ": expected one time in seconds");
            if (!std::isfinite(t))
                throw Error(path + ":" + std::to_string(ln) + ": non-finite time");
            if (!out.empty() && t < out.back())
                throw Error(path + ":" + std::to_string(ln) + ": time goes backwards");
            out.push_back(t);
        });
    return out;
}

std::vector<Eigen::Isometry3d> readKittiPoses(const std::string& path)
{
    std::vector<Eigen::Isometry3d> out;
    forEachDataLine(path, "KITTI poses",
                    [&](int ln, std::istringstream& ss)
                    {
                        const std::string where = path + ":" + std::to_string(ln) + ": ";
                        double v[12];
                        for (double& x : v)
                            if (!(ss >> x))
                                throw Error(where + "expected 12 numbers (3x4 row-major [R|t])");
                        std::string extra;
                        if (ss >> extra) throw Error(where + "more than 12 values on the line");
                        for (double x : v)
                            if (!std::isfinite(x)) throw Error(where + "non-finite value");
                        Eigen::Matrix3d R;
                        R << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
                        const double orth =
                            (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
                        if (orth > 1e-3 || R.determinant() < 0)
                            throw Error(where + "rotation is not orthonormal (max |R^T R - I| = " +
                                        std::to_string(orth) + ")");
                        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
                        T.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
                        T.translation() = Eigen::Vector3d(v[3], v[7], v[11]);
                        out.push_back(T);
                    });
    return out;
}

}  // namespace locus
