#pragma once
// libFuzzer helpers: the readers take file paths, so each input is written to a per-process temp
// file first (in /dev/shm when available).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace locus::fuzz
{
/// Writes the fuzz input to a temp file named with the process id and `ext`; returns its path.
inline std::string writeInput(const std::uint8_t* data, std::size_t size, const std::string& ext)
{
    static const std::string dir = std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : "/tmp";
    const std::string path = dir + "/locus_fuzz_" + std::to_string(getpid()) + ext;
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) __builtin_trap();
    if (size > 0 && std::fwrite(data, 1, size, f) != size) __builtin_trap();
    std::fclose(f);
    return path;
}
}  // namespace locus::fuzz
