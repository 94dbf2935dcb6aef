#pragma once
#include <stdexcept>
#include <string>

namespace locus
{
/// Error raised for bad user input (files, parameters): the message names the file or key and the
/// problem, in one line, so apps can print it as-is and exit non-zero.
class Error : public std::runtime_error
{
   public:
    explicit Error(const std::string& what) : std::runtime_error(what) {}
};

/// One line from any exception text: MRPT exceptions carry a multi-line banner and backtrace, of
/// which the "Message:" line is kept; otherwise the lines are joined.
inline std::string oneLine(const std::string& what)
{
    std::string m = what;
    const auto k = m.find("Message:");
    if (k != std::string::npos)
    {
        m = m.substr(k + 8);
        m = m.substr(0, m.find('\n'));
    }
    for (char& c : m)
        if (c == '\n' || c == '\r') c = ' ';
    const auto b = m.find_first_not_of(' ');
    return b == std::string::npos ? std::string() : m.substr(b);
}

}  // namespace locus
