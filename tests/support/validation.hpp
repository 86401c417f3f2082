#pragma once
// Test helper: the message a config's validate() throws after a change, for the cross-field checks.

#include "glassnav/error.hpp"

#include <string>

namespace glassnav::test {

/// The glassnav::Error message of `Config::validate()` after `mutate` on a default Config, or "valid".
template <typename Config, typename F>
std::string validation(F&& mutate) {
  Config c;
  mutate(c);
  try {
    c.validate();
  } catch (const Error& e) {
    return e.what();
  }
  return "valid";
}

}  // namespace glassnav::test
