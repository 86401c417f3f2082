#pragma once
/// @file
/// The one exception type of glassnav. Invalid input (a malformed file, an out-of-range parameter, a
/// non-finite pose) raises glassnav::Error; planning outcomes are result types, never exceptions.

#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace glassnav {

/// Raised for invalid input. The message names what was wrong: the file and line, the JSON path, the
/// parameter and its value.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

namespace detail {
template <typename... Args>
std::string concat(Args&&... args) {
  std::ostringstream os;
  (os << ... << std::forward<Args>(args));
  return os.str();
}
}  // namespace detail

/// Throws glassnav::Error with the streamed arguments as message, e.g.
/// `fail("RansacConfig.inlier_threshold must be > 0 (got ", v, " m)")`.
template <typename... Args>
[[noreturn]] void fail(Args&&... args) {
  throw Error(detail::concat(std::forward<Args>(args)...));
}

/// Throws glassnav::Error naming `what` and its value unless `ok`. Used by config validation.
template <typename T>
void require(bool ok, const char* what, const T& value, const char* rule) {
  if (!ok) fail(what, " ", rule, " (got ", value, ")");
}

}  // namespace glassnav
