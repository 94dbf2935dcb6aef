// Parameter files are parsed by libfyaml directly (the library MRPT's yaml uses), not by
// mrpt::containers::yaml::FromText(): MRPT 2.5.8 prints libfyaml's syntax errors on stderr and
// returns a partial tree, and keeps one of two equal keys of a mapping silently. Here libfyaml's
// diagnostics go to a diag object owned by the parse (nothing is printed, no process-wide state is
// touched, so parses may run in any thread), and the document is converted into the
// mrpt::containers::yaml tree that YamlSection and the loaders read, checking every mapping for
// duplicated keys on the way.
#include <libfyaml.h>
#include <locus/common/Error.h>
#include <locus/common/YamlParams.h>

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

TextPos posOf(const fy_mark* m)
{
    return m ? TextPos{m->line + 1, m->column + 1} : TextPos{};
}

/// Where a node starts: a scalar's own token, a collection's first scalar (libfyaml 0.7 keeps no
/// marks on collections); unknown for an empty value.
TextPos posOf(fy_node* n)
{
    if (!n) return {};
    if (fy_node_get_type(n) == FYNT_SCALAR)
    {
        fy_token* t = fy_node_get_scalar_token(n);
        return t ? posOf(fy_token_start_mark(t)) : TextPos{};
    }
    void* it = nullptr;
    if (fy_node_get_type(n) == FYNT_SEQUENCE)
    {
        while (fy_node* item = fy_node_sequence_iterate(n, &it))
            if (const TextPos p = posOf(item); p.line > 0) return p;
        return {};
    }
    while (fy_node_pair* kv = fy_node_mapping_iterate(n, &it))
        for (fy_node* part : {fy_node_pair_key(kv), fy_node_pair_value(kv)})
            if (const TextPos p = posOf(part); p.line > 0) return p;
    return {};
}

/// libfyaml's diagnostics of one parse, collected here: libfyaml never prints them anywhere.
class ParseDiagnostics
{
   public:
    ParseDiagnostics()
    {
        fy_diag_cfg cfg;
        fy_diag_cfg_default(&cfg);  // (its default output is stderr: replaced below)
        cfg.fp = nullptr;
        cfg.output_fn = &ParseDiagnostics::keepOutput;
        cfg.user = &printed_;
        cfg.colorize = false;
        diag_ = fy_diag_create(&cfg);
        if (diag_) fy_diag_set_collect_errors(diag_, true);
    }
    ~ParseDiagnostics()
    {
        if (diag_) fy_diag_destroy(diag_);
    }
    ParseDiagnostics(const ParseDiagnostics&) = delete;
    ParseDiagnostics& operator=(const ParseDiagnostics&) = delete;

    fy_diag* get() const { return diag_; }

    /// Throws "<origin>:LINE:COL: malformed YAML: <libfyaml's message>" for the first error
    /// libfyaml reported, if any.
    void throwFirstError(const std::string& origin) const
    {
        void* it = nullptr;
        while (const fy_diag_error* e = fy_diag_errors_iterate(diag_, &it))
            if (e->type >= FYET_ERROR)
                throw Error(at(origin, TextPos{e->line, e->column}) +
                            ": malformed YAML: " + oneLine(e->msg ? e->msg : "syntax error"));
        // Not collected (collection covers the parser's errors; this is a safety net).
        if (const auto p = printed_.find("error:"); p != std::string::npos)
            throw Error(origin + ": malformed YAML: " + oneLine(printed_.substr(p + 6)));
    }

   private:
    static void keepOutput(fy_diag*, void* user, const char* buf, size_t len)
    {
        static_cast<std::string*>(user)->append(buf, len);
    }
    static std::string oneLine(const std::string& s) { return trim(s.substr(0, s.find('\n'))); }

    std::string printed_;
    fy_diag* diag_ = nullptr;
};

/// libfyaml's document -> the mrpt::containers::yaml tree. Every scalar stays text (as MRPT's
/// loader does; YamlSection converts and checks it), a plain ~ / null / Null / NULL is null.
/// Throws "<origin>:LINE:COL: key 'a.b': <problem>" for a duplicated key, an empty key or value, a
/// key that is not a scalar and an alias.
class TreeBuilder
{
   public:
    explicit TreeBuilder(const std::string& origin) : origin_(origin) {}

    node_t convert(fy_node* n, const std::string& path, const TextPos& keyPos) const
    {
        if (fy_node_is_null(n))  // nothing at all after the key, e.g. "a:" (not "a: ~")
        {
            if (path.empty()) return {};  // an empty document
            fail(keyPos, path, "no value (write ~ for the default)");
        }
        switch (fy_node_get_type(n))
        {
            case FYNT_SCALAR:
                return scalar(n, path);
            case FYNT_SEQUENCE:
            {
                node_t out;
                auto& seq = out.d.emplace<mrpt::containers::yaml::sequence_t>();
                void* it = nullptr;
                while (fy_node* item = fy_node_sequence_iterate(n, &it))
                    seq.push_back(convert(item, path + "[" + std::to_string(seq.size()) + "]", {}));
                return out;
            }
            case FYNT_MAPPING:
                return mapping(n, path);
        }
        fail(posOf(n), path, "unknown YAML node type");
    }

   private:
    [[noreturn]] void fail(const TextPos& p, const std::string& path,
                           const std::string& problem) const
    {
        throw Error(at(origin_, p) + ": key '" + (path.empty() ? "<top>" : printable(path)) +
                    "': " + problem);
    }

    /// A scalar's text (unquoted, escapes and folding applied).
    std::string text(fy_node* n, const std::string& path) const
    {
        if (fy_node_get_style(n) == FYNS_ALIAS)
            fail(posOf(n), path, "aliases (*name) are not supported in parameter files");
        size_t len = 0;
        const char* s = fy_node_get_scalar(n, &len);
        return s ? std::string(s, len) : std::string();
    }

    node_t scalar(fy_node* n, const std::string& path) const
    {
        const std::string s = text(n, path);
        node_t out;
        // tag:yaml.org,2002:null (only plain: a quoted 'null' is the text null).
        if (fy_node_get_style(n) == FYNS_PLAIN &&
            (s == "~" || s == "null" || s == "Null" || s == "NULL"))
            out.d.emplace<mrpt::containers::yaml::scalar_t>();
        else
            out = node_t(s);
        setMarks(out, posOf(n));
        return out;
    }

    static void setMarks(node_t& n, const TextPos& p)
    {
        n.marks.line = p.line - 1;  // MRPT's marks are 0-based
        n.marks.column = p.column - 1;
    }

    node_t mapping(fy_node* n, const std::string& path) const
    {
        node_t out;
        auto& map = out.d.emplace<mrpt::containers::yaml::map_t>();
        std::map<std::string, TextPos> seen;  // key -> where it first appeared
        void* it = nullptr;
        while (fy_node_pair* kv = fy_node_mapping_iterate(n, &it))
        {
            fy_node* key = fy_node_pair_key(kv);
            fy_node* value = fy_node_pair_value(kv);
            if (fy_node_is_null(key)) fail(posOf(value), path, "a mapping key is empty");
            if (fy_node_get_type(key) != FYNT_SCALAR)
                fail(posOf(key), path,
                     std::string("a mapping key must be a scalar, not a ") +
                         (fy_node_get_type(key) == FYNT_SEQUENCE ? "sequence" : "map"));
            const std::string name = text(key, path);
            const TextPos kp = posOf(key);
            const std::string sub = path.empty() ? name : path + "." + name;
            const auto [first, fresh] = seen.emplace(name, kp);
            if (!fresh)
                fail(kp, sub,
                     "duplicated key (line " + std::to_string(first->second.line) +
                         " and again line " + std::to_string(kp.line) + ")");
            node_t k(name);
            setMarks(k, kp);
            map.emplace(std::move(k), convert(value, sub, kp));
        }
        return out;
    }

    const std::string& origin_;
};

/// Throws "<origin>:LINE:COL: malformed YAML: invalid UTF-8" at the first byte that does not
/// start a well-formed UTF-8 sequence (libfyaml 0.7.12 reads "a: \xb1" as "a:" without a value).
void checkUtf8(const std::string& text, const std::string& origin)
{
    int line = 1, column = 1;
    for (std::size_t i = 0; i < text.size(); column++)
    {
        const auto c = static_cast<unsigned char>(text[i]);
        const std::size_t n = c < 0x80                 ? 1
                              : c >= 0xC2 && c <= 0xDF ? 2
                              : c >= 0xE0 && c <= 0xEF ? 3
                              : c >= 0xF0 && c <= 0xF4 ? 4
                                                       : 0;
        bool ok = n > 0 && i + n <= text.size();
        for (std::size_t k = 1; ok && k < n; k++)
            ok = (static_cast<unsigned char>(text[i + k]) & 0xC0) == 0x80;
        if (!ok) throw Error(at(origin, {line, column}) + ": malformed YAML: invalid UTF-8");
        if (c == '\n')
        {
            line++;
            column = 0;
        }
        i += n;
    }
}

struct ParserDeleter
{
    void operator()(fy_parser* p) const { fy_parser_destroy(p); }
};
struct DocumentDeleter
{
    fy_parser* parser;
    void operator()(fy_document* d) const { fy_parse_document_destroy(parser, d); }
};
using Document = std::unique_ptr<fy_document, DocumentDeleter>;
}  // namespace

mrpt::containers::yaml parseYamlText(const std::string& text, const std::string& origin)
{
    checkUtf8(text, origin);
    ParseDiagnostics diag;
    if (!diag.get()) throw Error(origin + ": cannot create the YAML parser diagnostics");
    fy_parse_cfg cfg{};
    cfg.search_path = "";
    // Duplicated keys are allowed through libfyaml (which would reject them naming neither the key
    // nor its first line) and rejected by TreeBuilder with both lines. Aliases are not resolved
    // (TreeBuilder rejects them).
    cfg.flags = static_cast<fy_parse_cfg_flags>(FYPCF_QUIET | FYPCF_ALLOW_DUPLICATE_KEYS);
    cfg.diag = diag.get();
    std::unique_ptr<fy_parser, ParserDeleter> parser(fy_parser_create(&cfg));
    if (!parser || fy_parser_set_string(parser.get(), text.data(), text.size()) != 0)
        throw Error(origin + ": cannot start the YAML parser");
    const DocumentDeleter destroy{parser.get()};
    const Document doc(fy_parse_load_document(parser.get()), destroy);
    diag.throwFirstError(origin);
    mrpt::containers::yaml y;
    if (!doc) return y;  // no document at all: empty or comments only
    // MRPT's loader read the first document of "a: 1 --- b: 2" and dropped the rest silently.
    const Document second(fy_parse_load_document(parser.get()), destroy);
    diag.throwFirstError(origin);
    if (second)
        throw Error(at(origin, posOf(fy_document_state_start_mark(
                                   fy_document_get_document_state(second.get())))) +
                    ": malformed YAML: a second document ('---'): a parameter file holds one");
    y.node() = TreeBuilder(origin).convert(fy_document_root(doc.get()), "", {});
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
