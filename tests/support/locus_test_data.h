#pragma once
// Locating the shared real data (../shared/data) from tests.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace locus::test
{
/// LOCUS_DATA_DIR if set, else ../shared/data next to the repository.
inline std::string dataDir()
{
    const char* env = std::getenv("LOCUS_DATA_DIR");
    return env && *env ? std::string(env) : std::string(LOCUS_DEFAULT_DATA_DIR);
}
inline std::string dataPath(const std::string& rel)
{
    return dataDir() + "/" + rel;
}
inline bool inCI()
{
    const char* ci = std::getenv("CI");
    return ci && std::string(ci) == "true";
}
inline std::string sourcePath(const std::string& rel)
{
    return std::string(LOCUS_SOURCE_DIR) + "/" + rel;
}
inline std::string binPath(const std::string& exe)
{
    return std::string(LOCUS_BIN_DIR) + "/" + exe;
}
/// A fresh empty scratch directory for one test. The process id is part of the name: ctest -j runs
/// every test in its own process, and two tests using the same name must not share files.
inline std::string scratchDir(const std::string& name)
{
    const auto p = std::filesystem::temp_directory_path() /
                   ("locus_test_" + name + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(p);
    std::filesystem::create_directories(p);
    return p.string();
}
}  // namespace locus::test

/// Skips the test (or fails it when CI=true) when a shared data path is missing.
#define LOCUS_REQUIRE_DATA(relPath)                                                     \
    do                                                                                  \
    {                                                                                   \
        const std::string _p = ::locus::test::dataPath(relPath);                        \
        if (!std::filesystem::exists(_p))                                               \
        {                                                                               \
            if (::locus::test::inCI()) FAIL() << "shared data missing in CI: " << _p;   \
            GTEST_SKIP() << "shared data not found: " << _p << " (set LOCUS_DATA_DIR)"; \
        }                                                                               \
    } while (0)
