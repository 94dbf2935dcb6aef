#pragma once
// Helpers for the io tests: build binary files byte by byte and check error messages.
#include <gtest/gtest.h>
#include <locus/common/Error.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <functional>
#include <string>

namespace locus::test
{
/// Appends the little-endian bytes of a scalar.
template <class T>
void put(std::string& s, T v)
{
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    s.append(b, sizeof(T));
}

inline void writeFile(const std::string& path, const std::string& bytes)
{
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline std::string readFileBytes(const std::string& path)
{
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
}

/// Expects `fn` to throw locus::Error whose message contains every one of `needles`.
inline void expectError(const std::function<void()>& fn, std::initializer_list<std::string> needles)
{
    try
    {
        fn();
        ADD_FAILURE() << "expected a locus::Error";
    }
    catch (const locus::Error& e)
    {
        const std::string msg = e.what();
        for (const auto& n : needles)
            EXPECT_NE(msg.find(n), std::string::npos) << "'" << n << "' not in: " << msg;
        EXPECT_EQ(msg.find('\n'), std::string::npos) << "multi-line message: " << msg;
    }
}

}  // namespace locus::test
