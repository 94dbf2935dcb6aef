#pragma once
// The names of an enum's values, in one table per enum: parsing a name (command-line value, YAML
// value) and naming a value (reports, CSV columns) both read the same table.
#include <locus/common/Error.h>

#include <array>
#include <cstddef>
#include <optional>
#include <string>

namespace locus
{
template <class E>
struct EnumName
{
    E value{};
    const char* name = nullptr;
};

/// An enum's value <-> name table. Build it with makeEnumNames<E>("noun", {{E::A, "a"}, ...}).
template <class E, std::size_t N>
struct EnumNames
{
    const char* what = "";  ///< what the value is, for error messages ("view", "world")
    std::array<EnumName<E>, N> entries{};

    /// The name of `v` ("?" for a value the table does not hold).
    const char* name(E v) const
    {
        for (const auto& e : entries)
            if (e.value == v) return e.name;
        return "?";
    }

    std::optional<E> find(const std::string& name) const
    {
        for (const auto& e : entries)
            if (name == e.name) return e.value;
        return std::nullopt;
    }

    /// The value named `name`; throws locus::Error "<what> '<name>': expected a, b or c".
    E parse(const std::string& name) const
    {
        if (const auto v = find(name)) return *v;
        throw Error(std::string(what) + " '" + name + "': expected " + list(", ", " or "));
    }

    /// The names in table order, joined by `sep` (`lastSep` before the last one).
    std::string list(const char* sep, const char* lastSep) const
    {
        std::string out;
        for (std::size_t i = 0; i < N; i++)
            out += (i == 0 ? "" : (i + 1 == N ? lastSep : sep)) + std::string(entries[i].name);
        return out;
    }
};

template <class E, std::size_t N>
constexpr EnumNames<E, N> makeEnumNames(const char* what, const EnumName<E> (&table)[N])
{
    EnumNames<E, N> names;
    names.what = what;
    for (std::size_t i = 0; i < N; i++) names.entries[i] = table[i];
    return names;
}

}  // namespace locus
