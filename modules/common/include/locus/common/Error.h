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

}  // namespace locus
