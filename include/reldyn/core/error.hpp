/// @file
/// The one exception type reldyn throws for bad input: its message is a single line that names
/// the problem (file, key, link, vector, value), ready to print after "reldyn: error: ".
#pragma once

#include <stdexcept>
#include <string>

namespace reldyn {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

/// A configuration where the relative Jacobian has lost rank, so that the exact relative
/// task-space inertia does not exist (SingularityHandling::none).
class SingularConfiguration : public Error {
 public:
  using Error::Error;
};

}  // namespace reldyn
