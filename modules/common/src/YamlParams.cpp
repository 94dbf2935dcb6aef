// Parameter files are parsed by libyaml's event parser directly, not by
// mrpt::containers::yaml::FromText(): MRPT 2.5.8 prints its parser's syntax errors on stderr and
// returns a partial tree, and keeps one of two equal keys of a mapping silently. libyaml
// (yaml_parser_parse, the parser PyYAML's C backend uses, fuzzed by OSS-Fuzz) keeps its errors in
// the parser object (nothing is printed, no process-wide state is touched, so parses may run in
// any thread); the events are built here into the mrpt::containers::yaml tree that YamlSection
// and the loaders read, checking every mapping for duplicated keys on the way. libfyaml 0.7.12
// (what MRPT links, used here before) hung and crashed under our fuzzer (tests/reliability/
// fuzz_regressions/params/libfyaml_*).
#include <locus/common/Error.h>
#include <locus/common/YamlParams.h>
#include <yaml.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

namespace locus
{
namespace
{
using node_t = mrpt::containers::yaml::node_t;

std::string trim(const std::string& s)
{
    const auto b = s.find_first_not_of(" \t\r\n");
    if (b == std::string::npos) return {};
    const auto e = s.find_last_not_of(" \t\r\n");
    return s.substr(b, e - b + 1);
}

/// A key path as it may stand in a one-line message: control characters (a plain key folded over
/// lines, a tab) written as escapes.
std::string printable(const std::string& s)
{
    std::string out;
    out.reserve(s.size());
    for (const char c : s)
    {
        const auto u = static_cast<unsigned char>(c);
        if (c == '\n')
            out += "\\n";
        else if (c == '\t')
            out += "\\t";
        else if (u < 0x20 || u == 0x7f)
        {
            static const char* hex = "0123456789abcdef";
            out += "\\x";
            out += hex[u >> 4];
            out += hex[u & 15];
        }
        else
            out += c;
    }
    return out;
}

/// A 1-based line and column of the text (line 0: unknown).
struct TextPos
{
    int line = 0, column = 0;
};

/// "<origin>:LINE:COL" ("<origin>" alone if the position is unknown).
std::string at(const std::string& origin, const TextPos& p)
{
    if (p.line <= 0) return origin;
    return origin + ":" + std::to_string(p.line) + ":" + std::to_string(p.column);
}

TextPos posOf(const yaml_mark_t& m)
{
    return TextPos{static_cast<int>(m.line) + 1, static_cast<int>(m.column) + 1};
}

/// Deeper nesting is rejected (the tree is built recursively; libyaml itself has no limit).
constexpr int kMaxDepth = 64;

/// The events of one parse, one at a time. A syntax error throws
/// "<origin>:LINE:COL: malformed YAML: <libyaml's problem>[ (<its context>)]".
class EventStream
{
   public:
    EventStream(const std::string& text, const std::string& origin) : text_(text), origin_(origin)
    {
        if (!yaml_parser_initialize(&parser_))
            throw Error(origin + ": cannot start the YAML parser (out of memory)");
        // No encoding set: libyaml skips a UTF-8 byte order mark (checkUtf8 already rejected
        // anything that is not UTF-8).
        yaml_parser_set_input_string(&parser_, reinterpret_cast<const unsigned char*>(text.data()),
                                     text.size());
    }
    ~EventStream()
    {
        if (have_) yaml_event_delete(&event_);
        yaml_parser_delete(&parser_);
    }
    EventStream(const EventStream&) = delete;
    EventStream& operator=(const EventStream&) = delete;

    /// The next event (valid until the next call).
    const yaml_event_t& next()
    {
        if (have_) yaml_event_delete(&event_);
        have_ = false;
        if (!yaml_parser_parse(&parser_, &event_)) throwError();
        have_ = true;
        return event_;
    }
    const std::string& origin() const { return origin_; }

   private:
    [[noreturn]] void throwError() const
    {
        std::string what = parser_.problem ? parser_.problem : "syntax error";
        if (parser_.context)
        {
            const TextPos c = posOf(parser_.context_mark);
            what += std::string(" (") + parser_.context + " that starts at " +
                    std::to_string(c.line) + ":" + std::to_string(c.column) + ")";
        }
        // A reader error (a character YAML does not allow) has a byte offset, not a mark.
        const TextPos p = parser_.error == YAML_READER_ERROR ? posOfOffset(parser_.problem_offset)
                                                             : posOf(parser_.problem_mark);
        throw Error(at(origin_, p) + ": malformed YAML: " + trim(what));
    }

    /// The line and column (in characters) of a byte offset of the text.
    TextPos posOfOffset(std::size_t offset) const
    {
        TextPos p{1, 1};
        for (std::size_t i = 0; i < offset && i < text_.size(); i++)
        {
            if (text_[i] == '\n')
                p = {p.line + 1, 1};
            else if ((static_cast<unsigned char>(text_[i]) & 0xC0) != 0x80)
                p.column++;  // not a UTF-8 continuation byte
        }
        return p;
    }

    const std::string& text_;
    std::string origin_;
    yaml_parser_t parser_{};
    yaml_event_t event_{};
    bool have_ = false;
};

/// libyaml's events -> the mrpt::containers::yaml tree. Every scalar stays text (as MRPT's
/// loader does; YamlSection converts and checks it), a plain ~ / null / Null / NULL is null.
/// Throws "<origin>:LINE:COL: key 'a.b': <problem>" for a duplicated key, an empty key or value, a
/// key that is not a scalar and an alias.
class TreeBuilder
{
   public:
    explicit TreeBuilder(EventStream& events) : events_(events), origin_(events.origin()) {}

    /// The node that starts with event `e` (consumes its events up to its end).
    node_t convert(const yaml_event_t& e, const std::string& path, const TextPos& keyPos, int depth)
    {
        const TextPos pos = posOf(e.start_mark);
        switch (e.type)
        {
            case YAML_SCALAR_EVENT:
                return scalar(e, path, keyPos);
            case YAML_ALIAS_EVENT:
                fail(pos, path, "aliases (*name) are not supported in parameter files");
            case YAML_SEQUENCE_START_EVENT:
            {
                checkDepth(pos, depth);
                node_t out;
                auto& seq = out.d.emplace<mrpt::containers::yaml::sequence_t>();
                for (;;)
                {
                    const yaml_event_t& item = events_.next();
                    if (item.type == YAML_SEQUENCE_END_EVENT) break;
                    const std::string sub = path + "[" + std::to_string(seq.size()) + "]";
                    seq.push_back(convert(item, sub, posOf(item.start_mark), depth + 1));
                }
                return out;
            }
            case YAML_MAPPING_START_EVENT:
                checkDepth(pos, depth);
                return mapping(path, depth);
            default:
                break;
        }
        fail(pos, path, "unexpected YAML event");
    }

   private:
    [[noreturn]] void fail(const TextPos& p, const std::string& path,
                           const std::string& problem) const
    {
        throw Error(at(origin_, p) + ": key '" + (path.empty() ? "<top>" : printable(path)) +
                    "': " + problem);
    }

    void checkDepth(const TextPos& p, int depth) const
    {
        if (depth >= kMaxDepth)
            throw Error(at(origin_, p) + ": malformed YAML: nested deeper than " +
                        std::to_string(kMaxDepth) + " levels");
    }

    static bool isPlain(const yaml_event_t& e)
    {
        return e.data.scalar.style == YAML_PLAIN_SCALAR_STYLE;
    }
    static std::string text(const yaml_event_t& e)
    {
        return std::string(reinterpret_cast<const char*>(e.data.scalar.value),
                           e.data.scalar.length);
    }

    node_t scalar(const yaml_event_t& e, const std::string& path, const TextPos& keyPos) const
    {
        const std::string s = text(e);
        node_t out;
        if (isPlain(e) && s.empty())  // nothing at all after the key, e.g. "a:" (not "a: ~")
        {
            if (path.empty()) return out;  // an empty document
            fail(keyPos, path, "no value (write ~ for the default)");
        }
        // tag:yaml.org,2002:null (only plain: a quoted 'null' is the text null).
        if (isPlain(e) && (s == "~" || s == "null" || s == "Null" || s == "NULL"))
            out.d.emplace<mrpt::containers::yaml::scalar_t>();
        else
            out = node_t(s);
        setMarks(out, posOf(e.start_mark));
        return out;
    }

    static void setMarks(node_t& n, const TextPos& p)
    {
        n.marks.line = p.line - 1;  // MRPT's marks are 0-based
        n.marks.column = p.column - 1;
    }

    node_t mapping(const std::string& path, int depth)
    {
        node_t out;
        auto& map = out.d.emplace<mrpt::containers::yaml::map_t>();
        std::map<std::string, TextPos> seen;  // key -> where it first appeared
        for (;;)
        {
            const yaml_event_t& key = events_.next();
            if (key.type == YAML_MAPPING_END_EVENT) break;
            const TextPos kp = posOf(key.start_mark);
            if (key.type == YAML_ALIAS_EVENT)
                fail(kp, path, "aliases (*name) are not supported in parameter files");
            if (key.type != YAML_SCALAR_EVENT)
                fail(kp, path,
                     std::string("a mapping key must be a scalar, not a ") +
                         (key.type == YAML_SEQUENCE_START_EVENT ? "sequence" : "map"));
            const std::string name = text(key);
            if (name.empty() && isPlain(key)) fail(kp, path, "a mapping key is empty");
            const std::string sub = path.empty() ? name : path + "." + name;
            const auto [first, fresh] = seen.emplace(name, kp);
            if (!fresh)
                fail(kp, sub,
                     "duplicated key (line " + std::to_string(first->second.line) +
                         " and again line " + std::to_string(kp.line) + ")");
            node_t k(name);
            setMarks(k, kp);
            node_t value = convert(events_.next(), sub, kp, depth + 1);
            map.emplace(std::move(k), std::move(value));
        }
        return out;
    }

    EventStream& events_;
    const std::string& origin_;
};

/// Throws "<origin>:LINE:COL: malformed YAML: invalid UTF-8" at the first byte that does not
/// start a well-formed UTF-8 sequence (RFC 3629, table 3-7 of the Unicode standard: no overlong
/// forms, no surrogates, nothing above U+10FFFF). The position is the
/// byte's own (libyaml reports the offset of the whole stream; libfyaml 0.7.12, used before, looped
/// forever on a surrogate inside an unknown directive).
void checkUtf8(const std::string& text, const std::string& origin)
{
    int line = 1, column = 1;
    for (std::size_t i = 0; i < text.size(); column++)
    {
        const auto byte = [&](std::size_t k)
        { return i + k < text.size() ? static_cast<unsigned char>(text[i + k]) : 0; };
        const unsigned char c = byte(0);
        const std::size_t n = c < 0x80                 ? 1
                              : c >= 0xC2 && c <= 0xDF ? 2
                              : c >= 0xE0 && c <= 0xEF ? 3
                              : c >= 0xF0 && c <= 0xF4 ? 4
                                                       : 0;
        // The second byte's range depends on the first: E0 A0..BF (no overlong), ED 80..9F (no
        // surrogates), F0 90..BF (no overlong), F4 80..8F (<= U+10FFFF); else 80..BF.
        const unsigned char lo = c == 0xE0 ? 0xA0 : c == 0xF0 ? 0x90 : 0x80;
        const unsigned char hi = c == 0xED ? 0x9F : c == 0xF4 ? 0x8F : 0xBF;
        bool ok = n > 0 && i + n <= text.size() && (n == 1 || (byte(1) >= lo && byte(1) <= hi));
        for (std::size_t k = 2; ok && k < n; k++) ok = (byte(k) & 0xC0) == 0x80;
        if (!ok) throw Error(at(origin, {line, column}) + ": malformed YAML: invalid UTF-8");
        if (c == '\n')
        {
            line++;
            column = 0;
        }
        i += n;
    }
}

}  // namespace

mrpt::containers::yaml parseYamlText(const std::string& text, const std::string& origin)
{
    checkUtf8(text, origin);
    EventStream events(text, origin);
    mrpt::containers::yaml y;
    if (events.next().type != YAML_STREAM_START_EVENT)
        throw Error(origin + ": malformed YAML: no stream start");
    const yaml_event_t* e = &events.next();
    if (e->type == YAML_STREAM_END_EVENT) return y;  // no document at all: empty or comments only
    if (e->type != YAML_DOCUMENT_START_EVENT)
        throw Error(at(origin, posOf(e->start_mark)) + ": malformed YAML: no document start");
    TreeBuilder builder(events);
    y.node() = builder.convert(events.next(), "", {}, 0);
    if (events.next().type != YAML_DOCUMENT_END_EVENT)
        throw Error(origin + ": malformed YAML: no document end");
    // MRPT's loader read the first document of "a: 1 --- b: 2" and dropped the rest silently.
    e = &events.next();
    if (e->type == YAML_DOCUMENT_START_EVENT)
        throw Error(at(origin, posOf(e->start_mark)) +
                    ": malformed YAML: a second document ('---'): a parameter file holds one");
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
        throw Error(origin_ + ": '" + (path_.empty() ? "<top>" : printable(path_)) +
                    "' must be a map");
}

std::string YamlSection::where(const std::string& key) const
{
    return origin_ + ": key '" + printable(path_.empty() ? key : path_ + "." + key) + "'";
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
            throw Error(where(key) + ": expected a number, got '" + printable(s) + "'");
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
            throw Error(where(key) + ": expected an integer, got '" + printable(s) + "'");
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
    throw Error(where(key) + ": expected true or false, got '" + printable(s) + "'");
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
    throw Error(where(key) + ": value '" + printable(value) + "' is not one of {" + allowed + "}");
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
