#include <locus/common/Error.h>
#include <locus/common/YamlParams.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace locus
{
namespace
{
std::string trim(const std::string& s)
{
    const auto b = s.find_first_not_of(" \t\r\n");
    if (b == std::string::npos) return {};
    const auto e = s.find_last_not_of(" \t\r\n");
    return s.substr(b, e - b + 1);
}
}  // namespace

mrpt::containers::yaml parseYamlText(const std::string& text, const std::string& origin)
{
    // MRPT merges duplicated keys silently: catch them on the text first.
    checkYamlDuplicateKeys(text, origin);
    // MRPT 2.5.8 workaround: yaml::FromText() does not report libfyaml syntax errors (it prints
    // them on stderr and returns a partial tree). We capture stderr during the parse and turn any
    // libfyaml "error:" line into a locus::Error naming the file.
    std::fflush(stderr);
    FILE* capture = std::tmpfile();
    const int savedErr = dup(fileno(stderr));
    if (capture && savedErr >= 0) dup2(fileno(capture), fileno(stderr));
    mrpt::containers::yaml y;
    std::string exceptionMsg;
    try
    {
        y = mrpt::containers::yaml::FromText(text);
    }
    catch (const std::exception& e)
    {
        exceptionMsg = e.what();
    }
    std::fflush(stderr);
    std::string captured;
    if (capture && savedErr >= 0)
    {
        dup2(savedErr, fileno(stderr));
        std::rewind(capture);
        char buf[512];
        size_t n;
        while ((n = std::fread(buf, 1, sizeof(buf), capture)) > 0) captured.append(buf, n);
    }
    if (savedErr >= 0) close(savedErr);
    if (capture) std::fclose(capture);

    const auto errPos = captured.find("error:");
    if (errPos != std::string::npos)
    {
        // libfyaml prints "<memory-...>:LINE:COL: error: MESSAGE"; keep line, column and message.
        const auto lineEnd = captured.find('\n', errPos);
        std::string msg = trim(captured.substr(errPos + 6, lineEnd - errPos - 6));
        std::string loc;
        const auto head = captured.rfind('>', errPos);
        if (head != std::string::npos) loc = trim(captured.substr(head + 2, errPos - head - 3));
        throw Error(origin + (loc.empty() ? "" : ":" + loc) + ": malformed YAML: " + msg);
    }
    if (!exceptionMsg.empty())
    {
        const auto nl = exceptionMsg.find("Message:");
        std::string m = nl == std::string::npos ? exceptionMsg : exceptionMsg.substr(nl + 8);
        m = trim(m.substr(0, m.find('\n')));
        throw Error(origin + ": malformed YAML: " + m);
    }
    return y;
}

mrpt::containers::yaml loadYamlFile(const std::string& path)
{
    std::ifstream f(path);
    if (!f) throw Error(path + ": cannot open parameter file");
    std::stringstream ss;
    ss << f.rdbuf();
    auto y = parseYamlText(ss.str(), path);
    if (!y.isNullNode() && !y.isMap())
        throw Error(path + ": expected a YAML map of parameters at the top level");
    return y;
}

YamlSection::YamlSection(const mrpt::containers::yaml& node, std::string origin, std::string path)
    : node_(node), origin_(std::move(origin)), path_(std::move(path))
{
    if (!node_.isNullNode() && !node_.isMap())
        throw Error(origin_ + ": '" + (path_.empty() ? "<top>" : path_) + "' must be a map");
}

std::string YamlSection::where(const std::string& key) const
{
    return origin_ + ": key '" + (path_.empty() ? key : path_ + "." + key) + "'";
}

bool YamlSection::has(const std::string& key) const
{
    return node_.isMap() && node_.has(key);
}

const mrpt::containers::yaml::node_t* YamlSection::find(const std::string& key)
{
    used_.insert(key);
    if (!node_.isMap()) return nullptr;
    for (const auto& kv : node_.asMap())
        if (kv.first.isScalar() && std::string(kv.first.internalAsStr()) == key) return &kv.second;
    return nullptr;
}

std::string YamlSection::scalarText(const std::string& key,
                                    const mrpt::containers::yaml::node_t& n) const
{
    if (!n.isScalar()) throw Error(where(key) + ": expected a scalar value, got a " + n.typeName());
    try
    {
        return trim(n.as<std::string>());
    }
    catch (const std::exception&)
    {
        throw Error(where(key) + ": value is not readable as text");
    }
}

double YamlSection::getDouble(const std::string& key, double def, double min, double max)
{
    const auto* n = find(key);
    double v = def;
    if (n && !n->isNullNode())
    {
        const std::string s = scalarText(key, *n);
        char* end = nullptr;
        errno = 0;
        v = std::strtod(s.c_str(), &end);
        if (s.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
            throw Error(where(key) + ": expected a number, got '" + s + "'");
    }
    if (v < min || v > max)
    {
        std::ostringstream os;
        os << where(key) << ": value " << v << " is out of range [" << min << ", " << max << "]";
        throw Error(os.str());
    }
    return v;
}

int YamlSection::getInt(const std::string& key, int def, int min, int max)
{
    const auto* n = find(key);
    long v = def;
    if (n && !n->isNullNode())
    {
        const std::string s = scalarText(key, *n);
        char* end = nullptr;
        errno = 0;
        v = std::strtol(s.c_str(), &end, 10);
        if (s.empty() || *end != '\0' || errno == ERANGE)
            throw Error(where(key) + ": expected an integer, got '" + s + "'");
    }
    if (v < min || v > max)
        throw Error(where(key) + ": value " + std::to_string(v) + " is out of range [" +
                    std::to_string(min) + ", " + std::to_string(max) + "]");
    return static_cast<int>(v);
}

bool YamlSection::getBool(const std::string& key, bool def)
{
    const auto* n = find(key);
    if (!n || n->isNullNode()) return def;
    const std::string s = scalarText(key, *n);
    if (s == "true" || s == "True" || s == "TRUE") return true;
    if (s == "false" || s == "False" || s == "FALSE") return false;
    throw Error(where(key) + ": expected true or false, got '" + s + "'");
}

std::string YamlSection::getString(const std::string& key, const std::string& def)
{
    const auto* n = find(key);
    if (!n || n->isNullNode()) return def;
    return scalarText(key, *n);
}

std::string YamlSection::getEnum(const std::string& key, const std::string& def,
                                 std::initializer_list<const char*> allowed)
{
    const std::string v = getString(key, def);
    std::string list;
    for (const char* a : allowed)
    {
        if (v == a) return v;
        list += (list.empty() ? "" : ", ") + std::string(a);
    }
    throwNotOneOf(key, v, list);
}

void YamlSection::throwNotOneOf(const std::string& key, const std::string& value,
                                const std::string& allowed) const
{
    throw Error(where(key) + ": value '" + value + "' is not one of {" + allowed + "}");
}

YamlSection YamlSection::section(const std::string& key)
{
    const auto* n = find(key);
    const std::string sub = path_.empty() ? key : path_ + "." + key;
    if (!n || n->isNullNode()) return YamlSection(mrpt::containers::yaml(), origin_, sub);
    if (!n->isMap()) throw Error(where(key) + ": expected a map, got a " + n->typeName());
    mrpt::containers::yaml y;
    y.node() = *n;
    return YamlSection(y, origin_, sub);
}

void YamlSection::finish() const
{
    if (!node_.isMap()) return;
    for (const auto& kv : node_.asMap())
    {
        const std::string k = kv.first.isScalar() ? std::string(kv.first.internalAsStr()) : "?";
        if (!used_.count(k))
        {
            std::string known;
            for (const auto& u : used_) known += (known.empty() ? "" : ", ") + u;
            throw Error(where(k) + ": unknown key (known keys here: " + known + ")");
        }
    }
}

}  // namespace locus
