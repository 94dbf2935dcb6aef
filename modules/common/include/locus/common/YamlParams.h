#pragma once
#include <locus/common/EnumNames.h>
#include <mrpt/containers/yaml.h>

#include <initializer_list>
#include <set>
#include <string>

namespace locus
{
/// Loads a YAML file; throws locus::Error naming the file when it is missing, unreadable or
/// malformed, or when its top level is not a map.
mrpt::containers::yaml loadYamlFile(const std::string& path);
/// Parses YAML text with libyaml into the tree YamlSection reads (every scalar as text, a plain
/// ~ / null as null); `origin` names the source in error messages. Thread-safe, prints nothing.
/// Throws locus::Error, one line:
///  - "<origin>:LINE:COL: malformed YAML: <libyaml's problem> (<its context>)" for a syntax error,
///  and for a
///    second document in the text;
///  - "<origin>:LINE:COL: key 'a.b.c': duplicated key (line N and again line M)" when a mapping
///    holds the same key twice (also spelled differently: "a" and a; sequence items are indexed,
///    "sensors[1].label");
///  - "<origin>:LINE:COL: key 'a.b': <problem>" for a key without any value ("a:"; "a: ~" is
///    null), an empty or non-scalar mapping key and an alias (*name).
mrpt::containers::yaml parseYamlText(const std::string& text, const std::string& origin);

/// Validating reader over one YAML map: typed getters with defaults and allowed ranges, and
/// finish() rejects keys that were never asked for. Every error names "<origin>: <path.to.key>" and
/// the problem. This is the only place YAML is interpreted; algorithms take typed parameter
/// structs.
class YamlSection
{
   public:
    YamlSection(const mrpt::containers::yaml& node, std::string origin, std::string path = "");

    double getDouble(const std::string& key, double def, double min, double max);
    int getInt(const std::string& key, int def, int min, int max);
    bool getBool(const std::string& key, bool def);
    std::string getString(const std::string& key, const std::string& def);
    /// A string that must be one of `allowed`.
    std::string getEnum(const std::string& key, const std::string& def,
                        std::initializer_list<const char*> allowed);
    /// An enum value given by one of the names of its table (same error as above otherwise).
    template <class E, std::size_t N>
    E getEnum(const std::string& key, E def, const EnumNames<E, N>& names)
    {
        const std::string v = getString(key, names.name(def));
        if (const auto e = names.find(v)) return *e;
        throwNotOneOf(key, v, names.list(", ", ", "));
    }
    /// A sub-map (an empty section if the key is absent).
    YamlSection section(const std::string& key);
    bool has(const std::string& key) const;

    /// Throws if the map holds a key that no getter asked for (catches typos in parameter files).
    void finish() const;

    const std::string& origin() const { return origin_; }
    std::string where(const std::string& key) const;

   private:
    const mrpt::containers::yaml::node_t* find(const std::string& key);
    [[noreturn]] void throwNotOneOf(const std::string& key, const std::string& value,
                                    const std::string& allowed) const;
    std::string scalarText(const std::string& key, const mrpt::containers::yaml::node_t& n) const;

    mrpt::containers::yaml node_;
    std::string origin_, path_;
    std::set<std::string> used_;
};

}  // namespace locus
