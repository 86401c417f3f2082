#pragma once
// Shared by the fuzz targets: only glassnav::Error may leave a parser. Any other exception escapes the
// harness and libFuzzer reports it as a crash, like a sanitizer finding or a hang.
#include "glassnav/error.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

// Variadic so that commas outside parentheses (structured bindings, templates) may appear in the body.
#define GLASSNAV_FUZZ_TARGET(...)                                               \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) { \
    const std::string input(reinterpret_cast<const char*>(data), size);         \
    try {                                                                        \
      __VA_ARGS__;                                                               \
    } catch (const glassnav::Error&) {                                           \
    }                                                                            \
    return 0;                                                                    \
  }
