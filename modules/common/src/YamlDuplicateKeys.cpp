// Duplicate-key detection on YAML text, before MRPT parses it: MRPT 2.5.8's yaml::FromText()
// silently keeps one of two equal keys of a mapping, so "n_desired: 500 ... n_desired: 3000" in
// a parameter file would be a guess, not an error.
//
// This is a scanner of the YAML structure, not a parser: it follows block mappings by their
// indentation (a key at a deeper column opens a child mapping of the previous key, a key at a
// shallower column closes mappings), block sequences ("- " opens a new mapping for every item),
// flow collections ({a: 1, b: [1, 2]}, which may span lines) and skips what cannot hold keys:
// comments, quoted scalars (also multi-line), block scalars (| and >) and directives. Malformed
// text is left to MRPT/libfyaml to report.
#include <locus/common/Error.h>
#include <locus/common/YamlParams.h>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

namespace locus
{
namespace
{
bool isBlank(char c)
{
    return c == ' ' || c == '\t' || c == '\r';
}
bool isFlowIndicator(char c)
{
    return c == ',' || c == '[' || c == ']' || c == '{' || c == '}';
}

std::string join(const std::string& parent, const std::string& key)
{
    if (parent.empty()) return key;
    if (key.empty()) return parent;
    return parent + "." + key;
}

class DuplicateKeyScanner
{
   public:
    DuplicateKeyScanner(const std::string& text, const std::string& origin)
        : t_(text), origin_(origin)
    {
        lineStarts_.push_back(0);
        for (std::size_t i = 0; i < t_.size(); i++)
            if (t_[i] == '\n') lineStarts_.push_back(i + 1);
    }

    void run()
    {
        std::size_t pos = 0;
        if (t_.compare(0, 3, "\xEF\xBB\xBF") == 0) pos = 3;  // UTF-8 byte order mark
        while (pos < t_.size()) pos = line(pos);
    }

   private:
    /// An open block mapping (or a block sequence item: a mapping may start in it).
    struct Frame
    {
        std::size_t indent = 0;
        bool item = false;  ///< "- " sequence item
        std::string path;
        std::map<std::string, std::size_t> keys;  ///< key -> line (1-based)
        std::string lastKey;
        std::map<std::string, std::size_t> sequenceItems;  ///< items seen per child key
    };

    std::size_t lineOf(std::size_t offset) const
    {
        return static_cast<std::size_t>(
            std::upper_bound(lineStarts_.begin(), lineStarts_.end(), offset) - lineStarts_.begin());
    }
    std::size_t lineEnd(std::size_t pos) const
    {
        const auto e = t_.find('\n', pos);
        return e == std::string::npos ? t_.size() : e;
    }
    std::size_t nextLine(std::size_t pos) const
    {
        const std::size_t e = lineEnd(pos);
        return e < t_.size() ? e + 1 : t_.size();
    }
    std::size_t skipBlanks(std::size_t p, std::size_t end) const
    {
        while (p < end && isBlank(t_[p])) p++;
        return p;
    }
    /// Comment start: '#' at the start of the content or after a blank.
    bool isComment(std::size_t p, std::size_t lineStart) const
    {
        return p < t_.size() && t_[p] == '#' && (p == lineStart || isBlank(t_[p - 1]));
    }

    void duplicate(const std::string& path, std::size_t firstLine, std::size_t line) const
    {
        throw Error(origin_ + ": key '" + path + "': duplicated key (line " +
                    std::to_string(firstLine) + " and again line " + std::to_string(line) + ")");
    }
    void addKey(std::map<std::string, std::size_t>& keys, const std::string& path,
                const std::string& key, std::size_t line) const
    {
        const auto [it, inserted] = keys.emplace(key, line);
        if (!inserted) duplicate(join(path, key), it->second, line);
    }

    /// A quoted scalar starting at p (quote char at p): returns the offset after the closing
    /// quote (t_.size() if unclosed) and its content (escapes kept, '' unescaped).
    std::size_t quoted(std::size_t p, std::string* content) const
    {
        const char q = t_[p];
        for (std::size_t i = p + 1; i < t_.size(); i++)
        {
            const char c = t_[i];
            if (q == '"' && c == '\\')
            {
                if (content && i + 1 < t_.size()) *content += t_.substr(i, 2);
                i++;
                continue;
            }
            if (c == q)
            {
                if (q == '\'' && i + 1 < t_.size() && t_[i + 1] == '\'')
                {
                    if (content) *content += '\'';
                    i++;
                    continue;
                }
                return i + 1;
            }
            if (content) *content += c;
        }
        return t_.size();
    }

    /// Pops the frames that a node at column `col` closes.
    void popTo(std::size_t col)
    {
        while (!stack_.empty() &&
               (stack_.back().indent > col || (stack_.back().item && stack_.back().indent >= col)))
            stack_.pop_back();
    }

    /// The path of a child node of the top frame (its last key, or the item itself).
    std::string childPath() const
    {
        if (stack_.empty()) return "";
        const Frame& f = stack_.back();
        return f.item ? f.path : join(f.path, f.lastKey);
    }

    /// One line starting at `start` (in block context); returns the start of the next line to
    /// look at.
    std::size_t line(std::size_t start)
    {
        const std::size_t end = lineEnd(start);
        std::size_t p = start;
        while (p < end && t_[p] == ' ') p++;
        const std::size_t indent = p - start;
        if (blockScalar_)
        {
            // Block scalar content: blank lines and lines indented deeper than its parent.
            if (skipBlanks(p, end) == end || indent > blockParent_) return nextLine(start);
            blockScalar_ = false;
        }
        p = skipBlanks(p, end);
        if (p == end || isComment(p, start)) return nextLine(start);
        if (indent == 0 && (t_.compare(p, 3, "---") == 0 || t_.compare(p, 3, "...") == 0) &&
            (p + 3 == end || isBlank(t_[p + 3])))
        {
            stack_.clear();  // a new document
            return nextLine(start);
        }
        if (indent == 0 && t_[p] == '%') return nextLine(start);  // directive

        // Block sequence items: every "- " opens a new node (a new mapping).
        while (p < end && t_[p] == '-' && (p + 1 == end || isBlank(t_[p + 1])))
        {
            const std::size_t col = p - start;
            popTo(col);
            Frame item;
            item.indent = col;
            item.item = true;
            std::size_t n = 0;
            if (stack_.empty())
                n = rootItems_++;
            else
            {
                Frame& parent = stack_.back();
                n = parent.sequenceItems[parent.item ? std::string() : parent.lastKey]++;
            }
            item.path = childPath() + "[" + std::to_string(n) + "]";
            stack_.push_back(std::move(item));
            p = skipBlanks(p + 1, end);
        }
        if (p == end || isComment(p, start)) return nextLine(start);
        const std::size_t col = p - start;
        return node(start, end, p, col);
    }

    /// The content of a block line from p (column col): a key and its value, or a value.
    std::size_t node(std::size_t start, std::size_t end, std::size_t p, std::size_t col)
    {
        // Node properties (anchor, tag) before a key or a value.
        while (p < end && (t_[p] == '&' || t_[p] == '!'))
        {
            while (p < end && !isBlank(t_[p])) p++;
            p = skipBlanks(p, end);
        }
        if (p == end || isComment(p, start)) return nextLine(start);
        const char c = t_[p];
        if (c == '[' || c == '{') return flow(p, childPath());
        if (c == '|' || c == '>')
        {
            blockScalar_ = true;
            blockParent_ = stack_.empty() ? 0 : stack_.back().indent;
            return nextLine(start);
        }
        if (c == '?' && (p + 1 == end || isBlank(t_[p + 1])))
            return nextLine(start);  // complex key: not used in parameter files

        // The key: a quoted or plain scalar followed by ':' and a blank or the end of the line.
        std::string key;
        std::size_t q = p;
        if (c == '"' || c == '\'')
        {
            q = quoted(p, &key);
            if (q > end) return q < t_.size() ? nextLine(q) : t_.size();  // multi-line scalar
            q = skipBlanks(q, end);
            if (!(q < end && t_[q] == ':' && (q + 1 == end || isBlank(t_[q + 1]))))
                return nextLine(start);  // a quoted value, not a key
        }
        else
        {
            while (q < end && !(t_[q] == ':' && (q + 1 == end || isBlank(t_[q + 1]))) &&
                   !isComment(q, start))
                q++;
            if (q == end || t_[q] != ':') return nextLine(start);  // a plain value
            std::size_t e = q;
            while (e > p && isBlank(t_[e - 1])) e--;
            key = t_.substr(p, e - p);
        }

        // Register the key in the mapping at this column (a new child mapping if deeper).
        popTo(col);
        if (stack_.empty() || stack_.back().indent < col ||
            (stack_.back().item && stack_.back().indent <= col))
        {
            Frame m;
            m.indent = col;
            m.path = childPath();
            stack_.push_back(std::move(m));
        }
        Frame& f = stack_.back();
        addKey(f.keys, f.path, key, lineOf(p));
        f.lastKey = key;

        // The value on the same line.
        std::size_t v = skipBlanks(q + 1, end);
        while (v < end && (t_[v] == '&' || t_[v] == '!'))
        {
            while (v < end && !isBlank(t_[v])) v++;
            v = skipBlanks(v, end);
        }
        if (v == end || isComment(v, start)) return nextLine(start);
        const char vc = t_[v];
        if (vc == '[' || vc == '{') return flow(v, join(f.path, key));
        if (vc == '|' || vc == '>')
        {
            blockScalar_ = true;
            blockParent_ = col;
            return nextLine(start);
        }
        if (vc == '"' || vc == '\'')
        {
            const std::size_t e = quoted(v, nullptr);
            return e < t_.size() ? nextLine(e > 0 ? e - 1 : e) : t_.size();
        }
        return nextLine(start);
    }

    /// A flow collection starting at p ('[' or '{'), possibly over several lines; its keys are
    /// checked per mapping. Returns the start of the line after the one where it ends.
    std::size_t flow(std::size_t p, const std::string& basePath)
    {
        struct Ctx
        {
            bool map;
            std::string path;
            std::map<std::string, std::size_t> keys;
            std::size_t items = 0;
            std::string lastKey;
        };
        std::vector<Ctx> ctx;
        auto childOf = [&]() -> std::string
        {
            if (ctx.empty()) return basePath;
            const Ctx& c = ctx.back();
            return c.map ? join(c.path, c.lastKey) : c.path + "[" + std::to_string(c.items) + "]";
        };
        std::size_t i = p;
        while (i < t_.size())
        {
            const char c = t_[i];
            if (c == '{' || c == '[')
            {
                ctx.push_back({c == '{', childOf(), {}, 0, {}});
                i++;
            }
            else if (c == '}' || c == ']')
            {
                ctx.pop_back();
                i++;
                if (ctx.empty()) return nextLine(i - 1);
            }
            else if (c == ',')
            {
                if (!ctx.back().map) ctx.back().items++;
                i++;
            }
            else if (isBlank(c) || c == '\n')
                i++;
            else if (c == '#' && (i == 0 || isBlank(t_[i - 1]) || t_[i - 1] == '\n'))
                i = lineEnd(i);
            else
            {
                // A scalar: quoted or plain; a key when followed by ':'.
                std::string s;
                std::size_t e = i;
                bool quotedScalar = false;
                if (c == '"' || c == '\'')
                {
                    e = quoted(i, &s);
                    quotedScalar = true;
                }
                else
                {
                    while (e < t_.size() && t_[e] != '\n' && !isFlowIndicator(t_[e]) &&
                           !(t_[e] == ':' && (e + 1 == t_.size() || isBlank(t_[e + 1]) ||
                                              t_[e + 1] == '\n' || isFlowIndicator(t_[e + 1]))) &&
                           !(t_[e] == '#' && isBlank(t_[e - 1])))
                        e++;
                    std::size_t b = e;
                    while (b > i && isBlank(t_[b - 1])) b--;
                    s = t_.substr(i, b - i);
                    if (e == i) e++;  // a lone ':' or similar: step over it
                }
                std::size_t k = e;
                while (k < t_.size() && (isBlank(t_[k]) || (quotedScalar && t_[k] == '\n'))) k++;
                if (k < t_.size() && t_[k] == ':' && ctx.back().map)
                {
                    Ctx& m = ctx.back();
                    addKey(m.keys, m.path, s, lineOf(i));
                    m.lastKey = s;
                    e = k + 1;
                }
                i = e;
            }
        }
        return t_.size();  // unclosed: MRPT reports the syntax error
    }

    const std::string& t_;
    const std::string& origin_;
    std::vector<std::size_t> lineStarts_;
    std::vector<Frame> stack_;
    std::size_t rootItems_ = 0;
    bool blockScalar_ = false;
    std::size_t blockParent_ = 0;
};
}  // namespace

void checkYamlDuplicateKeys(const std::string& text, const std::string& origin)
{
    DuplicateKeyScanner(text, origin).run();
}

}  // namespace locus
