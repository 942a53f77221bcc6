#pragma once
/// The one error type of the engine. Its message names the file, the place
/// and the problem; front ends print it and exit non-zero (CLI) or show it
/// and keep working (GUI).
#include <stdexcept>
#include <string>

namespace specula {

class Error : public std::runtime_error {
public:
    explicit Error(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace specula
